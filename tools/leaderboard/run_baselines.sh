#!/usr/bin/env bash
# Benchmarks the project's baseline policies on a suite and builds the leaderboard from them.
#   tools/leaderboard/run_baselines.sh RUN_DIR OUT_DIR [WORKERS] [SUITE] [OTHER_RUN]
# RUN_DIR is a finished `alvinn dagger` run folder (config.toml, bc/, bc_recovery/, mlp/,
# best.alv). Entries (docs/LEADERBOARD.md):
#   expert           the scripted expert
#   BC-CNN           RUN_DIR/bc/model.alv
#   BC-CNN-recovery  RUN_DIR/bc_recovery/model.alv
#   DAgger-CNN-K4    best.alv of the run whose learner is cnn:K=4 (command concatenated)
#   DAgger-CNN-B4    best.alv of the run whose learner is cnn:B=4 (branched, one head/command)
#   (DAgger-CNN-K6 / DAgger-CNN-B6 the same with the lane-change commands, cnn:K=6 / cnn:B=6)
#   ALVINN-MLP       RUN_DIR/mlp/model.alv (the run's `mlp`, e.g. mlp:K=4: 5 hidden units)
# One DAgger run gives one learner. The other command form comes from OTHER_RUN when given (a
# finished run with the same config but the other `learner`), else from OUT_DIR/dagger-<form>:
# taken when finished, resumed when interrupted, otherwise run here with RUN_DIR's
# config.toml with only `learner` changed (its baselines are trained after the DAgger loop and
# do not change it; they are kept so that its report has every policy's survival curve).
# A run whose learner has no command
# (`cnn`) gives the entry DAgger-CNN and no second run. OTHER_RUN=skip leaves the other
# form out (listed as missing): for a board that cannot wait for a second DAgger run.
# Entries whose model file is missing are skipped and named at the end. Writes
# OUT_DIR/<entry>.json, OUT_DIR/board/{leaderboard.md,index.html} and OUT_DIR/LEADERBOARD.md
# (the board with the commands that made it, as committed in docs/LEADERBOARD.md).
set -euo pipefail
usage="usage: run_baselines.sh RUN_DIR OUT_DIR [WORKERS] [SUITE] [OTHER_RUN]"
run="${1:?$usage}"
out="${2:?$usage}"
workers="${3:-2}"
suite="${4:-standard-v2}"
other_run="${5:-}"
root="$(cd "$(dirname "$0")/../.." && pwd)"
alvinn="${ALVINN:-${ALVINN_BUILD_DIR:-$root/build}/tools/alvinn}"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}" LP_NUM_THREADS="${LP_NUM_THREADS:-0}"
if [[ ! -f "$run/config.toml" || ! -f "$run/summary.json" ]]; then
  echo "run_baselines.sh: $run is not a finished alvinn dagger run (no config.toml/summary.json)" >&2
  exit 2
fi
mkdir -p "$out"
started_utc="$(date -u +%Y-%m-%dT%H:%MZ)"
load_at_start="$(cut -d' ' -f1-3 /proc/loadavg)"
commands="$out/commands.txt"
: > "$commands"
missing=()

log_run() {  # prints and records a command, then runs it
  echo "$*" | sed -e "s#$alvinn#alvinn#g" -e "s#$root/##g" >> "$commands"
  echo "+ $*" >&2
  "$@"
}

learner_of() {  # the `learner` key of a run's config.toml
  sed -n 's/^learner *= *"\(.*\)".*/\1/p' "$1/config.toml" | head -1
}
entry_name() {  # DAgger entry name of a learner text
  case "$1" in
    cnn:K=4) echo DAgger-CNN-K4 ;;
    cnn:B=4) echo DAgger-CNN-B4 ;;
    cnn:K=6) echo DAgger-CNN-K6 ;;
    cnn:B=6) echo DAgger-CNN-B6 ;;
    *) echo "DAgger-$(echo "$1" | tr -c 'A-Za-z0-9\n' '-' | sed 's/-*$//')" ;;
  esac
}

learner="$(learner_of "$run")"
case "$learner" in
  cnn:K=4) other_form="cnn:B=4" ;;
  cnn:B=4) other_form="cnn:K=4" ;;
  cnn:K=6) other_form="cnn:B=6" ;;
  cnn:B=6) other_form="cnn:K=6" ;;
  *) other_form="" ;;
esac
if [[ "$other_run" == skip ]]; then
  other_run=""
  if [[ -n "$other_form" ]]; then
    missing+=("$(entry_name "$other_form") (no second DAgger run: OTHER_RUN=skip)")
  fi
elif [[ -n "$other_form" && -z "$other_run" ]]; then
  other_run="$out/dagger-$(echo "$other_form" | tr ':=' '--')"
  if [[ ! -f "$other_run/summary.json" ]]; then
    if [[ -d "$other_run" ]]; then
      log_run "$alvinn" dagger --resume "$other_run"
    else
      sed -e "s/^learner *=.*/learner = \"$other_form\"/" "$run/config.toml" > "$out/other-form.toml"
      echo "# $out/other-form.toml = $run/config.toml with learner = \"$other_form\"" \
        | sed -e "s#$root/##g" >> "$commands"
      log_run "$alvinn" dagger --config "$out/other-form.toml" --out "$other_run"
    fi
  fi
fi
if [[ -n "$other_run" && "$(learner_of "$other_run")" == "$learner" ]]; then
  echo "run_baselines.sh: $other_run has the same learner ($learner) as $run" >&2
  exit 2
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
bench BC-CNN "$run/bc/model.alv"
bench BC-CNN-recovery "$run/bc_recovery/model.alv"
bench "$(entry_name "$learner")" "$run/best.alv"
if [[ -n "$other_run" ]]; then bench "$(entry_name "$(learner_of "$other_run")")" "$other_run/best.alv"; fi
bench ALVINN-MLP "$run/mlp/model.alv"

files=()
for f in "$out"/*.json; do files+=("$f"); done
log_run "$alvinn" leaderboard --suite "$suite" "${files[@]}" --out "$out/board" || true

mlp_arch="$(sed -n 's/^mlp *= *"\(.*\)".*/\1/p' "$run/config.toml" | head -1)"
{
  echo "# Leaderboard"
  echo
  echo "Generated from real runs by \`tools/leaderboard/run_baselines.sh\`; scoring and the"
  echo "confidence intervals are defined in [SCORING.md](SCORING.md)."
  echo "Run $started_utc to $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores (load average"
  echo "$load_at_start at the start), $("$alvinn" --version | head -1), tree"
  echo "\`$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)\`."
  echo "The models come from the DAgger run \`$(basename "$run")\` (\`alvinn dagger\`, learner"
  echo "\`$learner\`): BC-CNN = \`bc/model.alv\`, BC-CNN-recovery = \`bc_recovery/model.alv\`"
  echo "(both on the same number of expert labels as DAgger's final aggregate),"
  echo "$(entry_name "$learner") = \`best.alv\`, ALVINN-MLP = \`mlp/model.alv\` (\`$mlp_arch\`"
  echo "on the final DAgger aggregate)."
  if [[ -n "$other_run" ]]; then
    echo "$(entry_name "$(learner_of "$other_run")") = \`best.alv\` of \`$(basename "$other_run")\`,"
    echo "the same experiment with \`learner = \"$(learner_of "$other_run")\"\`."
  fi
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
