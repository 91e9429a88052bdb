//! Writes the assignment benchmark instances to a directory, one set of files per
//! instance of size n (every n distinct):
//! - `points_<n>.f64`, `vehicles_<n>.f64`: the coordinates, n x 2 little-endian f64
//!   (x, y per row, metres) — what `time_assignment` solves from;
//! - `cost_<n>.f64`: the cost matrix, n x n little-endian f64, row-major
//!   (`cost[point][vehicle]`, metres, bit for bit `assignment::distance_matrix`) — what
//!   scipy is timed on. `numpy.fromfile(path, "<f8").reshape(n, n)` reads one back.
//!
//! Instances: the benchmark geometry of the criterion bench (n = 38, 200, 1000) and
//! the swarm layouts (swarm-1k: n = 1012, swarm-10k: n = 9940). The swarm-10k matrix
//! is 790 MB; it is written row by row and skipped if already there with the right size.
//!
//! Usage: `cargo run --release -p cordon-core --example write_matrices -- DIR [N...]`
//! (only the sizes N... if given).

#[path = "../benches/common/mod.rs"]
mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use cordon_core::V2;

fn write_coords(path: &Path, pts: &[V2]) -> std::io::Result<()> {
    let bytes: Vec<u8> = pts.iter().flat_map(|p| [p.x, p.y]).flat_map(f64::to_le_bytes).collect();
    std::fs::write(path, bytes)
}

fn write_matrix(path: &Path, points: &[V2], vehicles: &[V2]) -> std::io::Result<()> {
    let want = (points.len() * vehicles.len() * 8) as u64;
    if std::fs::metadata(path).is_ok_and(|m| m.len() == want) {
        eprintln!("kept {} ({} x {})", path.display(), points.len(), vehicles.len());
        return Ok(());
    }
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    for p in points {
        // one row of distance_matrix, the same expression
        let row: Vec<u8> = vehicles.iter().flat_map(|v| (p - v).norm().to_le_bytes()).collect();
        out.write_all(&row)?;
    }
    out.flush()?;
    eprintln!("wrote {} ({} x {})", path.display(), points.len(), vehicles.len());
    Ok(())
}

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().expect("usage: write_matrices DIR [N...]"));
    let only: Vec<usize> = args.map(|s| s.parse().expect("N: an instance size")).collect();
    std::fs::create_dir_all(&dir)?;
    let mut instances: Vec<(String, Vec<V2>, Vec<V2>)> = common::ASSIGNMENT_SIZES
        .iter()
        .map(|&n| {
            let (p, v) = common::assignment_coords(common::SEED, n);
            (format!("benchmark geometry, n = {n}"), p, v)
        })
        .collect();
    for s in &common::SWARMS {
        let (p, v) = common::swarm_coords(common::SEED, s);
        instances.push((s.name.to_string(), p, v));
    }
    for (name, points, vehicles) in instances {
        let n = points.len();
        if !only.is_empty() && !only.contains(&n) {
            continue;
        }
        write_coords(&dir.join(format!("points_{n}.f64")), &points)?;
        write_coords(&dir.join(format!("vehicles_{n}.f64")), &vehicles)?;
        write_matrix(&dir.join(format!("cost_{n}.f64")), &points, &vehicles)?;
        std::fs::write(dir.join(format!("name_{n}.txt")), format!("{name}\n"))?;
    }
    Ok(())
}
