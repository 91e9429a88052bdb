#!/usr/bin/env python3
"""Time scipy.optimize.linear_sum_assignment against cordon's assignment solver on the same instances.

DIR holds the instances written by `cargo run --release -p cordon-core --example
write_matrices -- DIR`: for each size n, cost_<n>.f64 (the n x n matrix, little-endian
f64, row-major, metres: what scipy solves) and points_<n>.f64 / vehicles_<n>.f64 (the
coordinates: what cordon solves from, computing each cost on the fly). OURS_BIN is the
release build of the `time_assignment` example.

Every measurement runs in a process of its own (ours: OURS_BIN; scipy: this script with
--scipy-worker), so its peak RSS is that solve's. Timing, both tools alike: the first
solve is timed; if it took longer than --budget it is the only sample, else solves
repeat until --budget seconds have passed (at least 3, at most 1001) and the median is
taken. For each n the tools alternate for --rounds rounds (ours, scipy, ours, ...; n >=
--big: --big-rounds rounds) so that both see the same machine load; the table reports,
per tool, the lowest of its round medians (this VM shares its 2 cores with other work).

Columns: wall-clock ms (the median; the headline ratio), CPU ms (the mean over the same
solves: steadier on a loaded machine), whether the totals agree (relative 1e-9) and the assignments are
identical, peak RSS of each process, and cordon's bottleneck assignment (minimise the
largest distance, then the total) against its own minimum-total solve.

Usage: scripts/bench_assignment.py DIR OURS_BIN [--rounds 3] [--budget 2] [--big 5000]
       [--big-rounds 1] [--sizes N ...]
Normally run through scripts/bench_assignment.sh.
"""

import argparse
import os
import pathlib
import re
import resource
import statistics
import subprocess
import sys
import time


def scipy_worker(directory, n, budget):
    """One scipy measurement (in its own process): prints the TSV line of time_assignment."""
    import numpy as np
    from scipy.optimize import linear_sum_assignment

    cost = np.fromfile(directory / f"cost_{n}.f64", dtype="<f8").reshape(n, n)
    samples = []
    cols = None
    start, cpu0 = time.perf_counter(), time.process_time()
    while True:
        t = time.perf_counter()
        rows, cc = linear_sum_assignment(cost)
        samples.append((time.perf_counter() - t) * 1e3)
        if cols is None:
            cols = cc
        assert (cc == cols).all()
        elapsed = time.perf_counter() - start
        if (len(samples) == 1 and elapsed > budget) or len(samples) >= 1001 or (len(samples) >= 3 and elapsed > budget):
            break
    # the total in row order, the way cordon's Assignment::total sums it
    total = 0.0
    for r, c in zip(rows, cols):
        total += float(cost[r, c])
    cpu = (time.process_time() - cpu0) * 1e3 / len(samples)
    samples.sort()
    median = samples[len(samples) // 2]
    rss_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    np.savetxt(directory / f"scipy_{n}.txt", cols, fmt="%d")
    print("n\tmode\tmedian_ms\tmin_ms\tcpu_ms\truns\ttotal_m\tmax_m\tpeak_rss_kb")
    print(f"{n}\tscipy\t{median:.4f}\t{samples[0]:.4f}\t{cpu:.4f}\t{len(samples)}\t{total:.6f}\t{cost[rows, cols].max():.6f}\t{rss_kb}")


def ms(x):
    """Milliseconds with 3 significant digits at least."""
    return f"{x:.3f}" if x < 10 else f"{x:.1f}" if x < 1000 else f"{x:,.0f}"


def run(cmd):
    """Run a measurement process; its fields as a dict."""
    out = subprocess.run([str(c) for c in cmd], check=True, capture_output=True, text=True).stdout.split("\n")
    fields = dict(zip(out[0].split("\t"), out[1].split("\t")))
    for k in ("median_ms", "min_ms", "cpu_ms", "total_m", "max_m"):
        fields[k] = float(fields[k])
    fields["peak_rss_kb"] = int(fields["peak_rss_kb"])
    return fields


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", type=pathlib.Path)
    ap.add_argument("ours_bin", type=pathlib.Path, nargs="?", help="the time_assignment example binary")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds per size")
    ap.add_argument("--budget", type=float, default=2.0, help="seconds of repeated solves per round and tool")
    ap.add_argument("--big", type=int, default=5000, help="sizes from this one get --big-rounds rounds")
    ap.add_argument("--big-rounds", type=int, default=1, help="alternating rounds for the big sizes")
    ap.add_argument("--sizes", type=int, nargs="*", help="only these sizes")
    ap.add_argument("--scipy-worker", type=int, metavar="N", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.scipy_worker is not None:
        scipy_worker(args.dir, args.scipy_worker, args.budget)
        return

    import numpy as np
    import scipy

    sizes = sorted(int(m.group(1)) for p in args.dir.iterdir() if (m := re.fullmatch(r"cost_(\d+)\.f64", p.name)))
    if args.sizes:
        sizes = [n for n in sizes if n in args.sizes]
    if not sizes:
        sys.exit(f"no cost_<n>.f64 in {args.dir}")

    def name(n):
        p = args.dir / f"name_{n}.txt"
        return p.read_text().strip() if p.exists() else "?"

    print(
        f"scipy {scipy.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}; "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at the start"
    )
    print(
        f"best of {args.rounds} alternating rounds of medians ({args.big_rounds} from n = {args.big}), "
        f"{args.budget:g} s of solves per round and tool; ms wall-clock (CPU in brackets)"
    )
    print()
    print(
        "| n | instance | scipy (ms) | ours (ms) | ours / scipy | totals equal | same assignment "
        "| peak RSS scipy / ours (MB) | bottleneck (ms) | bottleneck / ours |"
    )
    print("|---:|:---|---:|---:|---:|:---:|:---:|---:|---:|---:|")
    me = pathlib.Path(__file__).resolve()
    for n in sizes:
        rounds = args.big_rounds if n >= args.big else args.rounds
        ours, sci, bott = [], [], []
        for _ in range(rounds):
            ours.append(run([args.ours_bin, args.dir, args.budget, n, "points"]))
            sci.append(run([sys.executable, me, args.dir, "--budget", args.budget, "--scipy-worker", n]))
            bott.append(run([args.ours_bin, args.dir, args.budget, n, "bottleneck"]))
        o = min(ours, key=lambda f: f["median_ms"])
        s = min(sci, key=lambda f: f["median_ms"])
        b = min(bott, key=lambda f: f["median_ms"])
        equal = "yes" if abs(o["total_m"] - s["total_m"]) <= 1e-9 * abs(s["total_m"]) else "no"
        mine = np.loadtxt(args.dir / f"ours_points_{n}.txt", dtype=np.int64, ndmin=1)
        theirs = np.loadtxt(args.dir / f"scipy_{n}.txt", dtype=np.int64, ndmin=1)
        same = "yes" if mine.shape == theirs.shape and (mine == theirs).all() else "no"
        print(
            f"| {n} | {name(n)} | {ms(s['median_ms'])} ({ms(s['cpu_ms'])}) | {ms(o['median_ms'])} ({ms(o['cpu_ms'])}) "
            f"| {o['median_ms'] / s['median_ms']:.3f} ({o['cpu_ms'] / max(s['cpu_ms'], 1e-9):.3f}) | {equal} | {same} "
            f"| {s['peak_rss_kb'] / 1024:.0f} / {o['peak_rss_kb'] / 1024:.1f} "
            f"| {ms(b['median_ms'])} ({ms(b['cpu_ms'])}) | {b['median_ms'] / o['median_ms']:.2f} "
            f"({b['cpu_ms'] / max(o['cpu_ms'], 1e-9):.2f}) |"
        )
        sys.stdout.flush()
        spread = lambda fs: ", ".join(f"{f['median_ms']:.1f}" for f in fs)  # noqa: E731
        print(
            f"  n={n} round medians (ms): ours {spread(ours)}; scipy {spread(sci)}; bottleneck {spread(bott)}; "
            f"totals ours {o['total_m']:.6f} scipy {s['total_m']:.6f}; max ours {o['max_m']:.3f} "
            f"bottleneck {b['max_m']:.3f}",
            file=sys.stderr,
        )


if __name__ == "__main__":
    main()
