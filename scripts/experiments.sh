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

row() { # label, then --set arguments
  local label=$1; shift
  local sets=(--set run.stop_on_detection=false)
  for kv in "$@"; do sets+=(--set "$kv"); done
  "$bin/cordon" sweep scenarios/paper.toml --seeds "$seeds" "${sets[@]}" --out "$tmp/$label" 2>/dev/null | tail -n 1 | sed "s/| paper |/| $label |/"
}
header() {
  "$bin/cordon" sweep scenarios/paper.toml --seeds 1..1 --out "$tmp/h" 2>/dev/null | head -n 2
}

laws() { # the control laws (docs/laws.md), each plain and under the comm knobs
  echo "## Control laws: paper, local, dnf (docs/laws.md)"
  echo
  header
  for law in paper local dnf; do
    row "$law" ugv.controller=\"$law\"
    row "$law, delay 5 + drop 0.3" ugv.controller=\"$law\" comm.delay_ticks=5 comm.drop_prob=0.3
    row "$law, range 600 m" ugv.controller=\"$law\" comm.range=600.0
  done
  echo
  echo "Made by \`LAWS_ONLY=1 scripts/experiments.sh\`; each row is \`cordon sweep scenarios/paper.toml"
  echo "--seeds 1..50 --set run.stop_on_detection=false --set ugv.controller='\"LAW\"'\` with, for the"
  echo "knobs, \`--set comm.delay_ticks=5 --set comm.drop_prob=0.3\` or \`--set comm.range=600.0\`."
  echo
  echo "\`ugv.controller\` chooses the UGV law (\`uav.controller\` stays \`paper\`, central); \`paper\` is the"
  echo "central law (\`comm.nav = \"central\"\`), \`local\` the paper law on the agent's own gamma_i and"
  echo "B_i, \`dnf\` the decentralised navigation function of docs/laws.md (own goal, neighbours within"
  echo "the sensing zone and their goals, no globals). The go is still decided centrally on the"
  echo "global phi_g."
  echo
  echo "- \`dnf\` reaches the go in 50 of 50 seeds with no shell breach, go / bound 1.007 (p90 1.012),"
  echo "  where \`local\` reaches it in 6 %. Under a 5-tick delay and 30 % drops it still reaches it in"
  echo "  every seed, at 1.047 (1.093): faster than the central law under the same knobs, 1.183"
  echo "  (1.281), whose exact globals are paired with stale neighbour terms. Its minimum separation"
  echo "  is thin, 109-114 m against R = 100 m (the central law keeps 186 m), and its UGVs drive 8 %"
  echo "  less (91 km against 100 km)."
  echo "- \`comm.range\` acts on the UAVs too: at 600 m the UAVs, which start up to 6 km apart, lose"
  echo "  their formation edges and the smallest column coverage (\`min_coverage\` in the sweep's"
  echo "  seeds.csv) falls to 0.37 (p50 over seeds) with any UGV law. The UGV laws do not notice"
  echo "  (their neighbours are within eps = 200 m): dnf's go and UGV distance are those without"
  echo "  the range. In seed 48 dnf's UGVs do not cross the target (the paper law's found it at"
  echo "  286 s) and the broken sweep misses it: 98 % detected."
  echo "- \`local\` here is the UGV law only; the UAVs stay central, so its UAV distance differs from"
  echo "  \`comm.nav = \"local\"\` (2743 m, where the UAVs are local too); the UGV numbers are the same."
  echo "  The \`paper\` row is the \`central\` row above, number for number."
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
