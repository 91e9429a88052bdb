#!/usr/bin/env bash
# Tick p50 of the paper run with UGV 7 in Python (examples/python/ugv.py) against the
# all-Rust run, alternating, ROUNDS times each; and the Python agent's own step time.
# Usage: scripts/python_agent_bench.sh [ROUNDS] [--strategy futex|events]
# Needs: cargo build --release; .venv with python/requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-2}
shift || true
out=runs/bench/python
mkdir -p "$out"
[ -x .venv/bin/python ] || { echo "error: .venv/bin/python is missing: python3 -m venv .venv && .venv/bin/pip install -r python/requirements.txt" >&2; exit 2; }
# A run id of its own per invocation, and the launcher ended (by pid) if this script
# stops early: a launcher left waiting for its external agent kept the run's nodes, and
# the next invocation's run of the same id failed with ExceedsMaxNumberOfNodes.
launcher=
trap '[ -n "$launcher" ] && kill "$launcher" 2>/dev/null || true' EXIT
p50() { python3 -c "import json,sys; s=json.load(open(sys.argv[1])); l=s['tick_latency_us']; print(l['p50'], l['p99'], s['go_time_s'], s['columns_swept'])" "$1/summary.json"; }
for r in $(seq 1 "$rounds"); do
  target/release/cordon run scenarios/paper.toml --out "$out/rust-$r" --force --run-id "pyb-rust-$$-$r" "$@" >/dev/null
  echo "round $r all-Rust:        p50 p99 go columns = $(p50 "$out/rust-$r")"
  target/release/cordon run scenarios/paper.toml --out "$out/mixed-$r" --force --run-id "pyb-mixed-$$-$r" --external ugv:7 "$@" >/dev/null 2>"$out/mixed-$r.launcher.log" &
  launcher=$!
  strategy=futex
  [[ "$*" == *events* ]] && strategy=events
  .venv/bin/python examples/python/ugv.py --run-id "pyb-mixed-$$-$r" --scenario scenarios/paper.toml --id 7 \
    --strategy "$strategy" --stats "$out/mixed-$r.agent.json" 2>/dev/null
  wait "$launcher"
  launcher=
  echo "round $r Python ugv 7:    p50 p99 go columns = $(p50 "$out/mixed-$r")  agent: $(cat "$out/mixed-$r.agent.json")"
  cmp -s "$out/rust-$r/agents.csv" "$out/mixed-$r/agents.csv" && echo "round $r agents.csv equal" || echo "round $r agents.csv DIFFERS"
done
