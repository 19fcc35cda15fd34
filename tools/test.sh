#!/usr/bin/env bash
# Installs the dependencies, builds alvinn and runs the whole test suite through CTest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/tools/install-deps.sh"
# The suite includes the short libFuzzer runs (Fuzz.*, a clang sub-build in build/fuzz).
"$root/tools/build.sh" -DALVINN_FUZZ_TESTS=ON "$@"
build="${ALVINN_BUILD_DIR:-$root/build}"
export SUMO_HOME=/usr/share/sumo
cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 600
