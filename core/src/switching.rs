//! The switching automaton of paper section III-E / Fig. 2, with the corrected column
//! condition of DESIGN 2.4:
//!
//! ```text
//! Assign -> Converge -> Sweep(1) -> ... -> Sweep(K) -> Done
//! go:     phi_g < go_threshold and every guard point held by a live UGV (DESIGN 2.4
//!         says "every UGV alive"; with a spare that took over a lost UGV's point the
//!         fence is complete although a UGV is lost)
//! switch: C_k = s_k * ybar - (s_k * y_edge_k + m) > 0,  y_edge_k = y_max if s_k = +1 else y_min
//! ```

use crate::geometry::V2;
use crate::partition::Partition;

/// Mission phase. `Sweep(k)` holds the 1-based column being swept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    Assign,
    Converge,
    Sweep(u32),
    Done,
}

impl Phase {
    /// Wire code: (phase, column) with phase 0 Assign, 1 Converge, 2 Sweep, 3 Done.
    pub fn code(self) -> (u32, u32) {
        match self {
            Phase::Assign => (0, 0),
            Phase::Converge => (1, 0),
            Phase::Sweep(k) => (2, k),
            Phase::Done => (3, 0),
        }
    }

    /// Inverse of [`Phase::code`]; None for codes no process should send.
    pub fn from_code(phase: u32, column: u32) -> Option<Phase> {
        match (phase, column) {
            (0, _) => Some(Phase::Assign),
            (1, _) => Some(Phase::Converge),
            (2, k) if k >= 1 => Some(Phase::Sweep(k)),
            (3, _) => Some(Phase::Done),
            _ => None,
        }
    }

    /// Name used in `mission.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Assign => "assign",
            Phase::Converge => "converge",
            Phase::Sweep(_) => "sweep",
            Phase::Done => "done",
        }
    }

    /// The column being swept, 0 outside the sweep.
    pub fn column(self) -> u32 {
        self.code().1
    }

    /// The mission's order of phases: Assign < Converge < Sweep(1) < Sweep(2) < ... < Done.
    pub fn rank(self) -> u64 {
        match self {
            Phase::Assign => 0,
            Phase::Converge => 1,
            Phase::Sweep(k) => 1 + u64::from(k),
            Phase::Done => u64::MAX,
        }
    }

    /// The later of two phases.
    pub fn later(self, other: Phase) -> Phase {
        if other.rank() > self.rank() {
            other
        } else {
            self
        }
    }

    /// UAVs move (are integrated) only from the go on.
    pub fn uavs_active(self) -> bool {
        matches!(self, Phase::Sweep(_) | Phase::Done)
    }
}

/// One column's sweep: centreline x (c_k), direction s_k, the edge y it must pass
/// (the exit edge) and the edge y it enters by [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSweep {
    pub centre_x: f64,
    pub direction: f64,
    pub y_edge: f64,
    pub y_entry: f64,
}

/// The automaton's constant data.
#[derive(Debug, Clone, PartialEq)]
pub struct Switching {
    pub columns: Vec<ColumnSweep>,
    /// m, the turn margin [m].
    pub turn_margin: f64,
    /// phi_g threshold of the go (scaled frame).
    pub go_threshold: f64,
}

impl Switching {
    /// Columns swept west to east, the first northward (UAVs come from the south):
    /// s_k = (-1)^(k-1).
    pub fn new(partition: &Partition, turn_margin: f64, go_threshold: f64) -> Self {
        let columns = partition
            .columns
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let direction = if k % 2 == 0 { 1.0 } else { -1.0 };
                ColumnSweep {
                    centre_x: 0.5 * (c.x_min + c.x_max),
                    direction,
                    y_edge: if direction > 0.0 { c.y_max } else { c.y_min },
                    y_entry: if direction > 0.0 { c.y_min } else { c.y_max },
                }
            })
            .collect();
        Switching { columns, turn_margin, go_threshold }
    }

    /// C_k for the 1-based column k at mean UAV y `ybar`.
    pub fn condition(&self, k: u32, ybar: f64) -> f64 {
        let c = &self.columns[(k - 1) as usize];
        c.direction * ybar - (c.direction * c.y_edge + self.turn_margin)
    }

    /// The phase of this tick given the previous one and this tick's state.
    pub fn next(&self, phase: Phase, phi_g: f64, fence_complete: bool, uav_mean_y: f64) -> Phase {
        match phase {
            Phase::Assign => Phase::Converge,
            Phase::Converge if phi_g < self.go_threshold && fence_complete => Phase::Sweep(1),
            Phase::Sweep(k) if self.condition(k, uav_mean_y) > 0.0 => {
                if (k as usize) < self.columns.len() {
                    Phase::Sweep(k + 1)
                } else {
                    Phase::Done
                }
            }
            p => p,
        }
    }

    /// The column sweep of a phase, if any.
    pub fn sweep(&self, phase: Phase) -> Option<&ColumnSweep> {
        match phase {
            Phase::Sweep(k) => self.columns.get((k - 1) as usize),
            _ => None,
        }
    }
}

/// Mean of a set of points (zero for an empty set).
pub fn mean(points: impl IntoIterator<Item = V2>) -> V2 {
    let mut s = V2::zeros();
    let mut n = 0usize;
    for p in points {
        s += p;
        n += 1;
    }
    if n == 0 {
        s
    } else {
        s / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::partition::{Layout, Partition};

    fn sw() -> Switching {
        let p = Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap();
        Switching::new(&p, 300.0, 1e-3)
    }

    #[test]
    fn southward_columns_do_not_switch_at_once() {
        let s = sw();
        // The paper's printed C_k (max y for both directions) would switch column 2 at once.
        // Ours: column 2 is southward; just after the turn ybar is still north.
        assert_eq!(s.next(Phase::Sweep(2), 0.0, true, 1000.0), Phase::Sweep(2));
        assert_eq!(s.next(Phase::Sweep(2), 0.0, true, -1051.0), Phase::Sweep(3));
        assert_eq!(s.next(Phase::Sweep(1), 0.0, true, 1049.0), Phase::Sweep(1));
        assert_eq!(s.next(Phase::Sweep(1), 0.0, true, 1051.0), Phase::Sweep(2));
        assert_eq!(s.next(Phase::Sweep(4), 0.0, true, -1051.0), Phase::Done);
    }

    #[test]
    fn go_needs_threshold_and_every_ugv() {
        let s = sw();
        assert_eq!(s.next(Phase::Converge, 2e-3, true, 0.0), Phase::Converge);
        assert_eq!(s.next(Phase::Converge, 5e-4, false, 0.0), Phase::Converge);
        assert_eq!(s.next(Phase::Converge, 5e-4, true, 0.0), Phase::Sweep(1));
        for p in [Phase::Assign, Phase::Converge, Phase::Sweep(3), Phase::Done] {
            let (a, b) = p.code();
            assert_eq!(Phase::from_code(a, b), Some(p));
        }
        assert_eq!(Phase::from_code(2, 0), None);
        assert_eq!(Phase::from_code(9, 0), None);
    }
}
