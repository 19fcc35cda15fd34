#!/usr/bin/env bash
# Issue 15's acceptance set, driven by the scripted expert: every built-in scenario, SEEDS
# seeds of each generated family (grid:, spider:, random:) with 2 and 3 lanes, with and
# without signals, and the OpenStreetMap extracts the tests write (town centre with signals
# and one-way streets, motorway with ramps, one-class circuit). Every episode is KM km long.
# Prints per family: episodes, km, interventions, collisions, red-light violations, failures
# to yield, stuck episodes, missed turns, off-road, lane departures, route completion; then
# every episode that missed the target (0 of each, route completion 100 %) with its end and
# first infractions.
#   tools/acceptance-sweep.sh BUILD_DIR WORK_DIR [SEEDS (20)] [KM (2)] [BUILTIN_SEEDS (3)]
# Expert only: no camera is made (a drive without a model and without --video renders
# nothing). Every generated seed is its own network, so episodes run as separate
# `alvinn drive` processes, two at a time (the machine's 2 cores; JOBS=N changes it).
# ONLY=REGEX keeps the episodes whose line "FAMILY NAME SEED ..." matches it (grep -E), for a
# subset on a loaded machine: ONLY='^grid:' or ONLY=' (grid_L2_sig1_s8|town_s3) '.
# Results: WORK_DIR/runs/NAME/stats.json, WORK_DIR/summary.txt, WORK_DIR/failures.txt.
set -euo pipefail
build="$1"; work="$2"; seeds="${3:-20}"; km="${4:-2}"; bseeds="${5:-3}"; jobs="${JOBS:-2}"
bin="$build/tools/alvinn"
fixtures="$build/tests/drive/write_osm_fixtures"
[ -x "$bin" ] || { echo "$bin: not built" >&2; exit 1; }
[ -x "$fixtures" ] || { echo "$fixtures: not built (build the tests)" >&2; exit 1; }
mkdir -p "$work/runs" "$work/osm"
"$fixtures" "$work/osm"
export SUMO_HOME="${SUMO_HOME:-/usr/share/sumo}" LP_NUM_THREADS=0

# One line per episode: FAMILY NAME SEED drive-arguments...
list="$work/jobs.txt"
: >"$list"
for s in $(seq 1 "$bseeds"); do
  for b in oval country boulevard town; do
    echo "builtin:$b ${b}_s$s $s --scenario $b" >>"$list"
  done
  for o in town motorway circuit; do
    echo "osm:$o osm-${o}_s$s $s --osm $work/osm/$o.osm" >>"$list"
  done
done
for fam in grid spider random; do
  for lanes in 2 3; do
    for sig in 1 0; do
      tag="lanes=$lanes"; [ "$sig" = 0 ] && tag="$tag:signals=0"
      label="$fam:$tag"
      for s in $(seq 1 "$seeds"); do
        echo "$label ${fam}_L${lanes}_sig${sig}_s$s $s --scenario $fam:$s:$tag" >>"$list"
      done
    done
  done
done
if [ -n "${ONLY:-}" ]; then
  grep -E -- "$ONLY" "$list" >"$list.only" || { echo "ONLY='$ONLY' matches no episode" >&2; exit 1; }
  mv "$list.only" "$list"
fi
total=$(wc -l <"$list")
echo "$total episodes of $km km, $jobs at a time ($(date -u +%FT%TZ), $(nproc) cores)" >&2

run_one() {  # FAMILY NAME SEED ARGS...
  local fam=$1 name=$2 seed=$3; shift 3
  local out="$SWEEP_WORK/runs/$name"
  if nice -n 10 "$SWEEP_BIN" drive "$@" --seed "$seed" --length-m "$SWEEP_M" --out "$out" \
      --quiet --force >"$out.log" 2>&1; then
    echo "$fam" >"$out/family"
  else
    echo "$name: alvinn drive failed ($(tail -n 1 "$out.log"))" >&2
  fi
  echo "done $name" >&2
}
export -f run_one
export SWEEP_WORK="$work" SWEEP_BIN="$bin" SWEEP_M=$((km * 1000))
start=$(date +%s)
xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _ <"$list" 2>&1 |
  awk -v n="$total" '/^done /{i++; if (i % 10 == 0 || i == n) printf "  %d/%d episodes\n", i, n > "/dev/stderr"; fflush("/dev/stderr"); next} {print > "/dev/stderr"; fflush("/dev/stderr")}'
echo "wall time: $(( $(date +%s) - start )) s" >&2

/usr/bin/python3 - "$work" "$list" <<'PY' | tee "$work/summary.txt"
import json, os, sys
from collections import OrderedDict
work, listing = sys.argv[1], sys.argv[2]
fams = OrderedDict()
failures, missing = [], []
for line in open(listing):
    fam, name = line.split()[:2]
    fams.setdefault(fam, [])
    p = os.path.join(work, "runs", name, "stats.json")
    if not os.path.exists(p):
        missing.append(name); continue
    d = json.load(open(p))
    for e in d["episodes"]:
        m = dict(e["metrics"]); m["end"] = e.get("end_reason", "?")
        m["route_completion"] = m.get("route_completion", 0.0)
        fams[fam].append(m)
        bad = (m["interventions"] or m["collisions"] or m["red_lights"] or
               m.get("yield_failures", 0) or m["end"] not in ("distance", "route_end") or
               m["route_completion"] < 0.999)
        if bad:
            failures.append((name, m, e.get("end_detail", ""), e.get("infractions", [])[:5]))
keys = ["interventions", "collisions", "red_lights", "yield_failures", "missed_turns",
        "off_road", "lane_departures"]
hdr = f'{"family":<24} {"ep":>3} {"km":>6} {"int":>4} {"coll":>4} {"red":>4} {"yield":>5} ' \
      f'{"stuck":>5} {"miss":>4} {"offrd":>5} {"ldep":>4} {"route%":>7} {"min%":>6} {"ok":>4}'
print(hdr)
tot = {k: 0 for k in keys}; tkm = 0; tep = 0; tstuck = 0; tok = 0; troute = 0.0
for fam, ms in fams.items():
    km = sum(m["distance_m"] for m in ms) / 1000
    s = {k: sum(int(m.get(k, 0)) for m in ms) for k in keys}
    stuck = sum(m["end"] == "stuck" for m in ms)
    rc = [m["route_completion"] for m in ms] or [0.0]
    ok = sum(1 for m in ms if not (m["interventions"] or m["collisions"] or m["red_lights"] or
             m.get("yield_failures", 0) or m["end"] not in ("distance", "route_end") or
             m["route_completion"] < 0.999))
    print(f'{fam:<24} {len(ms):>3} {km:>6.1f} {s["interventions"]:>4} {s["collisions"]:>4} '
          f'{s["red_lights"]:>4} {s["yield_failures"]:>5} {stuck:>5} {s["missed_turns"]:>4} '
          f'{s["off_road"]:>5} {s["lane_departures"]:>4} {100*sum(rc)/len(rc):>7.2f} '
          f'{100*min(rc):>6.1f} {ok:>4}')
    for k in keys: tot[k] += s[k]
    tkm += km; tep += len(ms); tstuck += stuck; tok += ok; troute += sum(rc)
print(f'{"total":<24} {tep:>3} {tkm:>6.1f} {tot["interventions"]:>4} {tot["collisions"]:>4} '
      f'{tot["red_lights"]:>4} {tot["yield_failures"]:>5} {tstuck:>5} {tot["missed_turns"]:>4} '
      f'{tot["off_road"]:>5} {tot["lane_departures"]:>4} {100*troute/max(tep,1):>7.2f} '
      f'{"":>6} {tok:>4}')
print(f"episodes on target (0 int, 0 coll, 0 red, 0 yield, not stuck, route 100 %): "
      f"{tok} of {tep}" + (f"; no stats for {len(missing)}: {' '.join(missing)}" if missing else ""))
with open(os.path.join(work, "failures.txt"), "w") as f:
    for name, m, detail, infr in failures:
        f.write(f'{name}: end {m["end"]} {m["distance_m"]:.0f} m, int {m["interventions"]}, '
                f'coll {m["collisions"]}, red {m["red_lights"]}, yield {m.get("yield_failures", 0)}, '
                f'route {100*m["route_completion"]:.1f} % {detail}\n')
        for i in infr: f.write(f"    {i}\n")
PY
echo "episodes off target: $(grep -c '^[^ ]' "$work/failures.txt" || true) (details: $work/failures.txt)"
