#!/usr/bin/env python3
"""Time scipy.optimize.linear_sum_assignment against cordon's hungarian on the same matrices.

DIR holds the matrices written by `cargo run --release -p cordon-core --example
write_matrices -- DIR` (cost_<n>.f64: n x n little-endian f64, row-major). OURS_BIN is
the release build of the `time_assignment` example, which times
cordon_core::assignment::hungarian on the same files and writes its assignment to
DIR/ours_<n>.txt.

Timing, both tools alike: one warm-up solve, then repeated solves until --budget
seconds have passed (at least 5, at most 1001), median taken. For each n the two tools
run in alternation for --rounds rounds (ours, scipy, ours, scipy, ...) so that both see
the same machine load; the table reports, per tool, the lowest of its round medians
(this VM shares its 2 cores and its load varies). Prints a markdown table: n, ours (ms),
scipy (ms), ratio, both totals, and whether the two assignments are identical.

Usage: scripts/bench_assignment.py DIR OURS_BIN [--rounds 3] [--budget 2]
Normally run through scripts/bench_assignment.sh.
"""

import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import time

import numpy as np
import scipy
from scipy.optimize import linear_sum_assignment


def time_scipy(cost, budget):
    rows, cols = linear_sum_assignment(cost)  # warm-up, and the answer
    times = []
    start = time.perf_counter()
    while len(times) < 1001 and (len(times) < 5 or time.perf_counter() - start < budget):
        t = time.perf_counter()
        _, c = linear_sum_assignment(cost)
        times.append((time.perf_counter() - t) * 1e3)
        assert (c == cols).all()
    # the total in row order, the way cordon's Assignment::total sums it
    total = 0.0
    for r, c in zip(rows, cols):
        total += float(cost[r, c])
    return statistics.median(times), total, cols


def time_ours(ours_bin, directory, budget, n):
    out = subprocess.run(
        [str(ours_bin), str(directory), str(budget), str(n)], check=True, capture_output=True, text=True
    ).stdout.split("\n")
    header = out[0].split()
    fields = dict(zip(header, out[1].split()))
    assert int(fields["n"]) == n, out
    return float(fields["median_ms"]), float(fields["total_m"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("ours_bin", type=pathlib.Path, help="the time_assignment example binary")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds per size")
    ap.add_argument("--budget", type=float, default=2.0, help="seconds of repeated solves per round and tool")
    args = ap.parse_args()

    sizes = sorted(
        int(m.group(1)) for p in args.dir.iterdir() if (m := re.fullmatch(r"cost_(\d+)\.f64", p.name))
    )
    if not sizes:
        sys.exit(f"no cost_<n>.f64 in {args.dir}")

    coretype = os.environ.get("OPENBLAS_CORETYPE")
    print(
        f"scipy {scipy.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}; "
        f"OPENBLAS_CORETYPE={coretype if coretype is not None else '(unset)'} "
        "(irrelevant here: linear_sum_assignment is scipy's own C++ code and calls no BLAS)"
    )
    print(f"best of {args.rounds} alternating rounds of medians, {args.budget:g} s of solves per round and tool")
    print()
    print("| n | ours (ms) | scipy (ms) | ours / scipy | ours total (m) | scipy total (m) | same assignment |")
    print("|---:|---:|---:|---:|---:|---:|:---:|")
    for n in sizes:
        cost = np.fromfile(args.dir / f"cost_{n}.f64", dtype="<f8").reshape(n, n)
        ours_ms, scipy_ms = [], []
        for _ in range(args.rounds):
            ms, ours_total = time_ours(args.ours_bin, args.dir, args.budget, n)
            ours_ms.append(ms)
            ms, total, cols = time_scipy(cost, args.budget)
            scipy_ms.append(ms)
        mine = np.loadtxt(args.dir / f"ours_{n}.txt", dtype=np.int64, ndmin=1)
        same = "yes" if mine.shape == cols.shape and (mine == cols).all() else "no"
        o, s = min(ours_ms), min(scipy_ms)
        print(f"| {n} | {o:.3f} | {s:.3f} | {o / s:.2f} | {ours_total:.3f} | {total:.3f} | {same} |")
        sys.stdout.flush()
        spread = lambda xs: ", ".join(f"{x:.3f}" for x in xs)  # noqa: E731
        print(f"  n={n} round medians (ms): ours {spread(ours_ms)}; scipy {spread(scipy_ms)}", file=sys.stderr)


if __name__ == "__main__":
    main()
