//! Benchmark instances shared by the benches and by `examples/write_matrices.rs` and
//! `examples/time_assignment.rs` (included there with `#[path]`), so every tool sees
//! the very same numbers. Everything is drawn from fixed seeds of `cordon_core::rng`.

#![allow(dead_code)]

use cordon_core::assignment::distance_matrix;
use cordon_core::collision::Shell;
use cordon_core::navigation::NavParams;
use cordon_core::partition::{Layout, Partition};
use cordon_core::rng::{Rng, Stream};
use cordon_core::V2;

/// Seed of every benchmark instance.
pub const SEED: u64 = 20_250_601;

/// Sizes of the assignment instances.
pub const ASSIGNMENT_SIZES: [usize; 3] = [38, 200, 1000];

// The assignment instances live in core (core/src/assignment/instances.rs) so that the
// unit tests there solve the very same ones; it names what it needs through `super::`.
#[path = "../../src/assignment/instances.rs"]
mod instances;
#[allow(unused_imports)]
pub use instances::{assignment_coords, swarm_coords, Swarm, SWARMS, SWARM_MIN_SEP};

/// [`assignment_coords`] (n guard points uniform in the 1.5 km square, n UGVs uniform in
/// the 4.5 km disc) as the `cost[point][vehicle]` Euclidean distance matrix (metres).
pub fn assignment_instance(n: usize) -> Vec<Vec<f64>> {
    let (points, vehicles) = assignment_coords(SEED, n);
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
