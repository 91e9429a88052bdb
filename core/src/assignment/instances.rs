//! The assignment benchmark instances, metres, drawn from fixed seeds of
//! [`crate::rng`]. Compiled twice: by the unit tests of this module and, through
//! `#[path]`, by `core/benches/common` (benches and examples), so both solve the very
//! same numbers. The parent module provides `Rng`, `Stream`, `V2`, `Layout` and
//! `Partition`.

#![allow(dead_code)]

use super::{Layout, Partition, Rng, Stream, V2};

/// The benchmark geometry: n guard points uniform in the 1.5 km x 1.5 km square centred
/// on the origin (the paper's area) and n UGVs uniform in the 4.5 km-radius disc (the
/// paper's initial positions, drawn like `init::initial_state`: sqrt of a uniform
/// radius).
pub fn assignment_coords(seed: u64, n: usize) -> (Vec<V2>, Vec<V2>) {
    let mut rng = Rng::new(seed, Stream::UgvInit, n as u64);
    let points: Vec<V2> = (0..n).map(|_| V2::new(rng.range(-750.0, 750.0), rng.range(-750.0, 750.0))).collect();
    let vehicles: Vec<V2> = (0..n)
        .map(|_| {
            let rad = 4500.0 * rng.uniform().sqrt();
            let th = rng.range(0.0, std::f64::consts::TAU);
            V2::new(rad * th.cos(), rad * th.sin())
        })
        .collect();
    (points, vehicles)
}

/// A swarm layout: the "cells" partition of the paper's section III-A, `k` x `k` cells
/// of 600 m with a detection range of 300 m (one guard point per edge, `2 k (k + 1)`
/// points), and as many UGVs drawn like `init::initial_state` draws them: uniform in the
/// disc of `radius` m around the origin (sqrt of a uniform radius), every pair farther
/// apart than [`SWARM_MIN_SEP`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swarm {
    pub name: &'static str,
    pub k: u32,
    pub radius: f64,
}

/// swarm-1k (1,012 points in a 13.2 km square, disc 10 km) and swarm-10k (9,940 points
/// in a 42 km square, disc 30 km).
pub const SWARMS: [Swarm; 2] =
    [Swarm { name: "swarm-1k", k: 22, radius: 10_000.0 }, Swarm { name: "swarm-10k", k: 70, radius: 30_000.0 }];

/// Minimum UGV pair distance of the swarm layouts (the UGV sensing zone), metres.
pub const SWARM_MIN_SEP: f64 = 200.0;

/// Guard points and UGV positions of `swarm`.
pub fn swarm_coords(seed: u64, swarm: &Swarm) -> (Vec<V2>, Vec<V2>) {
    let layout = Layout::Cells { k: swarm.k, width: 600.0, detection_range: 300.0 };
    let points = Partition::new(layout).map(|p| p.guard_points).unwrap_or_default();
    let mut rng = Rng::new(seed, Stream::UgvInit, 1_000_000 + swarm.k as u64);
    let r0 = swarm.radius;
    let draw = |rng: &mut Rng| {
        let rad = r0 * rng.uniform().sqrt();
        let th = rng.range(0.0, std::f64::consts::TAU);
        V2::new(rad * th.cos(), rad * th.sin())
    };
    let vehicles = place(points.len(), SWARM_MIN_SEP, &mut rng, draw);
    (points, vehicles)
}

/// `n` positions drawn by `draw`, every pair farther apart than `min_sep` (sequential
/// rejection through a hash of cells of side `min_sep`).
fn place(n: usize, min_sep: f64, rng: &mut Rng, draw: impl Fn(&mut Rng) -> V2) -> Vec<V2> {
    let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    let cell_of = |p: V2| ((p.x / min_sep).floor() as i64, (p.y / min_sep).floor() as i64);
    let mut pos: Vec<V2> = Vec::with_capacity(n);
    while pos.len() < n {
        let c = draw(rng);
        let (cx, cy) = cell_of(c);
        let clear = (-1..=1).all(|dx| {
            (-1..=1).all(|dy| {
                cells.get(&(cx + dx, cy + dy)).is_none_or(|v| v.iter().all(|&j| (pos[j] - c).norm() > min_sep))
            })
        });
        if clear {
            cells.entry((cx, cy)).or_default().push(pos.len());
            pos.push(c);
        }
    }
    pos
}
