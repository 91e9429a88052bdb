#!/usr/bin/env bash
# scripts/experiments.sh [SEEDS]  — regenerates docs/experiments.md
#
# Decentralisation experiments on the paper scenario, SEEDS seeds each (default 1..50),
# in process on every core (`cordon sweep`; the knobs act identically across processes,
# see tests/experiments.rs). The whole mission plays out (stop_on_detection = false).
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
