#!/usr/bin/env bash
# Benchmarks the project's baseline policies on a suite and builds the leaderboard from them.
#   tools/leaderboard/run_baselines.sh RUN_DIR OUT_DIR [WORKERS] [SUITE]
# RUN_DIR is a finished `alvinn dagger` run folder (bc/, bc_recovery/, mlp/, best.alv); the
# BC-MLP baseline is trained here on the run's BC data (bc/data), the others are the run's.
# Entries whose model file is missing are skipped and named at the end. Writes
# OUT_DIR/<entry>.json, OUT_DIR/board/{leaderboard.md,index.html} and OUT_DIR/LEADERBOARD.md
# (the board with the commands that made it, as committed in docs/LEADERBOARD.md).
set -euo pipefail
run="${1:?usage: run_baselines.sh RUN_DIR OUT_DIR [WORKERS] [SUITE]}"
out="${2:?usage: run_baselines.sh RUN_DIR OUT_DIR [WORKERS] [SUITE]}"
workers="${3:-2}"
suite="${4:-standard-v1}"
root="$(cd "$(dirname "$0")/../.." && pwd)"
alvinn="${ALVINN:-${ALVINN_BUILD_DIR:-$root/build}/tools/alvinn}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}" LP_NUM_THREADS="${LP_NUM_THREADS:-0}"
mkdir -p "$out"
commands="$out/commands.txt"
: > "$commands"
missing=()

log_run() {  # prints and records a command, then runs it
  echo "$*" | sed -e "s#$alvinn#alvinn#g" -e "s#$root/##g" >> "$commands"
  echo "+ $*" >&2
  "$@"
}

if [[ ! -f "$out/bc_mlp.alv" && -d "$run/bc/data" ]]; then
  log_run "$alvinn" train --data "$run/bc/data" --model mlp --epochs 30 --lr 3e-3 --seed 1 \
    --out "$out/bc_mlp.alv"
fi

bench() {  # bench NAME POLICY
  local name="$1" policy="$2"
  if [[ "$policy" != expert && ! -f "$policy" ]]; then
    missing+=("$name ($policy)")
    return
  fi
  log_run "$alvinn" bench --policy "$policy" --name "$name" --suite "$suite" \
    --workers "$workers" --out "$out/$name.json"
}

bench expert expert
bench BC-MLP "$out/bc_mlp.alv"
bench BC-CNN "$run/bc/model.alv"
bench BC-CNN-recovery "$run/bc_recovery/model.alv"
bench DAgger-MLP "$run/mlp/model.alv"
bench DAgger-CNN "$run/best.alv"

files=()
for f in "$out"/*.json; do files+=("$f"); done
log_run "$alvinn" leaderboard --suite "$suite" "${files[@]}" --out "$out/board" || true

{
  echo "# Leaderboard"
  echo
  echo "Generated from real runs on the project's machine (2 cores) by"
  echo "\`tools/leaderboard/run_baselines.sh\`; scoring is defined in [SCORING.md](SCORING.md)."
  echo "The models come from the DAgger run \`$(basename "$run")\` (\`alvinn dagger\`, default"
  echo "experiment): BC-CNN = \`bc/model.alv\`, BC-CNN-recovery = \`bc_recovery/model.alv\`,"
  echo "DAgger-MLP = \`mlp/model.alv\` (ALVINN MLP on the final DAgger aggregate), DAgger-CNN ="
  echo "\`best.alv\`; BC-MLP is trained here on the run's BC data."
  echo
  echo "Commands:"
  echo
  echo '```sh'
  cat "$commands"
  echo '```'
  echo
  if ((${#missing[@]})); then
    echo "Missing entries (no model file when this was generated):"
    for m in "${missing[@]}"; do echo "- $m"; done
    echo
  fi
  sed '1s/^# /## /' "$out/board/leaderboard.md" | sed "s#$out/##g"
} > "$out/LEADERBOARD.md"
echo "wrote $out/LEADERBOARD.md" >&2
if ((${#missing[@]})); then printf 'missing: %s\n' "${missing[@]}" >&2; fi
