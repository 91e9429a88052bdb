#!/usr/bin/env bash
# scripts/experiments.sh [SEEDS]  — regenerates docs/experiments.md
#
# Decentralisation experiments on the paper scenario, SEEDS seeds each (default 1..50),
# in process on every core (`cordon sweep`; the knobs act identically across processes,
# see tests/experiments.rs). The whole mission plays out (stop_on_detection = false).
# LAWS_ONLY=1: print only the control-laws section (docs/experiments.md, "Control laws").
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
    row "$law, decentralised, delay 5 + drop 0.3" "${dec_law[@]}" $knobs
    row "$law, decentralised, range 600 m" "${dec_law[@]}" comm.range=600.0
    row "$law, decentralised, range 600 m, UAVs unlimited" "${dec_law[@]}" comm.range=600.0 comm.uav_range=inf
  done
  unset row_seeds
  echo
  echo "Made by \`LAWS_ONLY=1 scripts/experiments.sh\` ($(nproc) cores); each row is \`cordon sweep scenarios/paper.toml"
  echo "--seeds A..B --set run.stop_on_detection=false --set ugv.controller='\"LAW\"'\` with, for the"
  echo "knobs, \`--set comm.delay_ticks=5 --set comm.drop_prob=0.3\` or \`--set comm.range=600.0\`; the"
  echo "decentralised rows add \`--set run.decentralised=true --set uav.controller='\"local\"'\` (and"
  echo "\`--set comm.uav_range=inf\` where the UAVs are unlimited). Seeds: $central for the central go, $dec"
  echo "decentralised (the \"seeds\" column)."
  echo
}

[ "${LAWS_ONLY:-}" = 1 ] && { laws; exit 0; }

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
