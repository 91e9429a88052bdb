//! Bottleneck assignment: minimise the largest assigned distance (the go-time lower
//! bound), then the total among the assignments that reach that minimum.
//!
//! 1. The minimum-total assignment (the solver of [`super::Solver`]) with its duals.
//! 2. The bottleneck value: keep its pairs no longer than the lower bound
//!    `max(max_p min_v c, max_v min_p c)` (the second term only without spares), then
//!    for each point left free one minimax augmenting path (Dijkstra where a path costs
//!    its longest new pair; labels start at the current threshold, which rises to the
//!    path's value). By Berge's lemma each path's value is at most the optimum, and the
//!    last threshold is a perfect matching's: it is the optimum.
//! 3. The total: the pairs longer than the bottleneck become "forbidden" (cost `big`,
//!    more than any allowed assignment can cost); the duals of step 1 stay feasible
//!    because costs only grew, so only the points of step 1 that held a forbidden pair
//!    are freed and augmented again.

use super::costs::{ConstRow, Costs, Masked, MatrixCosts};
use super::jv::{self, State, NONE};
use super::kernels::{self, Min2};
use super::solver::{self, assignment_of, check_coordinates};
use super::{check, costs::EuclidCosts, finish, AssignError, Assignment};
use crate::geometry::V2;

/// Bottleneck: minimise the largest assigned cost, then the total among those, on a
/// cost matrix `cost[point][vehicle]` (rows <= cols).
pub fn bottleneck(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    if rows == 0 {
        return Ok(Assignment { vehicle_of_point: vec![], total: 0.0, max: 0.0 });
    }
    let (lo, hi) = super::range(cost);
    let c = MatrixCosts { cost, cols };
    let s = solve(&c, hi - lo, lo, hi)?;
    Ok(finish(cost, s.x[..rows].to_vec()))
}

/// [`bottleneck`] on the Euclidean distances between `points` and `vehicles` (metres),
/// computed on the fly.
pub fn bottleneck_points(points: &[V2], vehicles: &[V2]) -> Result<Assignment, AssignError> {
    let scale = check_coordinates(points, vehicles)?;
    if points.is_empty() {
        return Ok(Assignment { vehicle_of_point: vec![], total: 0.0, max: 0.0 });
    }
    let c = EuclidCosts::new(points, vehicles);
    // the largest distance: bounded by the box diagonal, unless that overflows
    let highest = if scale.is_finite() {
        scale
    } else {
        let c = &c;
        (0..c.rows()).flat_map(|i| (0..c.cols()).map(move |j| c.cost(i, j))).fold(0.0, f64::max)
    };
    let s = solve(&c, scale, 0.0, highest)?;
    assignment_of(&c, &s).ok_or(AssignError::NotAMatching { detail: "a point without a vehicle".into() })
}

/// Steps 1 to 3 on `c` (cost range `scale`, every cost in `[lowest, highest]`).
fn solve<C: Costs>(c: &C, scale: f64, lowest: f64, highest: f64) -> Result<State, AssignError> {
    let (mut s, mut st) = solver::solve(c, scale)?;
    let limit = bottleneck_value(c, &s)?;
    for i in 0..s.real_rows {
        let j = s.x[i];
        if c.cost(i, j) > limit {
            s.x[i] = NONE;
            s.y[j] = NONE;
        }
    }
    // an assignment with a forbidden pair costs at least big + (n - 1) lowest, more than
    // n limit, which an allowed one costs at most; and no cost may decrease (the duals)
    let n = s.real_rows as f64;
    let big = (limit + n * (limit - lowest) + limit.abs().max(1.0)).max(highest);
    jv::augment_all(&Masked { inner: c, limit, big }, &mut s, &mut st)?;
    match (0..s.real_rows).find(|&i| c.cost(i, s.x[i]) > limit) {
        Some(p) => Err(AssignError::NotAMatching { detail: format!("point {p} above the bottleneck {limit}") }),
        None => Ok(s),
    }
}

/// Step 2: the smallest `t` such that every point can get a vehicle within `t`, from
/// the minimum-total state `s`.
fn bottleneck_value<C: Costs>(c: &C, s: &State) -> Result<f64, AssignError> {
    let (nr, n) = (s.real_rows, s.size());
    let zeros = vec![0.0; n];
    let mut t = f64::NEG_INFINITY;
    for i in 0..nr {
        let m: Min2 = kernels::min2(&c.row(i), &zeros);
        t = t.max(m.u1);
    }
    let mut d = vec![f64::INFINITY; n];
    let mut pred = vec![NONE; n];
    if nr == n {
        // without spares every vehicle takes a point: its nearest bounds the maximum
        for i in 0..nr {
            kernels::relax::<false, _>(&c.row(i), 0.0, i, &zeros, &mut d, &mut pred);
        }
        t = d.iter().fold(t, |t, &x| t.max(x));
    }
    let (mut x, mut y) = (s.x.clone(), s.y.clone());
    let mut free = Vec::new();
    for (i, xi) in x.iter_mut().enumerate().take(nr) {
        if c.cost(i, *xi) > t {
            y[*xi] = NONE;
            *xi = NONE;
            free.push(i);
        }
    }
    let mut w = vec![0.0; n];
    for f in free {
        d.fill(f64::INFINITY);
        w.fill(0.0);
        let (mut i, mut base) = (f, t);
        let sink = loop {
            let (m, jm) = if i < nr {
                kernels::relax::<true, _>(&c.row(i), base, i, &w, &mut d, &mut pred)
            } else {
                // a dummy's pairs never count: below every real cost
                kernels::relax::<true, _>(&ConstRow(f64::MIN), base, i, &w, &mut d, &mut pred)
            };
            if jm == NONE {
                return Err(AssignError::NoFreeVehicle { point: f });
            }
            d[jm] = f64::INFINITY;
            w[jm] = f64::NEG_INFINITY;
            if y[jm] == NONE {
                t = m;
                break jm;
            }
            i = y[jm];
            base = m;
        };
        let mut j = sink;
        loop {
            let i = pred[j];
            y[j] = i;
            let prev = std::mem::replace(&mut x[i], j);
            if i == f {
                break;
            }
            j = prev;
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment::costs::RowCost;

    #[test]
    fn a_dummy_row_never_raises_the_bottleneck() {
        // a row of f64::MIN against w = 0 keeps the label at the base
        let w = vec![0.0; 3];
        let mut d = vec![f64::INFINITY; 3];
        let mut pred = vec![NONE; 3];
        let (m, j) = kernels::relax::<true, _>(&ConstRow(f64::MIN), 2.5, 0, &w, &mut d, &mut pred);
        assert_eq!((m, j), (2.5, 0));
        assert!(ConstRow(f64::MIN).at(1) < -1e300);
    }
}
