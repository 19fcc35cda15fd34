#!/usr/bin/env bash
# Quick start: installs the dependencies, builds alvinn and runs the main job — the default
# DAgger experiment on the built-in scenarios. Arguments are passed to `alvinn dagger`.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/install-deps.sh"
"$root/tools/build.sh"
build="${ALVINN_BUILD_DIR:-$root/build}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"
exec "$build/tools/alvinn" dagger "$@"
