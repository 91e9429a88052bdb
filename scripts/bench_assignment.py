#!/usr/bin/env python3
"""Time scipy.optimize.linear_sum_assignment on the benchmark cost matrices and compare.

DIR holds the matrices written by `cargo run --release -p cordon-core --example
write_matrices -- DIR` (cost_<n>.f64: n x n little-endian f64, row-major). With
--ours TSV (the output of the `time_assignment` example on the same DIR) it prints a
markdown table: n, ours (ms), scipy (ms), ratio, both totals, and whether the two
assignments are identical (read from DIR/ours_<n>.txt).

Timing: one warm-up solve, then repeated solves until --budget seconds have passed
(at least 5, at most 1001 solves), median reported: the same rule as time_assignment.

Usage: scripts/bench_assignment.py DIR [--ours DIR/ours.tsv] [--budget 3]
Normally run through scripts/bench_assignment.sh.
"""

import argparse
import os
import pathlib
import re
import statistics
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
        r, c = linear_sum_assignment(cost)
        times.append((time.perf_counter() - t) * 1e3)
        assert (c == cols).all()
    # the total in row order, the way cordon's Assignment::total sums it
    total = 0.0
    for r, c in zip(rows, cols):
        total += float(cost[r, c])
    return statistics.median(times), min(times), len(times), total, cols


def read_ours(path):
    ours = {}
    with open(path) as f:
        header = f.readline().split()
        for line in f:
            fields = dict(zip(header, line.split()))
            ours[int(fields["n"])] = fields
    return ours


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("--ours", type=pathlib.Path, help="time_assignment output (TSV)")
    ap.add_argument("--budget", type=float, default=3.0, help="seconds of repeated solves per matrix")
    args = ap.parse_args()

    sizes = sorted(
        int(m.group(1)) for p in args.dir.iterdir() if (m := re.fullmatch(r"cost_(\d+)\.f64", p.name))
    )
    if not sizes:
        sys.exit(f"no cost_<n>.f64 in {args.dir}")
    ours = read_ours(args.ours) if args.ours else {}

    coretype = os.environ.get("OPENBLAS_CORETYPE")
    print(
        f"scipy {scipy.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}; "
        f"OPENBLAS_CORETYPE={coretype if coretype is not None else '(unset)'} "
        "(irrelevant here: linear_sum_assignment is scipy's own C++ code, no BLAS call)"
    )
    print()
    print("| n | ours (ms) | scipy (ms) | ours / scipy | ours total (m) | scipy total (m) | same assignment |")
    print("|---:|---:|---:|---:|---:|---:|:---:|")
    for n in sizes:
        cost = np.fromfile(args.dir / f"cost_{n}.f64", dtype="<f8").reshape(n, n)
        med, _best, runs, total, cols = time_scipy(cost, args.budget)
        if n in ours:
            o = ours[n]
            ours_ms = float(o["median_ms"])
            ours_total = float(o["total_m"])
            path = args.dir / f"ours_{n}.txt"
            same = "yes" if path.exists() and (np.loadtxt(path, dtype=np.int64, ndmin=1) == cols).all() else "no"
            print(
                f"| {n} | {ours_ms:.3f} | {med:.3f} | {ours_ms / med:.2f} | {ours_total:.3f} | {total:.3f} | {same} |"
            )
        else:
            print(f"| {n} | - | {med:.3f} | - | - | {total:.3f} | - |")
        sys.stdout.flush()
        print(f"  scipy n={n}: {runs} solves", file=sys.stderr)


if __name__ == "__main__":
    main()
