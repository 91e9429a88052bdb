//! The optimality certificate of an assignment: dual variables with every reduced cost
//! `c_ij - u_i - v_j >= 0`, zero on the assigned pairs, and (with spares) `v_j <= 0`
//! everywhere and `v_j = 0` on the spares. Linear-programming duality then proves the
//! total minimal; checking it costs one pass over all pairs, on the fly.

use super::costs::{padded, Costs, EuclidCosts};
use super::kernels;
use super::solver::Duals;
use crate::geometry::V2;

/// How far a candidate certificate is from an exact one, metres (0 for exact duals; a
/// few ulps of the costs after floating-point solves).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// `max(0, -min c_ij - u_i - v_j)` over every point and live vehicle.
    pub negative_reduced_cost: f64,
    /// `max |c_ij - u_i - v_j|` over the assigned pairs.
    pub assigned_slack: f64,
    /// With spares: `max(0, max v_j)` over live vehicles and `max |v_j|` over spares.
    pub spare_dual: f64,
}

impl Violation {
    /// The largest of the three.
    pub fn worst(&self) -> f64 {
        self.negative_reduced_cost.max(self.assigned_slack).max(self.spare_dual)
    }
}

/// Check `duals` against the assignment `vehicle_of_point` of `points` to `vehicles`
/// (Euclidean costs, metres; removed vehicles have `v = -inf`, a point without a
/// vehicle is given as `usize::MAX` and is skipped). O(points x vehicles) time, O(n)
/// memory. Inconsistent lengths give an infinite violation.
pub fn certify(points: &[V2], vehicles: &[V2], vehicle_of_point: &[usize], duals: &Duals) -> Violation {
    let inf = f64::INFINITY;
    if duals.u.len() != points.len() || duals.v.len() != vehicles.len() || vehicle_of_point.len() != points.len() {
        return Violation { negative_reduced_cost: inf, assigned_slack: inf, spare_dual: inf };
    }
    let c = EuclidCosts::new(points, vehicles);
    let mut w = duals.v.clone();
    w.resize(padded(vehicles.len()), f64::NEG_INFINITY);
    let mut held = vec![false; vehicles.len()];
    let mut worst = Violation { negative_reduced_cost: 0.0, assigned_slack: 0.0, spare_dual: 0.0 };
    for (i, &j) in vehicle_of_point.iter().enumerate() {
        if j >= vehicles.len() {
            continue;
        }
        held[j] = true;
        let m = kernels::min2(&c.row(i), &w);
        worst.negative_reduced_cost = worst.negative_reduced_cost.max(duals.u[i] - m.u1);
        let slack = (c.cost(i, j) - duals.u[i] - duals.v[j]).abs();
        worst.assigned_slack = worst.assigned_slack.max(slack);
    }
    let live = duals.v.iter().filter(|v| **v != f64::NEG_INFINITY).count();
    let assigned = vehicle_of_point.iter().filter(|&&j| j < vehicles.len()).count();
    if live > assigned {
        for (j, &v) in duals.v.iter().enumerate() {
            if v != f64::NEG_INFINITY {
                worst.spare_dual = worst.spare_dual.max(v);
                if !held[j] {
                    worst.spare_dual = worst.spare_dual.max(v.abs());
                }
            }
        }
    }
    worst
}
