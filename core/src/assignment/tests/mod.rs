//! Tests of the assignment solvers: the matrix API here, the solver on coordinates,
//! its certificate, the repair and the bottleneck in the submodules.

mod bottleneck;
mod repair;
mod scale;
mod solver;

use super::*;
use crate::partition::{Layout, Partition};
use crate::rng::{Rng, Stream};

/// The benchmark instances (core/benches/common compiles the same file).
#[path = "../instances.rs"]
mod instances;

/// Seed of the benchmark instances (`SEED` of core/benches/common).
const BENCH_SEED: u64 = 20_250_601;

fn brute(cost: &[Vec<f64>]) -> f64 {
    let cols = cost[0].len();
    fn rec(r: usize, cost: &[Vec<f64>], used: &mut Vec<bool>, acc: f64, best: &mut f64) {
        if r == cost.len() {
            *best = best.min(acc);
            return;
        }
        for c in 0..used.len() {
            if !used[c] {
                used[c] = true;
                rec(r + 1, cost, used, acc + cost[r][c], best);
                used[c] = false;
            }
        }
    }
    let mut best = f64::INFINITY;
    rec(0, cost, &mut vec![false; cols], 0.0, &mut best);
    best
}

/// `rows` points in the 2 km square and `cols` vehicles in the 10 km square, metres.
fn random_coords(rng: &mut Rng, rows: usize, cols: usize) -> (Vec<V2>, Vec<V2>) {
    let pts: Vec<V2> = (0..rows).map(|_| V2::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3))).collect();
    let veh: Vec<V2> = (0..cols).map(|_| V2::new(rng.range(-5e3, 5e3), rng.range(-5e3, 5e3))).collect();
    (pts, veh)
}

fn random(rng: &mut Rng, rows: usize, cols: usize) -> Vec<Vec<f64>> {
    let (pts, veh) = random_coords(rng, rows, cols);
    distance_matrix(&pts, &veh)
}

/// Optimal total and the assignment reaching it, by enumeration (n <= 8), with the
/// bottleneck variant's (max, total) too.
fn brute_both(cost: &[Vec<f64>]) -> (f64, (f64, f64)) {
    let cols = cost[0].len();
    fn rec(r: usize, cost: &[Vec<f64>], used: &mut [bool], acc: (f64, f64), best: &mut (f64, (f64, f64))) {
        if r == cost.len() {
            best.0 = best.0.min(acc.0);
            let (mx, tot) = best.1;
            if acc.1 < mx || (acc.1 == mx && acc.0 < tot) {
                best.1 = (acc.1, acc.0);
            }
            return;
        }
        for c in 0..used.len() {
            if !used[c] {
                used[c] = true;
                rec(r + 1, cost, used, (acc.0 + cost[r][c], acc.1.max(cost[r][c])), best);
                used[c] = false;
            }
        }
    }
    let mut best = (f64::INFINITY, (f64::INFINITY, f64::INFINITY));
    rec(0, cost, &mut vec![false; cols], (0.0, f64::NEG_INFINITY), &mut best);
    best
}

/// The certificate of `s` must be exact within `tol` metres.
fn assert_certified(points: &[V2], vehicles: &[V2], s: &Solver, tol: f64) {
    let x: Vec<usize> = (0..s.points()).map(|p| s.vehicle_of(p).unwrap_or(usize::MAX)).collect();
    let v = certify(points, vehicles, &x, &s.duals());
    assert!(v.worst() <= tol, "certificate off by {v:?}");
}

fn is_injective(a: &Assignment, cols: usize) -> bool {
    let mut seen = vec![false; cols];
    a.vehicle_of_point.iter().all(|&v| v < cols && !std::mem::replace(&mut seen[v], true))
}

#[test]
fn hungarian_equals_brute_force_square_and_rectangular() {
    let mut rng = Rng::new(11, Stream::Target, 0);
    for n in 1..=8 {
        for extra in 0..=2 {
            if n + extra > 8 {
                continue;
            }
            for _ in 0..5 {
                let c = random(&mut rng, n, n + extra);
                let a = hungarian(&c).unwrap();
                assert!(is_injective(&a, n + extra));
                let b = brute(&c);
                assert!((a.total - b).abs() < 1e-6 * b.max(1.0), "n={n}+{extra}: {} vs {b}", a.total);
            }
        }
    }
}

#[test]
fn bottleneck_minimises_the_maximum_and_greedy_is_valid() {
    let mut rng = Rng::new(12, Stream::Target, 0);
    for _ in 0..20 {
        let c = random(&mut rng, 12, 14);
        let h = hungarian(&c).unwrap();
        let b = bottleneck(&c).unwrap();
        let g = greedy(&c).unwrap();
        assert!(is_injective(&b, 14) && is_injective(&g, 14));
        assert!(b.max <= h.max + 1e-9);
        assert!(h.total <= b.total + 1e-9 && h.total <= g.total + 1e-9);
    }
}

#[test]
fn rejects_too_few_vehicles_and_non_finite_costs() {
    assert_eq!(hungarian(&[vec![1.0], vec![2.0]]), Err(AssignError::TooFewVehicles { points: 2, vehicles: 1 }));
    assert_eq!(hungarian(&[vec![1.0, f64::NAN]]), Err(AssignError::NonFiniteCost { row: 0, col: 1 }));
}

#[test]
fn large_instance_terminates_with_a_valid_matching() {
    let mut rng = Rng::new(13, Stream::Target, 0);
    let c = random(&mut rng, 200, 210);
    let a = hungarian(&c).unwrap();
    assert!(is_injective(&a, 210));
    assert!(a.total <= greedy(&c).unwrap().total + 1e-9);
}

#[test]
fn hungarian_equals_brute_force_with_negative_costs_and_ties() {
    let mut rng = Rng::new(14, Stream::Target, 0);
    for n in 1..=6 {
        for extra in 0..=2 {
            for _ in 0..5 {
                // integers in -3..3: many ties, negative costs
                let c: Vec<Vec<f64>> =
                    (0..n).map(|_| (0..n + extra).map(|_| (rng.range(-3.0, 3.0)).round()).collect()).collect();
                let a = hungarian(&c).unwrap();
                assert!(is_injective(&a, n + extra));
                assert_eq!(a.total, brute(&c), "{c:?}");
            }
        }
    }
}

#[test]
fn hungarian_agrees_with_kuhn_munkres() {
    use ordered_float::OrderedFloat;
    use pathfinding::prelude::{kuhn_munkres_min, Matrix};
    let mut rng = Rng::new(15, Stream::Target, 0);
    for (rows, cols) in [(60, 60), (90, 100), (150, 150)] {
        let c = random(&mut rng, rows, cols);
        let m = Matrix::from_fn(rows, cols, |(r, k)| OrderedFloat(c[r][k]));
        let (_, km) = kuhn_munkres_min(&m);
        let km_total = evaluate(&c, km).unwrap().total;
        let a = hungarian(&c).unwrap();
        assert!((a.total - km_total).abs() <= 1e-9 * km_total, "{rows}x{cols}: {} vs {km_total}", a.total);
    }
}

#[test]
fn rejects_ragged_matrices() {
    let c = vec![vec![1.0, 2.0], vec![3.0]];
    assert_eq!(hungarian(&c), Err(AssignError::RaggedMatrix { row: 1, len: 1, expected: 2 }));
    assert_eq!(bottleneck(&c), Err(AssignError::RaggedMatrix { row: 1, len: 1, expected: 2 }));
    assert_eq!(greedy(&c), Err(AssignError::RaggedMatrix { row: 1, len: 1, expected: 2 }));
}

#[test]
fn empty_problems_have_empty_assignments() {
    let empty: Vec<Vec<f64>> = vec![];
    assert_eq!(hungarian(&empty).unwrap().vehicle_of_point, Vec::<usize>::new());
    assert_eq!(bottleneck(&empty).unwrap().vehicle_of_point, Vec::<usize>::new());
    let a = assign_points(&[], &[V2::new(1.0, 2.0)]).unwrap();
    assert_eq!((a.vehicle_of_point.len(), a.total, a.max), (0, 0.0, 0.0));
    assert_eq!(assign_points(&[], &[]).unwrap().vehicle_of_point.len(), 0);
}
