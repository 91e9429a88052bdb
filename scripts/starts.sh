#!/usr/bin/env bash
# Sweeps from any start (docs/experiments.md "Sweeps from any start"): every UAV start of
# the table below, in the paper layout and a cells layout, with the central and the
# decentralised UAV law, seeds 1..20 in process; prints one markdown row per case.
#
#   scripts/starts.sh [CORDON_BINARY]        (default: target/release/cordon)
#   SEEDS=1..5 LAYOUTS=paper LAWS=central EVASIVE=0 scripts/starts.sh
#
# Columns: the lowest column coverage over every seed; the seeds whose every column is
# >= 99.9 %; the sweep's own time p50 / max (sweep end - go - transit / V, where transit is
# the distance from the formation's start to the first leg's staging point,
# summary.sweep_plan.transit_m) and its largest excess over the south start's of the same
# seed; with EVASIVE=1 (the default) also the evasive target found, of 20.
# An older binary (no sweep_plan in its summary) gets only the coverage columns.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/release/cordon}")
seeds=${SEEDS:-1..20}
layouts=${LAYOUTS:-"paper cells-3x3"}
laws=${LAWS:-"central decentralised"}
evasive=${EVASIVE:-1}
work=$(mktemp -d "${TMPDIR:-/tmp}/cordon-starts.XXXXXX")
trap 'rm -rf "$work"' EXIT

# name | uav.init_x | uav.init_y
starts=(
  "south|[-3000.0,3000.0]|[-7500.0,-1500.0]"
  "north|[-3000.0,3000.0]|[1500.0,7500.0]"
  "east|[1500.0,6000.0]|[-3000.0,3000.0]"
  "west|[-6000.0,-1500.0]|[-3000.0,3000.0]"
  "inside|[-700.0,700.0]|[-700.0,700.0]"
  "overlapping|[-1500.0,0.0]|[0.0,1500.0]"
  "15-km-away|[14700.0,15300.0]|[-300.0,300.0]"
  "scattered|[-4000.0,4000.0]|[-4000.0,4000.0]"
)
law_sets() {
  case $1 in
    central) ;;
    decentralised) echo "--set run.decentralised=true --set ugv.controller=\"dnf\" --set uav.controller=\"local\"" ;;
  esac
}
a=${seeds%..*}
b=${seeds#*..}
jobs=()
for layout in $layouts; do
  for law in $laws; do
    for st in "${starts[@]}"; do
      IFS='|' read -r name x y <<<"$st"
      for motion in random_walk $([ "$evasive" = 1 ] && [ "$layout" = paper ] && echo evasive); do
        for seed in $(seq "$a" "$b"); do
          out="$work/$layout/$law/$name/$motion/$seed"
          jobs+=("$bin run scenarios/$layout.toml --inproc --seed $seed --out $out --set uav.init_x=$x --set uav.init_y=$y --set target.motion=\"$motion\" $(law_sets "$law")")
        done
      done
    done
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P "$(nproc)" -I{} sh -c '{} >/dev/null 2>&1 || echo "failed: {}" >&2'
python3 - "$work" <<'EOF'
import json, os, sys, statistics, tomllib
work = sys.argv[1]
def summaries(path):
    out = {}
    if not os.path.isdir(path):
        return out
    for seed in os.listdir(path):
        f = os.path.join(path, seed, "summary.json")
        if os.path.exists(f):
            s = json.load(open(f))
            with open(os.path.join(path, seed, "resolved.toml"), "rb") as r:
                s["cruise_speed"] = tomllib.load(r)["uav"]["cruise_speed"]
            out[int(seed)] = s
    return out
print("| layout | law | start | min coverage % | seeds all >= 99.9 % | sweep s p50 / max | excess over south s max | evasive found |")
print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |")
for layout in sorted(os.listdir(work)):
    for law in sorted(os.listdir(os.path.join(work, layout))):
        base = os.path.join(work, layout, law)
        south = summaries(os.path.join(base, "south", "random_walk"))
        for name in ["south", "north", "east", "west", "inside", "overlapping", "15-km-away", "scattered"]:
            runs = summaries(os.path.join(base, name, "random_walk"))
            if not runs:
                continue
            cov = min(min(s["coverage"]) for s in runs.values())
            full = sum(1 for s in runs.values() if min(s["coverage"]) >= 0.999)
            def own(s):
                p = s.get("sweep_plan")
                if not p or s.get("sweep_end_time_s") is None or s.get("go_time_s") is None:
                    return None
                return s["sweep_end_time_s"] - s["go_time_s"] - p["transit_m"] / s["cruise_speed"]
            times = [own(s) for s in runs.values()]
            times = [t for t in times if t is not None]
            sweep = f"{statistics.median(times):.1f} / {max(times):.1f}" if times else "-"
            ex = [own(runs[k]) - own(south[k]) for k in runs if k in south and own(runs[k]) is not None and own(south[k]) is not None]
            excess = f"{max(ex):.1f}" if ex else "-"
            ev = summaries(os.path.join(base, name, "evasive"))
            found = f"{sum(1 for s in ev.values() if s['target']['detected'])}/{len(ev)}" if ev else "-"
            print(f"| {layout} | {law} | {name} | {100 * cov:.3f} | {full}/{len(runs)} | {sweep} | {excess} | {found} |")
EOF
