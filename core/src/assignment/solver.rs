//! The public solver on coordinates: optimal (minimum total distance) assignment of
//! guard points to vehicles with the cost computed on the fly, its dual certificate, and
//! the repair after a vehicle is lost.

use super::costs::{dist, with_costs, Costs, PointCosts};
use super::jv::{self, State, Stats, Work, NONE};
use super::scaling::{self, Schedule};
use super::{AssignError, Assignment};
use crate::geometry::V2;

/// Dual variables of an optimal assignment, metres: `u[p] + v[k] <= |point_p - vehicle_k|`
/// for every pair, with equality on the assigned pairs. With spares (more vehicles than
/// points), `v[k] <= 0` for every vehicle and `v[k] = 0` for every spare: the optimality
/// certificate of the rectangular problem. A removed vehicle has `v = -inf` (it
/// constrains nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct Duals {
    /// One per guard point (0 for a point left without a vehicle).
    pub u: Vec<f64>,
    /// One per vehicle.
    pub v: Vec<f64>,
}

/// What [`Solver::remove_vehicle`] changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Repair {
    /// The point the lost vehicle held (None: it was a spare, nothing moved).
    pub orphan: Option<usize>,
    /// `(point, new vehicle)` for every point whose vehicle changed, the orphan first.
    pub moved: Vec<(usize, usize)>,
}

/// The optimal assignment of guard points (rows) to vehicles (columns) on the Euclidean
/// distance, metres, kept with its duals so that it can be repaired when a vehicle is
/// lost. The costs are computed on the fly from the coordinates (memory O(points +
/// vehicles)); only a problem whose matrix fits in 32 MiB (about n = 2,000) keeps its
/// distances, a load being cheaper than a sqrt. Either way the same bits.
///
/// Deterministic: the same input gives the same matching and the same bits on every run
/// (ties go to the lowest index).
#[derive(Debug, Clone, PartialEq)]
pub struct Solver {
    costs: PointCosts,
    state: State,
    stats: Stats,
}

/// The optimal assignment of `points` to `vehicles` (minimum total distance, metres):
/// [`Solver::new`] without the state.
pub fn assign_points(points: &[V2], vehicles: &[V2]) -> Result<Assignment, AssignError> {
    let s = Solver::new(points, vehicles)?;
    s.assignment().ok_or(AssignError::NotAMatching { detail: "a point without a vehicle".into() })
}

/// Every coordinate finite and every distance representable: else the first pair
/// (point, vehicle) whose distance is not finite. Returns an upper bound of every
/// distance (the diagonal of the bounding box; +inf if that overflows), metres.
pub(crate) fn check_coordinates(points: &[V2], vehicles: &[V2]) -> Result<f64, AssignError> {
    if points.len() > vehicles.len() {
        return Err(AssignError::TooFewVehicles { points: points.len(), vehicles: vehicles.len() });
    }
    let (mut lo, mut hi) = (V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY));
    let mut finite = true;
    for p in points.iter().chain(vehicles) {
        finite &= p.x.is_finite() && p.y.is_finite();
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let diag = if points.is_empty() { 0.0 } else { dist(lo.x, lo.y, hi.x, hi.y) };
    if finite && diag.is_finite() {
        return Ok(diag);
    }
    for (r, p) in points.iter().enumerate() {
        for (c, v) in vehicles.iter().enumerate() {
            if !dist(p.x, p.y, v.x, v.y).is_finite() {
                return Err(AssignError::NonFiniteCost { row: r, col: c });
            }
        }
    }
    // every distance finite but the box is not representable: no usable scale
    Ok(f64::INFINITY)
}

/// Solve the squared problem of `c` from scratch: auction warm start, then the exact
/// phase (free the rows that are not tight, one augmentation each).
pub(crate) fn solve<C: Costs>(c: &C, scale: f64) -> Result<(State, Stats), AssignError> {
    let mut s = State::new(c.rows(), c.cols());
    let mut st = Stats::default();
    if c.rows() > 0 && scale.is_finite() && scale > 0.0 {
        let schedule = Schedule::for_scale(scale, s.size());
        scaling::auction(c, &mut s, &schedule, &mut st);
        s.keep_only_tight(c);
    }
    jv::augment_all(c, &mut s, &mut st)?;
    Ok((s, st))
}

/// The assignment of the real rows of a solved state, with totals summed in point order.
pub(crate) fn assignment_of<C: Costs>(c: &C, s: &State) -> Option<Assignment> {
    let x = &s.x[..s.real_rows];
    if x.contains(&NONE) {
        return None;
    }
    let mut total = 0.0;
    // the largest cost, 0 for no points (not clamped at 0: a matrix may be negative)
    let mut max = if x.is_empty() { 0.0 } else { f64::NEG_INFINITY };
    for (i, &j) in x.iter().enumerate() {
        let cost = c.cost(i, j);
        total += cost;
        max = max.max(cost);
    }
    Some(Assignment { vehicle_of_point: x.to_vec(), total, max })
}

/// The duals of a solved state in the form of [`Duals`].
pub(crate) fn duals_of<C: Costs>(c: &C, s: &State) -> Duals {
    let n = s.size();
    let live_dummy = (s.real_rows..n).any(|i| s.row_alive[i] && s.x[i] != NONE);
    // the columns the dummies hold all share the largest v: shift it to 0
    let shift = if live_dummy {
        (s.real_rows..n).filter(|&i| s.row_alive[i] && s.x[i] != NONE).map(|i| s.v[s.x[i]]).fold(f64::MIN, f64::max)
    } else {
        0.0
    };
    let v: Vec<f64> = s.v[..n].iter().map(|&v| if v == f64::NEG_INFINITY { v } else { v - shift }).collect();
    let u = (0..s.real_rows).map(|i| if s.x[i] == NONE { 0.0 } else { c.cost(i, s.x[i]) - v[s.x[i]] }).collect();
    Duals { u, v }
}

impl Solver {
    /// Solve: the optimal assignment of `points` to `vehicles` (metres), at least as
    /// many vehicles as points; the extra vehicles are spares.
    pub fn new(points: &[V2], vehicles: &[V2]) -> Result<Self, AssignError> {
        let scale = check_coordinates(points, vehicles)?;
        let costs = PointCosts::new(points, vehicles);
        let (state, stats) = with_costs!(&costs, |c| solve(c, scale))?;
        Ok(Solver { costs, state, stats })
    }

    /// Number of guard points.
    pub fn points(&self) -> usize {
        self.state.real_rows
    }

    /// Number of vehicles, removed ones included (indices never shift).
    pub fn vehicles(&self) -> usize {
        self.state.size()
    }

    /// The vehicle holding `point` (None: out of range, or a gap no vehicle was left for).
    pub fn vehicle_of(&self, point: usize) -> Option<usize> {
        self.state.x[..self.state.real_rows].get(point).copied().filter(|&j| j != NONE)
    }

    /// The current assignment (vehicle indices as given to [`Solver::new`]); None while a
    /// point has no vehicle (see [`Solver::remove_vehicle`]).
    pub fn assignment(&self) -> Option<Assignment> {
        with_costs!(&self.costs, |c| assignment_of(c, &self.state))
    }

    /// The dual certificate of the current assignment (see [`Duals`]).
    pub fn duals(&self) -> Duals {
        with_costs!(&self.costs, |c| duals_of(c, &self.state))
    }

    /// Counters of the solve and the repairs so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Vehicle `vehicle` is lost: its column leaves the problem. A spare simply goes; if
    /// it held a point, one augmenting path from that point (a Dijkstra on the reduced
    /// costs of the kept duals) hands it to the best chain of vehicles ending at a spare,
    /// which is the optimal assignment of the remaining problem. Without a spare the point
    /// stays without a vehicle (a fence gap) and [`AssignError::NoSpareVehicle`] says so;
    /// the other points keep theirs, still optimally.
    pub fn remove_vehicle(&mut self, vehicle: usize) -> Result<Repair, AssignError> {
        let s = &mut self.state;
        if vehicle >= s.size() || s.v[vehicle] == f64::NEG_INFINITY {
            return Err(AssignError::UnknownVehicle { vehicle });
        }
        let i = std::mem::replace(&mut s.y[vehicle], NONE);
        s.v[vehicle] = f64::NEG_INFINITY;
        if i == NONE {
            return Ok(Repair { orphan: None, moved: Vec::new() });
        }
        s.x[i] = NONE;
        if i >= s.real_rows {
            s.row_alive[i] = false;
            return Ok(Repair { orphan: None, moved: Vec::new() });
        }
        // one dummy leaves with the vehicle; the spare it held becomes free
        let Some(d) = (s.real_rows..s.size()).rev().find(|&d| s.row_alive[d] && s.x[d] != NONE) else {
            s.row_alive[i] = false;
            return Err(AssignError::NoSpareVehicle { point: i });
        };
        let spare = std::mem::replace(&mut s.x[d], NONE);
        s.y[spare] = NONE;
        s.row_alive[d] = false;
        let mut ws = Work::new(s.v.len());
        let mut rows = Vec::new();
        with_costs!(&self.costs, |c| jv::augment(c, s, i, &mut ws, &mut self.stats, Some(&mut rows)))?;
        let moved = rows.into_iter().filter(|&r| r < s.real_rows).map(|r| (r, s.x[r])).collect();
        Ok(Repair { orphan: Some(i), moved })
    }
}

/// For the benchmarks and docs/assignment.md only: [`assign_points`] with the auction
/// schedule given as fractions of the cost scale (`eps0`, `eps_end`) and its factor
/// `theta`; `eps0 = 0` skips the auction (plain shortest augmenting paths from `v = 0`).
#[doc(hidden)]
pub fn assign_points_with_schedule(
    points: &[V2],
    vehicles: &[V2],
    eps0: f64,
    eps_end: f64,
    theta: f64,
) -> Result<(Assignment, Stats), AssignError> {
    let scale = check_coordinates(points, vehicles)?;
    let costs = PointCosts::new(points, vehicles);
    with_costs!(&costs, |c| {
        let mut s = State::new(c.rows(), c.cols());
        let mut st = Stats::default();
        if eps0 > 0.0 && scale.is_finite() {
            let n = s.size();
            let sch = Schedule { eps0: scale * eps0, eps_end: scale * eps_end, theta, max_bids: 400 * n as u64 + 1000 };
            scaling::auction(c, &mut s, &sch, &mut st);
            s.keep_only_tight(c);
        }
        jv::augment_all(c, &mut s, &mut st)?;
        let a = assignment_of(c, &s).ok_or(AssignError::NotAMatching { detail: "a point without a vehicle".into() })?;
        Ok((a, st))
    })
}
