//! Benchmark instances shared by the benches and by `examples/write_matrices.rs` and
//! `examples/time_assignment.rs` (included there with `#[path]`), so every tool sees
//! the very same numbers. Everything is drawn from fixed seeds of `cordon_core::rng`.

#![allow(dead_code)]

use cordon_core::assignment::distance_matrix;
use cordon_core::collision::Shell;
use cordon_core::navigation::NavParams;
use cordon_core::rng::{Rng, Stream};
use cordon_core::V2;

/// Seed of every benchmark instance.
pub const SEED: u64 = 20_250_601;

/// Sizes of the assignment instances.
pub const ASSIGNMENT_SIZES: [usize; 3] = [38, 200, 1000];

/// n guard points uniform in the 1.5 km x 1.5 km square centred on the origin (the
/// paper's area) and n UGVs uniform in the 4.5 km-radius disc (the paper's initial
/// positions, drawn like `init::initial_state`: sqrt of a uniform radius), as the
/// `cost[point][vehicle]` Euclidean distance matrix (metres).
pub fn assignment_instance(n: usize) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(SEED, Stream::UgvInit, n as u64);
    let points: Vec<V2> = (0..n).map(|_| V2::new(rng.range(-750.0, 750.0), rng.range(-750.0, 750.0))).collect();
    let vehicles: Vec<V2> = (0..n)
        .map(|_| {
            let rad = 4500.0 * rng.uniform().sqrt();
            let th = rng.range(0.0, std::f64::consts::TAU);
            V2::new(rad * th.cos(), rad * th.sin())
        })
        .collect();
    distance_matrix(&points, &vehicles)
}

/// The paper's UGV navigation parameters: eps = 200 m, R = 100 m, L = 100 m, k = 4.
pub fn nav_params() -> NavParams {
    NavParams { length_unit: 100.0, shell: Shell::new(200.0, 100.0, 100.0), k: 4.0, gain: 0.5 }
}

/// Sizes of the navigation instances.
pub const NAV_SIZES: [usize; 3] = [38, 1000, 10_000];

/// Side of the square per sqrt(vehicle), metres: 170 m gives about 3 neighbours
/// within eps = 200 m per vehicle at every N (38 vehicles: a 1.05 km square).
pub const NAV_PITCH: f64 = 170.0;

/// Minimum pair distance of the navigation instances: 1.1 R, so no shell is breached
/// (a converging fence, not a pile-up).
pub const NAV_MIN_SEP: f64 = 110.0;

/// n UGV positions uniform in a square of side `NAV_PITCH * sqrt(n)` with every pair
/// farther apart than `NAV_MIN_SEP` (sequential rejection), and n goals uniform in the
/// same square.
pub fn nav_instance(n: usize) -> (Vec<V2>, Vec<V2>) {
    let side = NAV_PITCH * (n as f64).sqrt();
    let mut rng = Rng::new(SEED, Stream::Target, n as u64);
    let draw = |rng: &mut Rng| V2::new(rng.range(-0.5, 0.5) * side, rng.range(-0.5, 0.5) * side);
    // rejection through a hash of cells of side NAV_MIN_SEP (keeps N = 10^4 instant)
    let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    let cell_of = |p: V2| ((p.x / NAV_MIN_SEP).floor() as i64, (p.y / NAV_MIN_SEP).floor() as i64);
    let mut pos: Vec<V2> = Vec::with_capacity(n);
    while pos.len() < n {
        let c = draw(&mut rng);
        let (cx, cy) = cell_of(c);
        let clear = (-1..=1).all(|dx| {
            (-1..=1).all(|dy| {
                cells.get(&(cx + dx, cy + dy)).is_none_or(|v| v.iter().all(|&j| (pos[j] - c).norm() > NAV_MIN_SEP))
            })
        });
        if clear {
            cells.entry((cx, cy)).or_default().push(pos.len());
            pos.push(c);
        }
    }
    let goals = (0..n).map(|_| draw(&mut rng)).collect();
    (pos, goals)
}
