//! Times `cordon_core::assignment::hungarian` on the matrices written by
//! `write_matrices` (the very bytes scipy is timed on by `scripts/bench_assignment.py`).
//!
//! For each `cost_<n>.f64` in DIR (ascending n; only the sizes N... if given): one warm-up solve, then repeated solves
//! until `BUDGET_S` seconds (default 3) have passed, at least 5 and at most 1001 times.
//! Prints one tab-separated line per matrix to stdout:
//! `n  median_ms  min_ms  runs  total_m`, and writes the assignment (the vehicle of
//! each point, one per line) to `DIR/ours_<n>.txt`.
//!
//! Usage: `cargo run --release -p cordon-core --example time_assignment -- DIR [BUDGET_S [N...]]`

use std::path::PathBuf;
use std::time::{Duration, Instant};

use cordon_core::assignment::hungarian;

fn read_matrix(path: &std::path::Path, n: usize) -> Vec<Vec<f64>> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes.len(), n * n * 8, "{}: not an {n} x {n} f64 matrix", path.display());
    let flat: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    flat.chunks_exact(n).map(|r| r.to_vec()).collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect("usage: time_assignment DIR [BUDGET_S [N...]]"));
    let budget = Duration::from_secs_f64(args.next().map_or(3.0, |s| s.parse().expect("BUDGET_S: seconds")));
    let only: Vec<usize> = args.map(|s| s.parse().expect("N: a matrix size")).collect();
    let mut sizes: Vec<usize> = std::fs::read_dir(&dir)
        .expect("DIR")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_prefix("cost_")?.strip_suffix(".f64")?.parse().ok()
        })
        .filter(|n| only.is_empty() || only.contains(n))
        .collect();
    sizes.sort_unstable();
    assert!(!sizes.is_empty(), "no cost_<n>.f64 in {}", dir.display());
    println!("n\tmedian_ms\tmin_ms\truns\ttotal_m");
    for n in sizes {
        let cost = read_matrix(&dir.join(format!("cost_{n}.f64")), n);
        let a = hungarian(&cost).expect("finite square matrix");
        let mut times = Vec::new();
        let start = Instant::now();
        while times.len() < 1001 && (times.len() < 5 || start.elapsed() < budget) {
            let t = Instant::now();
            let b = hungarian(std::hint::black_box(&cost)).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            assert_eq!(b.vehicle_of_point, a.vehicle_of_point);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        println!("{n}\t{median:.4}\t{:.4}\t{}\t{:.6}", times[0], times.len(), a.total);
        let listing: String = a.vehicle_of_point.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(dir.join(format!("ours_{n}.txt")), listing).expect("write assignment");
    }
}
