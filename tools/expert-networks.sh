#!/usr/bin/env bash
# Drives the scripted expert on netgenerate networks nobody tuned for (random, grid, spider;
# 2 and 3 lanes; with and without guessed traffic lights) and prints one line per network and
# the totals: interventions/km, lane departures/km, collisions, end reasons.
#   tools/expert-networks.sh ALVINN_BINARY WORK_DIR [SEEDS (default "1 2 3")] [KM (default 2)]
# Uses the expert only (no camera); each episode is one process. Results: WORK_DIR/*/stats.json.
set -euo pipefail
bin="$1"; work="$2"; seeds="${3:-1 2 3}"; km="${4:-2}"
mkdir -p "$work"
gen() {  # kind seed lanes tls file
  local kind=$1 seed=$2 lanes=$3 tls=$4 out=$5 opts=()
  case $kind in
    rand) opts=(--rand --rand.iterations 100) ;;
    grid) opts=(--grid --grid.number 5 --grid.length 120) ;;
    spider) opts=(--spider --spider.arm-number 6 --spider.circle-number 4 --spider.space-radius 80) ;;
  esac
  if [ "$tls" = 1 ]; then opts+=(--tls.guess); fi
  netgenerate "${opts[@]}" -L "$lanes" --seed "$seed" --no-turnarounds -o "$out" >/dev/null 2>&1
}
printf '%-22s %8s %6s %8s %6s %8s %6s %s\n' network km int int/km dep dep/km coll end
for kind in rand grid spider; do
  for seed in $seeds; do
    for variant in "2 0" "3 1"; do
      set -- $variant; lanes=$1; tls=$2
      name="${kind}_s${seed}_L${lanes}"
      if [ "$tls" = 1 ]; then name="${name}_tls"; fi
      net="$work/$name.net.xml"
      [ -f "$net" ] || gen "$kind" "$seed" "$lanes" "$tls" "$net"
      nice -n 10 "$bin" drive --net "$net" --out "$work/$name" --length-m $((km * 1000)) \
        --traffic 20 --seed "$seed" --quiet --force >/dev/null 2>"$work/$name.log" || true
      /usr/bin/python3 - "$work/$name/stats.json" "$name" <<'PY' || echo "$name: no stats"
import json, sys
d = json.load(open(sys.argv[1])); a = d["aggregate"]; km = max(a["km"], 1e-9)
ends = ",".join(e.get("end_reason", "?") for e in d["episodes"])
print(f'{sys.argv[2]:<22} {a["km"]:8.3f} {a["interventions"]:6d} {a["interventions"]/km:8.2f} '
      f'{a["lane_departures"]:6d} {a["lane_departures"]/km:8.2f} {a["collisions"]:6d} {ends}')
PY
    done
  done
done | tee "$work/summary.txt"
/usr/bin/python3 - "$work/summary.txt" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith("network") and "no stats" not in l]
km = sum(float(r[1]) for r in rows); i = sum(int(r[2]) for r in rows); d = sum(int(r[4]) for r in rows)
c = sum(int(r[6]) for r in rows)
print(f"total: {len(rows)} networks, {km:.1f} km, {i} interventions ({i/max(km,1e-9):.2f}/km), "
      f"{d} lane departures ({d/max(km,1e-9):.2f}/km), {c} collisions")
PY
