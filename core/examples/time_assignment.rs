//! Times one of cordon's assignment solvers on an instance written by `write_matrices`
//! (the coordinates, or the very matrix scipy is timed on by
//! `scripts/bench_assignment.py`), in a process of its own so that its peak memory is
//! the solver's.
//!
//! MODE: `points` (`assignment::assign_points` on the coordinates, costs on the fly),
//! `matrix` (`assignment::hungarian` on the stored n x n matrix) or `bottleneck`
//! (`assignment::bottleneck_points` on the coordinates).
//!
//! Timing: the first solve is timed too; if it took longer than BUDGET_S it is the
//! only sample, else solves repeat until BUDGET_S seconds have passed (at least 3, at
//! most 1001) and the median is taken. Prints a header and one tab-separated line:
//! `n  mode  median_ms  min_ms  cpu_ms  runs  total_m  max_m  peak_rss_kb` (cpu_ms: the
//! median solve's CPU time; peak_rss_kb: VmHWM of this process at the end, Linux), and
//! writes the assignment (the vehicle of each point, one per line) to
//! `DIR/ours_<mode>_<n>.txt`.
//!
//! Usage: `cargo run --release -p cordon-core --example time_assignment -- DIR BUDGET_S N MODE`

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cordon_core::assignment::{assign_points, bottleneck_points, hungarian, Assignment};
use cordon_core::V2;

fn read_f64(path: &Path) -> Vec<f64> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes.len() % 8, 0, "{}: not little-endian f64", path.display());
    bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect()
}

fn read_coords(path: &Path) -> Vec<V2> {
    read_f64(path).chunks_exact(2).map(|c| V2::new(c[0], c[1])).collect()
}

fn read_matrix(path: &Path, n: usize) -> Vec<Vec<f64>> {
    let flat = read_f64(path);
    assert_eq!(flat.len(), n * n, "{}: not an {n} x {n} matrix", path.display());
    flat.chunks_exact(n).map(|r| r.to_vec()).collect()
}

/// CPU time of this thread so far, ms (Linux; 0 elsewhere). The kernel updates it at
/// scheduler ticks: use it over many solves, not one short one.
fn cpu_ms() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse::<f64>().ok()))
        .map_or(0.0, |ns| ns * 1e-6)
}

/// Peak resident set of this process, kB (0 if unknown).
fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmHWM:"))?.to_owned();
            line.split_whitespace().nth(1)?.parse().ok()
        })
        .unwrap_or(0)
}

fn main() {
    let usage = "usage: time_assignment DIR BUDGET_S N points|matrix|bottleneck";
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, budget, n, mode] = args.as_slice() else { panic!("{usage}") };
    let dir = PathBuf::from(dir);
    let budget = Duration::from_secs_f64(budget.parse().expect("BUDGET_S: seconds"));
    let n: usize = n.parse().expect("N: an instance size");
    let points = read_coords(&dir.join(format!("points_{n}.f64")));
    let vehicles = read_coords(&dir.join(format!("vehicles_{n}.f64")));
    let matrix = (mode == "matrix").then(|| read_matrix(&dir.join(format!("cost_{n}.f64")), n));
    let solve = || -> Assignment {
        match mode.as_str() {
            "points" => assign_points(std::hint::black_box(&points), &vehicles),
            "bottleneck" => bottleneck_points(std::hint::black_box(&points), &vehicles),
            "matrix" => hungarian(std::hint::black_box(matrix.as_deref().expect("the matrix"))),
            _ => panic!("{usage}"),
        }
        .expect("a solvable instance")
    };
    let mut samples: Vec<f64> = Vec::new();
    let start = Instant::now();
    let cpu0 = cpu_ms();
    let mut first: Option<Assignment> = None;
    loop {
        let t = Instant::now();
        let a = solve();
        samples.push(t.elapsed().as_secs_f64() * 1e3);
        match &first {
            Some(f) => assert_eq!(f.vehicle_of_point, a.vehicle_of_point, "a different answer on the same input"),
            None => first = Some(a),
        }
        let elapsed = start.elapsed();
        if (samples.len() == 1 && elapsed > budget) || samples.len() >= 1001 || (samples.len() >= 3 && elapsed > budget)
        {
            break;
        }
    }
    let cpu = (cpu_ms() - cpu0) / samples.len() as f64;
    let a = first.expect("one solve");
    samples.sort_by(f64::total_cmp);
    let median = samples[samples.len() / 2];
    println!("n\tmode\tmedian_ms\tmin_ms\tcpu_ms\truns\ttotal_m\tmax_m\tpeak_rss_kb");
    println!(
        "{n}\t{mode}\t{median:.4}\t{:.4}\t{cpu:.4}\t{}\t{:.6}\t{:.6}\t{}",
        samples[0],
        samples.len(),
        a.total,
        a.max,
        peak_rss_kb()
    );
    let listing: String = a.vehicle_of_point.iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(dir.join(format!("ours_{mode}_{n}.txt")), listing).expect("write the assignment");
}
