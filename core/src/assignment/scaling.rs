//! The warm start: an eps-scaling forward auction (Bertsekas) on the squared problem,
//! Gauss–Seidel (an evicted row bids next). Prices are `-v`: a bid of row i for its
//! cheapest column j1 lowers `v_j1` by the gap to its second cheapest plus eps, so
//! that afterwards every assigned row is within eps of its cheapest column
//! (eps-complementary slackness). Each phase starts with every row free and keeps the
//! prices; eps shrinks by `theta` per phase.
//!
//! The auction only warms the duals up: [`super::jv`] then frees the rows that are not
//! exactly tight and augments them, which makes the result exact.

use super::costs::Costs;
use super::jv::{State, Stats, NONE};

/// Schedule of the auction, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Schedule {
    /// eps of the first phase.
    pub eps0: f64,
    /// eps of the last phase.
    pub eps_end: f64,
    /// eps shrinks by this factor per phase (> 1).
    pub theta: f64,
    /// Bids allowed over all phases (guards against price wars on adversarial input;
    /// the exact phase finishes whatever state the auction stops in).
    pub max_bids: u64,
}

impl Schedule {
    /// The schedule for costs up to `scale` metres on an n x n problem.
    pub fn for_scale(scale: f64, n: usize) -> Self {
        let scale = if scale > 0.0 { scale } else { 1.0 };
        Schedule { eps0: scale / 16.0, eps_end: scale * 1e-4, theta: 5.0, max_bids: 400 * n as u64 + 1000 }
    }
}

/// Run the auction phases of `sch` on `s` (every live row takes part).
pub(crate) fn auction<C: Costs>(c: &C, s: &mut State, sch: &Schedule, st: &mut Stats) {
    let n = s.size();
    let mut eps = sch.eps0;
    let mut stack: Vec<usize> = Vec::with_capacity(n);
    loop {
        for j in 0..n {
            s.y[j] = NONE;
        }
        for i in 0..n {
            s.x[i] = NONE;
        }
        stack.clear();
        stack.extend((0..n).rev().filter(|&i| s.row_alive[i]));
        while let Some(i) = stack.pop() {
            if st.bids >= sch.max_bids {
                return;
            }
            st.bids += 1;
            let m = s.min2(c, i, &s.v);
            if m.j1 == NONE {
                return;
            }
            let gap = if m.u2.is_finite() { m.u2 - m.u1 } else { 0.0 };
            s.v[m.j1] -= gap + eps;
            let i0 = std::mem::replace(&mut s.y[m.j1], i);
            s.x[i] = m.j1;
            if i0 != NONE {
                s.x[i0] = NONE;
                stack.push(i0);
            }
        }
        st.phases += 1;
        if eps <= sch.eps_end {
            return;
        }
        eps = (eps / sch.theta).max(sch.eps_end);
    }
}
