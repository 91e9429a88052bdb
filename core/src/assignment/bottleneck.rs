//! Bottleneck assignment: minimise the largest assigned distance (the go-time lower
//! bound), then the total among the assignments that reach that minimum.
//!
//! 1. The minimum-total assignment (the solver of [`super::Solver`]) with its duals.
//! 2. A lower bound `t` of the bottleneck: every point needs a vehicle, so
//!    `t = max_p min_v c`; without spares every vehicle needs a point too, so also
//!    `max_v min_p c`.
//! 3. The pairs longer than `t` become "forbidden": cost `big`, so high that an
//!    assignment with k forbidden pairs costs more than any with fewer (and no lower
//!    than the real cost). Costs only grew, so the duals of step 1 stay feasible: only
//!    the points that held a forbidden pair are freed and augmented again (JV
//!    Dijkstra). No forbidden pair left: `t` is the bottleneck and this is the answer.
//! 4. Otherwise the matching without its forbidden pairs is a maximum one within `t`.
//!    For each point left free, one minimax augmenting path (Dijkstra where a path
//!    costs its longest new pair, labels starting at the threshold, which rises to the
//!    path's value): by Berge's lemma each value is at most the bottleneck, and the last
//!    threshold admits a perfect matching, so it is the bottleneck. Step 3 again (from
//!    step 1's state) with that threshold gives the least total.

use super::costs::{with_costs, ConstRow, Costs, Masked, MatrixCosts, PointCosts};
use super::jv::{self, State, Stats, NONE};
use super::kernels;
use super::solver::{self, assignment_of, check_coordinates};
use super::{check, finish, AssignError, Assignment};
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
    let costs = PointCosts::new(points, vehicles);
    with_costs!(&costs, |c| {
        // the largest distance: bounded by the box diagonal, unless that overflows
        let highest = if scale.is_finite() {
            scale
        } else {
            (0..c.rows()).flat_map(|i| (0..c.cols()).map(move |j| c.cost(i, j))).fold(0.0, f64::max)
        };
        let s = solve(c, scale, 0.0, highest)?;
        assignment_of(c, &s).ok_or(AssignError::NotAMatching { detail: "a point without a vehicle".into() })
    })
}

/// Steps 1 to 4 on `c` (cost range `scale`, every cost in `[lowest, highest]`).
fn solve<C: Costs>(c: &C, scale: f64, lowest: f64, highest: f64) -> Result<State, AssignError> {
    let (s0, mut st) = solver::solve(c, scale)?;
    let t = lower_bound(c, &s0);
    let s = within(c, &s0, t, lowest, highest, &mut st)?;
    let over: Vec<usize> = (0..s.real_rows).filter(|&i| c.cost(i, s.x[i]) > t).collect();
    if over.is_empty() {
        return Ok(s);
    }
    let t = raise(c, &s, over, t)?;
    let s = within(c, &s0, t, lowest, highest, &mut st)?;
    match (0..s.real_rows).find(|&i| c.cost(i, s.x[i]) > t) {
        Some(p) => Err(AssignError::NotAMatching { detail: format!("point {p} above the bottleneck {t}") }),
        None => Ok(s),
    }
}

/// Step 2: `max_p min_v c`, and `max_v min_p c` too without spares.
fn lower_bound<C: Costs>(c: &C, s: &State) -> f64 {
    let (nr, n) = (s.real_rows, s.size());
    let zeros = s.live_zeros();
    let mut t = (0..nr).map(|i| kernels::min2(&c.row(i), &zeros).u1).fold(f64::NEG_INFINITY, f64::max);
    if nr == n {
        let mut d = vec![f64::INFINITY; zeros.len()];
        let mut pred = vec![NONE; zeros.len()];
        for i in 0..nr {
            kernels::relax::<false, _>(&c.row(i), 0.0, i, &zeros, &mut d, &mut pred);
        }
        t = d.iter().zip(&zeros).filter(|(_, &z)| z == 0.0).fold(t, |t, (&x, _)| t.max(x));
    }
    t
}

/// Step 3: the least-total assignment of `c` with every pair above `limit` forbidden,
/// warm-started from the optimal state `s0` of `c` itself.
fn within<C: Costs>(
    c: &C,
    s0: &State,
    limit: f64,
    lowest: f64,
    highest: f64,
    st: &mut Stats,
) -> Result<State, AssignError> {
    let mut s = s0.clone();
    for i in 0..s.real_rows {
        let j = s.x[i];
        if c.cost(i, j) > limit {
            s.x[i] = NONE;
            s.y[j] = NONE;
        }
    }
    // k forbidden pairs cost at least k big + (n - k) lowest, more than k - 1 of them
    // and n - k + 1 allowed pairs (at most limit each); and no cost may decrease
    let n = s.real_rows as f64;
    let big = (limit + n * (limit - lowest) + limit.abs().max(1.0)).max(highest);
    jv::augment_all(&Masked { inner: c, limit, big }, &mut s, st)?;
    Ok(s)
}

/// Step 4: the bottleneck, from `s` (a maximum matching within `t` once the points
/// `over` are freed).
fn raise<C: Costs>(c: &C, s: &State, over: Vec<usize>, mut t: f64) -> Result<f64, AssignError> {
    let nr = s.real_rows;
    let (mut x, mut y) = (s.x.clone(), s.y.clone());
    for &i in &over {
        y[x[i]] = NONE;
        x[i] = NONE;
    }
    let zeros = s.live_zeros();
    let mut d = vec![f64::INFINITY; zeros.len()];
    let mut pred = vec![NONE; zeros.len()];
    let mut w = zeros.clone();
    for f in over {
        d.fill(f64::INFINITY);
        w.copy_from_slice(&zeros);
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
        let w = [0.0, 0.0, 0.0, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, -1.0 / 0.0];
        let mut d = vec![f64::INFINITY; 8];
        let mut pred = vec![NONE; 8];
        let (m, j) = kernels::relax::<true, _>(&ConstRow(f64::MIN), 2.5, 0, &w, &mut d, &mut pred);
        assert_eq!((m, j), (2.5, 0));
        assert!(ConstRow(f64::MIN).at(1) < -1e300);
    }
}
