#!/usr/bin/env bash
# Runs the default experiment (`alvinn dagger` with no arguments) with a given binary and
# compares the SHA-256 of every model file it writes with a reference list, made the same
# way from an earlier run (`cd RUN && find . -name '*.alv' | sort | xargs sha256sum`). This is
# how a change that must not change behaviour is checked: same binary flags, same backend
# (ALVINN_ISA passes through), same CPU model → the same models byte for byte.
#
# Usage: tools/check-dagger-models.sh ALVINN_BINARY REFERENCE.sha RUN_DIR
#   RUN_DIR must not exist; RUN_DIR.log gets the run's output, RUN_DIR.sha its hashes.
# Prints the run's results table, its wall time and the comparison; exits 1 when a model
# differs (or is missing), 2 when the run fails.
set -euo pipefail
binary="${1:?usage: check-dagger-models.sh ALVINN_BINARY REFERENCE.sha RUN_DIR}"
reference="${2:?usage: check-dagger-models.sh ALVINN_BINARY REFERENCE.sha RUN_DIR}"
run="${3:?usage: check-dagger-models.sh ALVINN_BINARY REFERENCE.sha RUN_DIR}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}"

if [[ -e "$run" ]]; then
  echo "check-dagger-models: $run exists; give a new run folder" >&2
  exit 2
fi
echo "check-dagger-models: $("$binary" --version), ALVINN_ISA=${ALVINN_ISA:-(unset)}"
start=$(date +%s)
if ! "$binary" dagger --out "$run" > "$run.log" 2>&1; then
  tail -20 "$run.log" >&2
  echo "check-dagger-models: the run failed (log: $run.log)" >&2
  exit 2
fi
seconds=$(($(date +%s) - start))
tail -8 "$run.log"
echo "check-dagger-models: wall time ${seconds} s"
(cd "$run" && find . -name '*.alv' | sort | xargs sha256sum) > "$run.sha"
if diff "$reference" "$run.sha" > /dev/null; then
  echo "check-dagger-models: all $(wc -l < "$run.sha") model files identical to $reference"
  exit 0
fi
echo "check-dagger-models: model files differ from $reference:" >&2
diff "$reference" "$run.sha" >&2 || true
exit 1
