#!/usr/bin/env bash
# cordon's assignment solver (cordon_core::assignment::assign_points: the costs computed
# from the coordinates on the fly) against scipy.optimize.linear_sum_assignment on the
# very same instances (scipy gets the full cost matrix, written from our distance
# function): the benchmark geometry of core/benches/assignment.rs (n = 38, 200, 1000),
# swarm-1k (n = 1012) and swarm-10k (n = 9940, the cells layout of the paper's
# section III-A). Also cordon's bottleneck assignment on the coordinates.
#
#   scripts/bench_assignment.sh [OUT_DIR] [ROUNDS] [BUDGET_S]
#
# OUT_DIR (default target/bench_assignment) receives the instances (the n = 9940
# matrix is 790 MB; kept between runs) and the assignments; ROUNDS (default 3)
# alternating rounds per size, BIG_ROUNDS (environment, default 1) for n = 9940;
# BUDGET_S (default 2) seconds of repeated solves per round and tool (median).
# SIZES="38 200 1000" (environment) restricts the sizes. Prints a markdown table on
# stdout, the per-round medians on stderr. Takes 10-15 minutes on this shared 2-core
# machine, most of it scipy at n = 9940 (about 190 s of CPU, 830 MB).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/bench_assignment}"
rounds="${2:-3}"
budget="${3:-2}"
big_rounds="${BIG_ROUNDS:-1}"
read -r -a sizes <<<"${SIZES:-}"

# (a) scipy and numpy, quietly, only if missing
if ! python3 -c 'import numpy, scipy.optimize' >/dev/null 2>&1; then
    echo "installing scipy and numpy ..." >&2
    python3 -m pip install --quiet --disable-pip-version-check scipy numpy >&2
fi

# (b) the instances: coordinates for us, matrices for scipy, bit for bit the same costs
mkdir -p "$out"
cargo build --quiet --release -p cordon-core --example write_matrices --example time_assignment >&2
target_dir=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
"$target_dir/release/examples/write_matrices" "$out" "${sizes[@]}" >&2

# (c) ours and scipy, alternating round by round, each solve in a process of its own
python3 scripts/bench_assignment.py "$out" "$target_dir/release/examples/time_assignment" \
    --rounds "$rounds" --budget "$budget" --big-rounds "$big_rounds" ${sizes:+--sizes "${sizes[@]}"}
