#!/usr/bin/env bash
# scripts/experiments.sh [SEEDS]  — regenerates docs/experiments.md
#
# Decentralisation experiments on the paper scenario, SEEDS seeds each (default 1..50),
# in process on every core (`cordon sweep`; the knobs act identically across processes,
# see tests/experiments.rs). The whole mission plays out (stop_on_detection = false).
# LAWS_ONLY=1: print only the control-laws section (docs/experiments.md, "Control laws").
# COVERAGE_ONLY=1: print only the sweep-coverage section ("Sweep coverage", seeds
# COVERAGE_SEEDS, default 1..20).
# The sections it does not write ("Sweeps from any start": scripts/starts.sh and
# scripts/ugv-starts.sh; "Real time"; "swarm-10k") are kept by hand: copy them over after
# a regeneration.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
seeds=${1:-1..50}
bin=${CORDON_BIN:-$here/target/release}
[ -x "$bin/cordon" ] || cargo build --release
out=docs/experiments.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

row() { # label, then --set arguments (seeds: $seeds, or $row_seeds when set)
  local label=$1; shift
  local sets=(--set run.stop_on_detection=false)
  for kv in "$@"; do sets+=(--set "$kv"); done
  "$bin/cordon" sweep scenarios/paper.toml --seeds "${row_seeds:-$seeds}" "${sets[@]}" --out "$tmp/$label" 2>/dev/null | tail -n 1 | sed "s/| paper |/| $label |/"
}
header() {
  "$bin/cordon" sweep scenarios/paper.toml --seeds 1..1 --out "$tmp/h" 2>/dev/null | head -n 2
}

laws() { # the control laws (docs/laws.md), each plain and under the comm knobs
  local central=${LAW_SEEDS:-1..50} dec=${DEC_SEEDS:-1..100}
  local knobs="comm.delay_ticks=5 comm.drop_prob=0.3"
  local dec_law
  echo "## Control laws: paper, local, dnf, consensus; central and decentralised (docs/laws.md)"
  echo
  header
  row_seeds=$central
  for law in paper local dnf; do
    row "$law" ugv.controller=\"$law\"
    [ "$law" = local ] && continue # 6 % reach the go whatever the knobs (earlier runs)
    row "$law, delay 5 + drop 0.3" ugv.controller=\"$law\" $knobs
    row "$law, range 600 m" ugv.controller=\"$law\" comm.range=600.0
  done
  row_seeds=$dec
  for law in dnf consensus; do
    dec_law=(run.decentralised=true ugv.controller=\"$law\" uav.controller=\"local\")
    row "$law, decentralised" "${dec_law[@]}"
    row "$law, decentralised, delay 5" "${dec_law[@]}" comm.delay_ticks=5
    row "$law, decentralised, drop 0.3" "${dec_law[@]}" comm.drop_prob=0.3
    row "$law, decentralised, delay 5 + drop 0.3" "${dec_law[@]}" $knobs
    row "$law, decentralised, range 600 m" "${dec_law[@]}" comm.range=600.0
    row "$law, decentralised, range 600 m, UAVs unlimited" "${dec_law[@]}" comm.range=600.0 comm.uav_range=inf
  done
  unset row_seeds
  echo
  echo "Made by \`LAWS_ONLY=1 scripts/experiments.sh\` (each row: \`cordon sweep scenarios/paper.toml"
  echo "--seeds A..B --set run.stop_on_detection=false --set KEY=VALUE ...\` as in the row's label)."
  echo "The findings below the table in docs/experiments.md are written by hand from a run's rows."
  echo
}

coverage_row() { # label, then --set arguments: per-column coverage min / p50 over the seeds
  local label=$1; shift
  local sets=()
  for kv in "$@"; do sets+=(--set "$kv"); done
  local cs=${COVERAGE_SEEDS:-1..20} d="$tmp/cov-${label//[^A-Za-z0-9]/_}"
  for s in $(seq "${cs%..*}" "${cs#*..}"); do
    "$bin/cordon" run scenarios/paper.toml --inproc --seed "$s" "${sets[@]}" --out "$d/s$s" >/dev/null
  done
  jq -rs --arg name "$label" '
    def p50: sort | ((length - 1) * 0.5) as $p | .[($p | floor)] + (.[($p | ceil)] - .[($p | floor)]) * ($p - ($p | floor));
    [$name, (map(.coverage) | transpose | map("\(min * 100) \(p50 * 100)") | .[]),
     (map(select(.target.detected) | .target.time_s) | p50),
     (map(select(.target.by == "ugv")) | length), (map(select(.target.by == "uav")) | length)] | @tsv' "$d"/s*/summary.json |
    awk -F'\t' '{ printf "| %s |", $1; for (i = 2; i < NF - 2; i++) { split($i, v, " "); printf " %.3f / %.3f |", v[1], v[2] } printf " %.1f | %d/%d |\n", $(NF - 2), $(NF - 1), $NF }'
}

coverage() { # the UAV guidance's entry-edge correction (docs/laws.md), before and after
  local before=(uav.lateral_lookahead=0 uav.early_lateral=false uav.entry_tolerance=inf) local_uav=uav.controller=\"local\"
  local evasive=(target.motion=\"evasive\" target.speed=5.0)
  local decentralised=(run.decentralised=true "$local_uav")
  echo "## Sweep coverage"
  echo
  echo "Footprint coverage of each column (\`summary.coverage\`) with the paper's UAV guidance and"
  echo "with its entry-edge correction (docs/laws.md \"UAV guidance: the entry-edge correction\")."
  echo
  echo "| run | column 1 % min / p50 | column 2 | column 3 | column 4 | detection s p50 | by ugv/uav |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
  coverage_row "paper, the paper's l_k" "${before[@]}"
  coverage_row "paper, corrected"
  coverage_row "paper, lookahead only" uav.early_lateral=false
  coverage_row "paper, early lateral only" uav.lateral_lookahead=0
  coverage_row "local, the paper's l_k" "${before[@]}" "$local_uav"
  coverage_row "local, corrected" "$local_uav"
  for law in dnf consensus; do
    coverage_row "decentralised, $law, the paper's l_k" "${before[@]}" "${decentralised[@]}" ugv.controller=\"$law\"
    coverage_row "decentralised, $law, corrected" "${decentralised[@]}" ugv.controller=\"$law\"
  done
  coverage_row "paper, evasive 5 m/s, the paper's l_k" "${before[@]}" "${evasive[@]}"
  coverage_row "paper, evasive 5 m/s, corrected" "${evasive[@]}"
  coverage_row "local, evasive 5 m/s, the paper's l_k" "${before[@]}" "$local_uav" "${evasive[@]}"
  coverage_row "local, evasive 5 m/s, corrected" "$local_uav" "${evasive[@]}"
  echo
  echo "Made by \`COVERAGE_ONLY=1 scripts/experiments.sh\`: each row is \`cordon run scenarios/paper.toml"
  echo "--inproc --seed N\` for seeds ${COVERAGE_SEEDS:-1..20} (the whole mission: paper.toml has"
  echo "\`run.stop_on_detection = false\`), coverage from each \`summary.json\` (\`coverage\`, a 5 m"
  echo "raster), p50 interpolated as in \`cordon sweep\`. \"the paper's l_k\" is \`--set"
  echo "uav.lateral_lookahead=0 --set uav.early_lateral=false --set uav.entry_tolerance=inf\` (the"
  echo "same bits as before the corrections), \"corrected\" the defaults; \`local\` is \`--set uav.controller='\"local\"'\`, evasive"
  echo "\`--set target.motion='\"evasive\"' --set target.speed=5.0\`; \"lookahead only\" is \`--set"
  echo "uav.early_lateral=false\`, \"early lateral only\" \`--set uav.lateral_lookahead=0\`;"
  echo "\"decentralised, LAW\" is \`--set run.decentralised=true --set uav.controller='\"local\"' --set"
  echo "ugv.controller='\"LAW\"'\` (the UAVs switch the columns themselves, docs/laws.md)."
  echo
  echo "- With the paper's l_k the formation reaches column 2's entry edge (footprints' front at"
  echo "  y_max) 9.5 s after the switch, 36 m east of the centreline and still moving east at"
  echo "  12.5 m/s (seed 1, every tick logged): a 20 m sliver at the west side of the entry edge"
  echo "  and a 5-10 m one at the east side 220-320 m further on, where it swings back; columns 3"
  echo "  and 4 alike. Corrected, it is 0.3 m off there. The UGV phase and the go do not change"
  echo "  (the UAVs are inert before the go); the random-walk target is found by a UGV in every"
  echo "  seed (in 19 before the go) with the same bits before and after; the evasive target's"
  echo "  detection moves by at most 0.5 s (seed 14). UAV distance: 46.2 km before, 45.8 km"
  echo "  after (mean over seeds 1..20)."
  echo "- Each half alone: the lookahead alone gives 100 % here only because the formation,"
  echo "  13 m off at the entry edge, swings through the centreline while the footprints are still"
  echo "  over it (at tau = 1.83 s, critical damping for kappa = 1 /s: 99.90 %; at 2 s: 99.82 %; with"
  echo "  uav.turn_margin = 250: 99.79 %); the early lateral move alone leaves 11.5 m at the entry"
  echo "  edge (the paper's loop still rings). Both: 100 % in every column on seeds 1..20 also with"
  echo "  uav.turn_margin 250 or 300, uav.cruise_speed 80, or (local) comm.delay_ticks 5 or"
  echo "  comm.drop_prob 0.3."
  echo "- swarm-1k (\`cordon run scenarios/swarm-1k.toml --inproc --threads 2 --set"
  echo "  run.stop_on_detection=false\`, seed 1, 6 min): columns 2-22 99.970 % before, 100.000 %"
  echo "  after; the target is found by UAV 3 at 3472.5 s both times. Column 1 is 40.7 % both"
  echo "  times: the UAVs' default start box (y -7.5 to -1.5 km) lies inside that 13.2 km area,"
  echo "  so they enter column 1 mid-way (with \`uav.init_y = [-14000, -8000]\`: 90.0 %, the"
  echo "  lateral approach of up to 9 km not settled either). Not the turn's sliver: left as is."
  echo "- \`comm.range = 600\` with the local UAV law: 14-18 % (min) and 36-44 % (p50) per column"
  echo "  before and after (the UAVs never see each other, see \"Control laws\")."
  echo "- Into formation before the first column (\`uav.entry_tolerance\`, docs/laws.md \"UAV"
  echo "  guidance: into formation before the first column\"; in the rows above \"the paper's l_k\""
  echo "  also sets \`uav.entry_tolerance=inf\`): no bit changes on seeds 1..20. Over seeds 1..100"
  echo "  (the paper law, \`cordon sweep\` with and without \`--set uav.entry_tolerance=inf\`) three"
  echo "  seeds whose UAVs start in the reverse of the line's order enter column 1 out of shape"
  echo "  without it (seed 70 99.56 %, 76 99.81 %, 86 99.987 %) and none with it; 4 seeds' sweeps"
  echo "  end 1.4-4.7 s later, no detection moves."
  echo
}

[ "${LAWS_ONLY:-}" = 1 ] && { laws; exit 0; }
[ "${COVERAGE_ONLY:-}" = 1 ] && { coverage; exit 0; }

{
  echo "# Decentralisation experiments"
  echo
  echo "Regenerate with \`scripts/experiments.sh\` (seeds $seeds, paper scenario, whole mission,"
  echo "in process via \`cordon sweep\`; $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))."
  echo "Detection-time, go-time and ratio columns are p10/p50/p90 or p50 (p90) over seeds; \"go / bound\""
  echo "is the go time over its lower bound (farthest assigned distance / max speed); go-time"
  echo "quantiles are over the seeds that reached the go (\"go reached\")."
  echo
  echo "## Navigation: central vs local (DESIGN 2.2)"
  echo
  header
  row central comm.nav=central
  row local comm.nav=local
  echo
  echo "\"local\" (each UGV uses its own gamma_i and B_i, DESIGN 2.2) has local minima: a UGV far from"
  echo "its point next to a neighbour already on its own can stop where its attraction 2 e_i equals"
  echo "the repulsion (|e_i|^2 / k) exp(B_i / k) grad B_i, so phi_g never falls below the threshold and"
  echo "the go never comes in the seeds it misses (the UGVs still detect the target in passing)."
  echo
  laws
  coverage
  echo "## What agents see of their neighbours: delay (ticks)"
  echo
  header
  for d in 0 1 5 20; do row "delay $d" comm.delay_ticks=$d; done
  echo
  echo "## ... and dropped updates (probability per neighbour and tick)"
  echo
  header
  for p in 0.0 0.1 0.3; do row "drop $p" comm.drop_prob=$p; done
  echo
  echo "## Assignment"
  echo
  header
  for a in hungarian bottleneck greedy auction; do row "$a" ugv.assignment=$a; done
  echo
  echo "Auction: a synchronous Bertsekas auction run by the UGV agents themselves (see"
  echo "\`core/src/auction.rs\`); bottleneck minimises the largest distance, then the total."
  echo "Auction messages across real agent processes (\`cordon run --set ugv.assignment=auction\`,"
  echo "seeds 1-5): 103-118 rounds, 549-644 bids, 3952-4522 messages (one bid or explicit no-bid per"
  echo "UGV and round, plus one result each), 120-145 ms after frame 0; total within 0-1.1 m of the"
  echo "Hungarian optimum (bound: n x eps = 38 m)."
} > "$out.tmp"
mv "$out.tmp" "$out"
echo "wrote $out"
