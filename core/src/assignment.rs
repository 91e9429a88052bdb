//! Guard-point assignment (paper section III-B): which UGV holds which guard point.
//!
//! Rows are guard points, columns UGVs (rectangular when there are spares). The cost is
//! the Euclidean distance from a UGV's initial position to a point, metres.

use crate::geometry::V2;
use ordered_float::OrderedFloat;
use pathfinding::prelude::{kuhn_munkres_min, Matrix};

/// Why an assignment could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssignError {
    /// More points than vehicles: the fence would have a gap.
    #[error("{points} guard points but only {vehicles} vehicles")]
    TooFewVehicles { points: usize, vehicles: usize },
    /// A cost was NaN or infinite.
    #[error("non-finite cost at ({row}, {col})")]
    NonFiniteCost { row: usize, col: usize },
    /// A matching that is not one distinct vehicle per point.
    #[error("not an assignment: {detail}")]
    NotAMatching { detail: String },
    /// The auction rejected a round or did not end (see [`crate::auction`]).
    #[error(transparent)]
    Auction(crate::auction::RoundError),
}

/// The result: `vehicle_of_point[p]` is the vehicle assigned to point p.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    pub vehicle_of_point: Vec<usize>,
    /// Sum of the assigned costs (metres).
    pub total: f64,
    /// Largest assigned cost (metres): over max speed, the go-time lower bound.
    pub max: f64,
}

/// Cost matrix: `cost[p][v] = |point_p - vehicle_v|`.
pub fn distance_matrix(points: &[V2], vehicles: &[V2]) -> Vec<Vec<f64>> {
    points.iter().map(|p| vehicles.iter().map(|v| (p - v).norm()).collect()).collect()
}

/// `(rows, cols)` of a valid cost matrix: rows <= cols, every cost finite.
pub(crate) fn check(cost: &[Vec<f64>]) -> Result<(usize, usize), AssignError> {
    let rows = cost.len();
    let cols = cost.first().map_or(0, |r| r.len());
    if rows > cols {
        return Err(AssignError::TooFewVehicles { points: rows, vehicles: cols });
    }
    for (r, row) in cost.iter().enumerate() {
        for (c, x) in row.iter().enumerate() {
            if !x.is_finite() {
                return Err(AssignError::NonFiniteCost { row: r, col: c });
            }
        }
    }
    Ok((rows, cols))
}

fn finish(cost: &[Vec<f64>], vehicle_of_point: Vec<usize>) -> Assignment {
    let mut total = 0.0;
    let mut max: f64 = 0.0;
    for (p, &v) in vehicle_of_point.iter().enumerate() {
        total += cost[p][v];
        max = max.max(cost[p][v]);
    }
    Assignment { vehicle_of_point, total, max }
}

/// The [`Assignment`] `vehicle_of_point` makes for `cost` (total and max), after
/// checking that it gives every point its own vehicle. For matchings computed elsewhere
/// (the agents' auction).
pub fn evaluate(cost: &[Vec<f64>], vehicle_of_point: Vec<usize>) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    if vehicle_of_point.len() != rows {
        let detail = format!("{} vehicles for {rows} points", vehicle_of_point.len());
        return Err(AssignError::NotAMatching { detail });
    }
    let mut used = vec![false; cols];
    for (p, &v) in vehicle_of_point.iter().enumerate() {
        if v >= cols || std::mem::replace(&mut used[v], true) {
            return Err(AssignError::NotAMatching { detail: format!("point {p}: vehicle {v} is not free") });
        }
    }
    Ok(finish(cost, vehicle_of_point))
}

/// Minimum-total assignment: the paper's Hungarian algorithm (Kuhn–Munkres, O(n^3)).
pub fn hungarian(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    if rows == 0 {
        return Ok(Assignment { vehicle_of_point: vec![], total: 0.0, max: 0.0 });
    }
    let m = Matrix::from_fn(rows, cols, |(r, c)| OrderedFloat(cost[r][c]));
    let (_, vehicle_of_point) = kuhn_munkres_min(&m);
    Ok(finish(cost, vehicle_of_point))
}

/// Greedy: repeatedly take the globally cheapest remaining (point, vehicle) pair.
pub fn greedy(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    let mut pairs: Vec<(f64, usize, usize)> =
        (0..rows).flat_map(|r| (0..cols).map(move |c| (r, c))).map(|(r, c)| (cost[r][c], r, c)).collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut of_point = vec![usize::MAX; rows];
    let mut used = vec![false; cols];
    for (_, r, c) in pairs {
        if of_point[r] == usize::MAX && !used[c] {
            of_point[r] = c;
            used[c] = true;
        }
    }
    Ok(finish(cost, of_point))
}

/// Whether every row can be matched using only pairs with cost <= limit
/// (augmenting paths, O(n^3) worst case).
fn perfect_under(cost: &[Vec<f64>], limit: f64) -> bool {
    let rows = cost.len();
    let cols = cost[0].len();
    let mut owner = vec![usize::MAX; cols];
    fn augment(r: usize, cost: &[Vec<f64>], limit: f64, seen: &mut [bool], owner: &mut [usize]) -> bool {
        for c in 0..seen.len() {
            if cost[r][c] <= limit && !seen[c] {
                seen[c] = true;
                if owner[c] == usize::MAX || augment(owner[c], cost, limit, seen, owner) {
                    owner[c] = r;
                    return true;
                }
            }
        }
        false
    }
    for r in 0..rows {
        let mut seen = vec![false; cols];
        if !augment(r, cost, limit, &mut seen, &mut owner) {
            return false;
        }
    }
    true
}

/// Bottleneck: minimise the largest assigned distance (the go-time lower bound), then
/// the total among those (Hungarian with every pair above the bottleneck forbidden).
pub fn bottleneck(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, _) = check(cost)?;
    if rows == 0 {
        return Ok(Assignment { vehicle_of_point: vec![], total: 0.0, max: 0.0 });
    }
    let mut values: Vec<f64> = cost.iter().flatten().copied().collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (mut lo, mut hi) = (0usize, values.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if perfect_under(cost, values[mid]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let limit = values[lo];
    // Forbidden pairs cost more than any feasible full assignment.
    let big = values[values.len() - 1] * (rows as f64 + 1.0) + 1.0;
    let masked: Vec<Vec<f64>> =
        cost.iter().map(|r| r.iter().map(|&x| if x <= limit { x } else { big }).collect()).collect();
    let a = hungarian(&masked)?;
    Ok(finish(cost, a.vehicle_of_point))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Rng, Stream};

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

    fn random(rng: &mut Rng, rows: usize, cols: usize) -> Vec<Vec<f64>> {
        let pts: Vec<V2> = (0..rows).map(|_| V2::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3))).collect();
        let veh: Vec<V2> = (0..cols).map(|_| V2::new(rng.range(-5e3, 5e3), rng.range(-5e3, 5e3))).collect();
        distance_matrix(&pts, &veh)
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
}
