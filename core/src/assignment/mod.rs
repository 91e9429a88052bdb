//! Guard-point assignment (paper section III-B): which UGV holds which guard point.
//!
//! Rows are guard points, columns UGVs (rectangular when there are spares). The cost is
//! the Euclidean distance from a UGV's initial position to a point, metres.

//!
//! - [`assign_points`] / [`Solver`]: the minimum-total assignment from the coordinates
//!   (costs computed on the fly, O(n) memory), with its dual certificate ([`Duals`],
//!   checked by [`certify`]) and the one-augmenting-path repair after a vehicle is lost
//!   ([`Solver::remove_vehicle`]). docs/assignment.md describes the algorithm.
//! - [`hungarian`]: the same solver on a given matrix.
//! - [`bottleneck`], [`greedy`], [`evaluate`], [`distance_matrix`].

mod bottleneck;
mod certificate;
mod costs;
mod greedy;
mod jv;
mod kernels;
mod scaling;
#[cfg(target_arch = "x86_64")]
mod simd_x86;
mod solver;
#[cfg(test)]
mod tests;

pub use bottleneck::{bottleneck, bottleneck_points};
pub use certificate::{certify, Violation};
pub use greedy::greedy;
pub use jv::Stats;
pub use solver::{assign_points, assign_points_with_schedule, Duals, Repair, Solver};

use crate::geometry::V2;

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
    /// No augmenting path reaches a free vehicle from this point (an internal
    /// inconsistency: on a complete bipartite problem every free vehicle is reachable).
    #[error("no free vehicle can reach point {point}")]
    NoFreeVehicle { point: usize },
    /// A lost vehicle held this point and no spare is left: the point has no vehicle.
    #[error("no spare vehicle left for point {point}")]
    NoSpareVehicle { point: usize },
    /// No such vehicle, or it was already removed.
    #[error("no vehicle {vehicle} in the problem")]
    UnknownVehicle { vehicle: usize },
    /// Cost matrix rows of different lengths.
    #[error("cost matrix row {row} has {len} entries, row 0 has {expected}")]
    RaggedMatrix { row: usize, len: usize, expected: usize },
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

/// `(rows, cols)` of a valid cost matrix: rows of equal length, rows <= cols, every
/// cost finite.
pub(crate) fn check(cost: &[Vec<f64>]) -> Result<(usize, usize), AssignError> {
    let rows = cost.len();
    let cols = cost.first().map_or(0, |r| r.len());
    if let Some((row, r)) = cost.iter().enumerate().find(|(_, r)| r.len() != cols) {
        return Err(AssignError::RaggedMatrix { row, len: r.len(), expected: cols });
    }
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

/// Smallest and largest cost of a checked, non-empty matrix.
pub(crate) fn range(cost: &[Vec<f64>]) -> (f64, f64) {
    cost.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

pub(crate) fn finish(cost: &[Vec<f64>], vehicle_of_point: Vec<usize>) -> Assignment {
    let mut total = 0.0;
    // the largest cost, 0 for no points (not clamped at 0: a matrix may be negative)
    let mut max = if vehicle_of_point.is_empty() { 0.0 } else { f64::NEG_INFINITY };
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

/// Minimum-total assignment of a cost matrix (`cost[point][vehicle]`, rows <= cols):
/// the paper's Hungarian step, solved exactly by the solver of [`Solver`] (auction warm
/// start, then shortest augmenting paths; docs/assignment.md) on the stored matrix.
pub fn hungarian(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    let (lo, hi) = range(cost);
    let scale = if rows == 0 { 0.0 } else { hi - lo };
    let c = costs::MatrixCosts { cost, cols };
    let (s, _) = solver::solve(&c, scale)?;
    solver::assignment_of(&c, &s).ok_or(AssignError::NotAMatching { detail: "a point without a vehicle".into() })
}
