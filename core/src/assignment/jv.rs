//! The solver's state and its exact phase: shortest augmenting paths (Dijkstra on the
//! reduced costs `c_ij - u_i - v_j`, Jonker–Volgenant style, dense column scans).
//!
//! The problem is kept square: a rectangular one (more vehicles than points) gets one
//! dummy row of zero costs per spare vehicle; the column a dummy holds is a spare.
//!
//! Row duals are implicit: an assigned row's `u_i = c(i, x_i) - v(x_i)`, and every
//! assigned row's column is a minimum of `c(i, j) - v(j)` over the live columns (dual
//! feasibility, with equality on the matched pair). A removed column has
//! `v = -inf`: it constrains nothing and no scan ever picks it.

use super::costs::{padded, ConstRow, Costs, RowCost};
use super::kernels::{self, Min2};
use super::AssignError;

/// No row / no column.
pub(crate) const NONE: usize = usize::MAX;

/// Matching and column duals (metres) of the squared problem. The column arrays are
/// [`padded`] with dead columns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct State {
    /// Rows below this are guard points, the others dummies.
    pub real_rows: usize,
    /// Column of each row (NONE: free, or no longer in the problem).
    pub x: Vec<usize>,
    /// Row of each column (NONE: free, removed or padding).
    pub y: Vec<usize>,
    /// Column duals; `-inf` for a removed or padding column.
    pub v: Vec<f64>,
    /// Rows in the problem (a dummy leaves with a lost vehicle, a point when no
    /// vehicle is left for it).
    pub row_alive: Vec<bool>,
}

/// Counters of one solve (for the benchmarks and docs/assignment.md).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Bids of the eps-scaling auction (one row scan each).
    pub bids: u64,
    /// Auction phases run.
    pub phases: u64,
    /// Rows the exact phase started a Dijkstra from.
    pub augmentations: u64,
    /// Rows scanned by all Dijkstras together.
    pub scanned_rows: u64,
}

impl State {
    /// `rows` points, `cols >= rows` columns: nothing assigned, `v = 0`.
    pub fn new(rows: usize, cols: usize) -> Self {
        let mut v = vec![0.0; padded(cols)];
        v[cols..].fill(f64::NEG_INFINITY);
        State { real_rows: rows, x: vec![NONE; cols], y: vec![NONE; padded(cols)], v, row_alive: vec![true; cols] }
    }

    /// Rows of the square problem (points and dummies, alive or not) = real columns.
    pub fn size(&self) -> usize {
        self.x.len()
    }

    /// `0` on the live columns, `-inf` on the others (removed, padding): the `w` of a
    /// plain scan.
    pub fn live_zeros(&self) -> Vec<f64> {
        self.v.iter().map(|&v| if v == f64::NEG_INFINITY { v } else { 0.0 }).collect()
    }

    /// Live rows without a column, in index order.
    pub fn free_rows(&self) -> Vec<usize> {
        (0..self.size()).filter(|&i| self.row_alive[i] && self.x[i] == NONE).collect()
    }

    /// Cost of row `i` (a point or a dummy) and column `j`.
    #[inline]
    pub fn cost<C: Costs>(&self, c: &C, i: usize, j: usize) -> f64 {
        if i < self.real_rows {
            c.row(i).at(j)
        } else {
            0.0
        }
    }

    /// Reduced-cost minimum pair of row `i` against `w` (normally `v`).
    #[inline]
    pub fn min2<C: Costs>(&self, c: &C, i: usize, w: &[f64]) -> Min2 {
        if i < self.real_rows {
            kernels::min2(&c.row(i), w)
        } else {
            kernels::min2(&ConstRow(0.0), w)
        }
    }

    /// Free every assigned row whose column is not exactly a minimum of `c_ij - v_j`
    /// (what the auction leaves within eps of one), so that the rest satisfies exact
    /// complementary slackness. Returns how many were freed.
    pub fn keep_only_tight<C: Costs>(&mut self, c: &C) -> usize {
        let mut freed = 0;
        for i in 0..self.size() {
            let j0 = self.x[i];
            if !self.row_alive[i] || j0 == NONE {
                continue;
            }
            let m = self.min2(c, i, &self.v);
            if self.cost(c, i, j0) - self.v[j0] > m.u1 {
                self.x[i] = NONE;
                self.y[j0] = NONE;
                freed += 1;
            }
        }
        freed
    }
}

/// Scratch of the Dijkstra, reused across augmentations.
pub(crate) struct Work {
    /// Tentative distance of every column (+inf once final).
    d: Vec<f64>,
    /// `v` for the columns still to reach, -inf for the final and removed ones.
    w: Vec<f64>,
    pred: Vec<usize>,
    /// Final columns with their distance, in the order reached.
    ready: Vec<(usize, f64)>,
}

impl Work {
    pub fn new(cols: usize) -> Self {
        Work { d: vec![f64::INFINITY; cols], w: vec![0.0; cols], pred: vec![NONE; cols], ready: Vec::new() }
    }
}

/// One shortest augmenting path from free row `f` (Dijkstra on the reduced costs, a
/// dense scan of the columns per row), then the dual update (`v` decreases on the
/// columns reached before the free one, which keeps every reduced cost >= 0 and makes
/// the path tight) and the flip of the matching along the path. The rows whose column
/// changed go to `changed` (f first), if given.
pub(crate) fn augment<C: Costs>(
    c: &C,
    s: &mut State,
    f: usize,
    ws: &mut Work,
    st: &mut Stats,
    mut changed: Option<&mut Vec<usize>>,
) -> Result<(), AssignError> {
    ws.d.fill(f64::INFINITY);
    ws.w.copy_from_slice(&s.v);
    ws.ready.clear();
    st.augmentations += 1;
    let mut i = f;
    let mut delta = 0.0;
    let sink = loop {
        st.scanned_rows += 1;
        let (m, jm) = if i < s.real_rows {
            let row = c.row(i);
            let base = if i == f { 0.0 } else { delta - (row.at(s.x[i]) - s.v[s.x[i]]) };
            kernels::relax::<false, _>(&row, base, i, &ws.w, &mut ws.d, &mut ws.pred)
        } else {
            let base = if i == f { 0.0 } else { delta + s.v[s.x[i]] };
            kernels::relax::<false, _>(&ConstRow(0.0), base, i, &ws.w, &mut ws.d, &mut ws.pred)
        };
        if jm == NONE {
            return Err(AssignError::NoFreeVehicle { point: f });
        }
        ws.d[jm] = f64::INFINITY;
        ws.w[jm] = f64::NEG_INFINITY;
        ws.ready.push((jm, m));
        delta = m;
        if s.y[jm] == NONE {
            break jm;
        }
        i = s.y[jm];
    };
    for &(j, dj) in &ws.ready[..ws.ready.len() - 1] {
        s.v[j] += dj - delta;
    }
    let mut j = sink;
    loop {
        let i = ws.pred[j];
        if let Some(ch) = changed.as_deref_mut() {
            ch.push(i);
        }
        s.y[j] = i;
        let prev = std::mem::replace(&mut s.x[i], j);
        if i == f {
            break;
        }
        j = prev;
    }
    if let Some(ch) = changed {
        ch.reverse();
    }
    Ok(())
}

/// One augmentation per free live row: afterwards every live row is matched and the
/// matching is optimal for the current duals.
pub(crate) fn augment_all<C: Costs>(c: &C, s: &mut State, st: &mut Stats) -> Result<(), AssignError> {
    let mut ws = Work::new(s.v.len());
    for f in s.free_rows() {
        augment(c, s, f, &mut ws, st, None)?;
    }
    Ok(())
}
