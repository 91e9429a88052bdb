#!/usr/bin/env bash
# Our Hungarian (cordon_core::assignment::hungarian, i.e. pathfinding's kuhn_munkres)
# against scipy.optimize.linear_sum_assignment on the very same cost matrices: the
# random Euclidean instances of core/benches/assignment.rs (n = 38, 200, 1000).
#
#   scripts/bench_assignment.sh [OUT_DIR] [BUDGET_S]
#
# OUT_DIR (default target/bench_assignment) receives the matrices, our timings and
# assignments; BUDGET_S (default 3) is the seconds of repeated solves per matrix and
# tool (median reported). Prints a markdown table on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/bench_assignment}"
budget="${2:-3}"

# (a) scipy and numpy, quietly, only if missing
if ! python3 -c 'import numpy, scipy.optimize' >/dev/null 2>&1; then
    echo "installing scipy and numpy ..." >&2
    python3 -m pip install --quiet --disable-pip-version-check scipy numpy >&2
fi

# (b) the cost matrices, bit for bit those of the criterion bench
mkdir -p "$out"
cargo run --quiet --release -p cordon-core --example write_matrices -- "$out" >&2

# (d) our hungarian on them (release build; one solver at a time, single-threaded)
cargo build --quiet --release -p cordon-core --example time_assignment >&2
cargo run --quiet --release -p cordon-core --example time_assignment -- "$out" "$budget" >"$out/ours.tsv"

# (c) scipy on them, and the table
python3 scripts/bench_assignment.py "$out" --ours "$out/ours.tsv" --budget "$budget"
