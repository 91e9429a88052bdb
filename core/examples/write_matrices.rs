//! Writes the benchmark assignment instances (`benches/common`: the matrices that
//! `cargo bench --bench assignment` times) to a directory, one file per size:
//! `cost_<n>.f64`, n x n little-endian f64, row-major (`cost[point][vehicle]`, metres).
//! `numpy.fromfile(path, "<f8").reshape(n, n)` reads one back.
//!
//! Usage: `cargo run --release -p cordon-core --example write_matrices -- DIR`

#[path = "../benches/common/mod.rs"]
mod common;

use std::io::Write;
use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).expect("usage: write_matrices DIR"));
    std::fs::create_dir_all(&dir)?;
    for n in common::ASSIGNMENT_SIZES {
        let cost = common::assignment_instance(n);
        let mut bytes = Vec::with_capacity(n * n * 8);
        for x in cost.iter().flatten() {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        let path = dir.join(format!("cost_{n}.f64"));
        std::fs::File::create(&path)?.write_all(&bytes)?;
        eprintln!("wrote {} ({n} x {n})", path.display());
    }
    Ok(())
}
