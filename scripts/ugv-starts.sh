#!/usr/bin/env bash
# The fence from UGV starts other than the paper's disc (docs/experiments.md "Sweeps from
# any start"): a depot beside the area, a depot 15 km away, a line of UGVs, a packed depot;
# scenarios/paper.toml in process, seeds 1..20; one markdown row per start.
#
#   scripts/ugv-starts.sh [CORDON_BINARY]      (default: target/release/cordon)
#   SEEDS=1..5 scripts/ugv-starts.sh
#
# Columns: seeds that reached the go; shell breaches (all seeds); go / lower bound p50 and
# max; the smallest UGV separation; seeds whose every column is >= 99.9 %.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/release/cordon}")
seeds=${SEEDS:-1..20}
work=$(mktemp -d "${TMPDIR:-/tmp}/cordon-ugv-starts.XXXXXX")
trap 'rm -rf "$work"' EXIT

# name | --set arguments (the start file paths are relative to scenarios/)
starts=(
  "disc (paper)|"
  "depot beside, box 2.2 km at (3 km, 0)|--set ugv.init_box=[2200.0,2200.0] --set ugv.init_centre=[3000.0,0.0]"
  "depot 15 km away, box 2.2 km|--set ugv.init_box=[2200.0,2200.0] --set ugv.init_centre=[15000.0,0.0] --set run.max_time=3000.0"
  "line, 38 UGVs 250 m apart at y = -3 km|--set ugv.init_file=\"starts/ugv-line-38.csv\""
  "packed depot, 201 m hex at (3 km, 0)|--set ugv.init_file=\"starts/ugv-depot-hex-38.csv\""
)
a=${seeds%..*}
b=${seeds#*..}
jobs=()
for i in "${!starts[@]}"; do
  IFS='|' read -r _ sets <<<"${starts[$i]}"
  for seed in $(seq "$a" "$b"); do
    jobs+=("$bin run scenarios/paper.toml --inproc --seed $seed --out $work/$i/$seed $sets")
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P "$(nproc)" -I{} sh -c '{} >/dev/null 2>&1 || echo "failed: {}" >&2'
names=()
for st in "${starts[@]}"; do names+=("${st%%|*}"); done
python3 - "$work" "${names[@]}" <<'EOF'
import json, os, sys, statistics
work, names = sys.argv[1], sys.argv[2:]
print("| UGV start | go reached | breaches | go / bound p50 / max | min separation m | seeds all columns >= 99.9 % |")
print("| --- | ---: | ---: | ---: | ---: | ---: |")
for i, name in enumerate(names):
    d = os.path.join(work, str(i))
    runs = [json.load(open(os.path.join(d, s, "summary.json"))) for s in os.listdir(d) if os.path.exists(os.path.join(d, s, "summary.json"))] if os.path.isdir(d) else []
    if not runs:
        print(f"| {name} | no run | | | | |")
        continue
    went = [s for s in runs if s["go_time_s"] is not None]
    ratio = [s["go_time_s"] / s["go_time_lower_bound_s"] for s in went]
    r = f"{statistics.median(ratio):.3f} / {max(ratio):.3f}" if ratio else "-"
    full = sum(1 for s in runs if min(s["coverage"]) >= 0.999)
    print(f"| {name} | {len(went)}/{len(runs)} | {sum(s['shell_breaches'] for s in runs)} | {r} | {min(s['min_ugv_separation_m'] for s in runs):.1f} | {full}/{len(runs)} |")
EOF
