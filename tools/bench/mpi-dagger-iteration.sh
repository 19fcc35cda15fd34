#!/usr/bin/env bash
# One iteration of the default DAgger experiment (with its baselines) on one process and on
# MPI ranks, one worker each (issue 18: "a default DAgger iteration with mpirun -np 2 vs
# -np 1 on this machine >= 1.8x"): prints each run's wall time, the ratio, and the ranks'
# own summary line (bytes that crossed, seconds each rank spent in exchanges = its idle time).
# For an idle machine (load < 0.5): every run twice, the second counts.
#
# Usage: tools/bench/mpi-dagger-iteration.sh [ALVINN_BINARY] [RANKS]   (default build/tools/alvinn, 2)
# Takes the default experiment from `alvinn dagger --print-config` (whatever it is at the
# time), with iterations = 1, workers = 1 and [training] over_ranks = true (training split
# over the ranks, one thread each; on one rank it changes nothing).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
alvinn="${1:-$root/build/tools/alvinn}"
ranks="${2:-2}"
out="$(mktemp -d /tmp/alvinn-mpi-bench-XXXXXX)"
trap 'rm -rf "$out"' EXIT
cfg="$out/exp.toml"
# ALVINN_BENCH_CONFIG=EXP.toml: that experiment instead of the default one (a quick try).
if [ -n "${ALVINN_BENCH_CONFIG:-}" ]; then
  "$alvinn" dagger --config "$ALVINN_BENCH_CONFIG" --print-config > "$cfg"
else
  "$alvinn" dagger --print-config > "$cfg"
fi
for key in iterations workers over_ranks; do
  if ! grep -q "^$key = " "$cfg"; then
    echo "mpi-dagger-iteration.sh: the default experiment has no '$key' key any more: update this script" >&2
    exit 1
  fi
done
sed -i -e 's/^iterations = .*/iterations = 1/' -e 's/^workers = .*/workers = 1/' \
  -e 's/^over_ranks = .*/over_ranks = true/' "$cfg"
# ALVINN_BENCH_THREADS=T: T training threads per process (both sides; default: the
# experiment's, 2 since issue 16). With 1 the single process trains on one core.
if [ -n "${ALVINN_BENCH_THREADS:-}" ]; then
  if ! grep -q "^threads = " "$cfg"; then
    echo "mpi-dagger-iteration.sh: the default experiment has no 'threads' key any more: update this script" >&2
    exit 1
  fi
  sed -i "s/^threads = .*/threads = $ALVINN_BENCH_THREADS/" "$cfg"
fi
mpirun=(mpirun --bind-to none)
if [ "$(id -u)" = 0 ]; then mpirun+=(--allow-run-as-root); fi
if [ "$ranks" -gt "$(nproc)" ]; then mpirun+=(--oversubscribe); fi

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u '+%Y-%m-%d %H:%M UTC');" \
  "training threads $(sed -n 's/^threads = //p' "$cfg");" \
  "load $(cut -d' ' -f1-3 /proc/loadavg); $("$alvinn" --version)"
secs() {  # wall seconds of a command, its output in $out/log
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > "$out/log" 2>&1 || { cat "$out/log" >&2; exit 1; }
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }'
}
for rep in 1 2; do
  one=$(secs "$alvinn" dagger --config "$cfg" --out "$out/one" --force)
  many=$(secs "${mpirun[@]}" -np "$ranks" "$alvinn" dagger --config "$cfg" --out "$out/many" --force)
  summary=$(grep "^MPI: " "$out/log" || true)
  echo "run $rep: 1 process ${one} s; mpirun -np $ranks ${many} s; ratio $(awk -v a="$one" -v b="$many" 'BEGIN { printf "%.2f", a / b }')x"
  echo "  $summary"
  echo "  trainings' seconds (each train.json), 1 process vs $ranks ranks:"
  for f in "$out"/one/*/train.json; do
    d=$(basename "$(dirname "$f")")
    [ -f "$out/many/$d/train.json" ] || continue
    printf '    %-14s %8s %8s\n' "$d" \
      "$(tr ',' '\n' < "$f" | sed -n 's/.*"seconds": *\([0-9.e+-]*\).*/\1/p' | head -1)" \
      "$(tr ',' '\n' < "$out/many/$d/train.json" | sed -n 's/.*"seconds": *\([0-9.e+-]*\).*/\1/p' | head -1)"
  done
done
