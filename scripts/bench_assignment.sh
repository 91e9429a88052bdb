#!/usr/bin/env bash
# Our Hungarian (cordon_core::assignment::hungarian, i.e. pathfinding's kuhn_munkres)
# against scipy.optimize.linear_sum_assignment on the very same cost matrices: the
# random Euclidean instances of core/benches/assignment.rs (n = 38, 200, 1000).
#
#   scripts/bench_assignment.sh [OUT_DIR] [ROUNDS] [BUDGET_S]
#
# OUT_DIR (default target/bench_assignment) receives the matrices and our assignments;
# ROUNDS (default 3) alternating rounds per size; BUDGET_S (default 2) seconds of
# repeated solves per round and tool (median). Prints a markdown table on stdout, the
# per-round medians on stderr. Takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/bench_assignment}"
rounds="${2:-3}"
budget="${3:-2}"

# (a) scipy and numpy, quietly, only if missing
if ! python3 -c 'import numpy, scipy.optimize' >/dev/null 2>&1; then
    echo "installing scipy and numpy ..." >&2
    python3 -m pip install --quiet --disable-pip-version-check scipy numpy >&2
fi

# (b) the cost matrices, bit for bit those of the criterion bench
mkdir -p "$out"
cargo run --quiet --release -p cordon-core --example write_matrices -- "$out" >&2

# (d) our side: the release build of the time_assignment example
cargo build --quiet --release -p cordon-core --example time_assignment >&2
target_dir=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
ours_bin="$target_dir/release/examples/time_assignment"

# (c) scipy, alternating with ours round by round, and the table
python3 scripts/bench_assignment.py "$out" "$ours_bin" --rounds "$rounds" --budget "$budget"
