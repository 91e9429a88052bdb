//! The switching automaton of paper section III-E / Fig. 2, generalised to a sweep plan
//! fixed at the go from where the formation is (DESIGN 2.4; docs/laws.md "The sweep
//! plan"):
//!
//! ```text
//! Assign -> Converge -> Transit(1) -> Sweep(1) -> Transit(2) -> Sweep(2) -> ... -> Sweep(K) -> Done
//! go:      phi_g < go_threshold and every guard point held by a live UGV (DESIGN 2.4
//!          says "every UGV alive"; with a spare that took over a lost UGV's point the
//!          fence is complete although a UGV is lost)
//! staged:  every UAV's footprint wholly before leg k's entry edge, on the first leg by
//!          the run-up D plus the mean's offset from the centreline:
//!          min_i s_k (y_entry_k - y_i) - f / 2 - D_k >= a_k      (Transit(k) -> Sweep(k))
//!          D_1 = D, a_1 = |mean_x(y) - c_1|;  D_k = a_k = 0 for k > 1
//! switch:  C_k = s_k * ybar - (s_k * y_edge_k + m) > 0,  y_edge_k the exit edge (Sweep(k) -> Transit(k + 1))
//! ```
//!
//! Leg k is the plan's k-th column with its heading s_k (+1 north, -1 south). Sweep(k)
//! begins only with the formation staged outside the column's entry edge, and C_k needs
//! the mean past the exit edge, so C_k fires only after the formation crossed the whole
//! column from its entry edge: a formation that starts north of the area, or inside it,
//! flies to its first entry edge in Transit(1) instead of counting a column it never flew.

use crate::geometry::{Rect, V2};
use crate::partition::Partition;

/// Mission phase. `Transit(k)` and `Sweep(k)` hold the 1-based leg of the sweep plan
/// (leg k flies column [`ColumnSweep::column`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Phase {
    Assign,
    Converge,
    /// The formation flies to leg k's entry edge (staging).
    Transit(u32),
    Sweep(u32),
    Done,
}

impl Phase {
    /// Wire code: (phase, leg) with phase 0 Assign, 1 Converge, 2 Sweep, 3 Done,
    /// 4 Transit.
    pub fn code(self) -> (u32, u32) {
        match self {
            Phase::Assign => (0, 0),
            Phase::Converge => (1, 0),
            Phase::Sweep(k) => (2, k),
            Phase::Done => (3, 0),
            Phase::Transit(k) => (4, k),
        }
    }

    /// Inverse of [`Phase::code`]; None for codes no process should send.
    pub fn from_code(phase: u32, leg: u32) -> Option<Phase> {
        match (phase, leg) {
            (0, _) => Some(Phase::Assign),
            (1, _) => Some(Phase::Converge),
            (2, k) if k >= 1 => Some(Phase::Sweep(k)),
            (3, _) => Some(Phase::Done),
            (4, k) if k >= 1 => Some(Phase::Transit(k)),
            _ => None,
        }
    }

    /// Name used in `mission.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Assign => "assign",
            Phase::Converge => "converge",
            Phase::Transit(_) => "transit",
            Phase::Sweep(_) => "sweep",
            Phase::Done => "done",
        }
    }

    /// The leg of the plan being flown to or swept, 0 outside the sweep.
    pub fn leg(self) -> u32 {
        self.code().1
    }

    /// The mission's order of phases: Assign < Converge < Transit(1) < Sweep(1) <
    /// Transit(2) < ... < Done.
    pub fn rank(self) -> u64 {
        match self {
            Phase::Assign => 0,
            Phase::Converge => 1,
            Phase::Transit(k) => 2 * u64::from(k),
            Phase::Sweep(k) => 2 * u64::from(k) + 1,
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

    /// The go has been given (the UAVs fly).
    pub fn past_go(self) -> bool {
        self.rank() >= Phase::Transit(1).rank()
    }

    /// UAVs move (are integrated) only from the go on.
    pub fn uavs_active(self) -> bool {
        self.past_go()
    }
}

/// North (+1) or south (-1): a leg's heading s_k.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Heading {
    North,
    South,
}

impl Heading {
    /// s_k.
    pub fn sign(self) -> f64 {
        match self {
            Heading::North => 1.0,
            Heading::South => -1.0,
        }
    }

    pub fn reversed(self) -> Heading {
        match self {
            Heading::North => Heading::South,
            Heading::South => Heading::North,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Heading::North => "north",
            Heading::South => "south",
        }
    }
}

/// Which end of the area the sweep begins at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    West,
    East,
}

/// The sweep plan: the first column (the westernmost or the easternmost) and its
/// heading; then column by column towards the other end, the heading alternating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SweepPlan {
    pub first_column: Side,
    pub first_heading: Heading,
}

impl SweepPlan {
    /// The paper's plan: west to east, the first column northward (UAVs from the south).
    pub const PAPER: SweepPlan = SweepPlan { first_column: Side::West, first_heading: Heading::North };

    /// The plan whose staging point (leg 1's centreline, `run_up + footprint / 2` [m]
    /// before its entry edge) is nearest the formation's mean `start` [m]; ties in the
    /// order west-north, east-north, west-south, east-south. `columns` west to east.
    pub fn nearest(columns: &[Rect], start: V2, footprint: f64, run_up: f64) -> SweepPlan {
        let mut best = (f64::INFINITY, SweepPlan::PAPER);
        for first_heading in [Heading::North, Heading::South] {
            for first_column in [Side::West, Side::East] {
                let plan = SweepPlan { first_column, first_heading };
                let Some(leg) = plan.legs(columns).into_iter().next() else { continue };
                let d = (leg.staging_point(run_up + 0.5 * footprint) - start).norm();
                if d < best.0 {
                    best = (d, plan);
                }
            }
        }
        best.1
    }

    /// The legs of the plan over `columns` (west to east).
    pub fn legs(&self, columns: &[Rect]) -> Vec<ColumnSweep> {
        let n = columns.len();
        (0..n)
            .map(|k| {
                let index = match self.first_column {
                    Side::West => k,
                    Side::East => n - 1 - k,
                };
                let heading = if k % 2 == 0 { self.first_heading } else { self.first_heading.reversed() };
                let c = &columns[index];
                let direction = heading.sign();
                ColumnSweep {
                    column: index as u32 + 1,
                    heading,
                    centre_x: 0.5 * (c.x_min + c.x_max),
                    direction,
                    y_edge: if direction > 0.0 { c.y_max } else { c.y_min },
                    y_entry: if direction > 0.0 { c.y_min } else { c.y_max },
                }
            })
            .collect()
    }
}

/// One leg of the sweep: the column it flies (1-based, west to east), its heading,
/// centreline x (c_k), direction s_k, the edge y it must pass (the exit edge) and the
/// edge y it enters by [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSweep {
    pub column: u32,
    pub heading: Heading,
    pub centre_x: f64,
    pub direction: f64,
    pub y_edge: f64,
    pub y_entry: f64,
}

impl ColumnSweep {
    /// How far [m] the footprint (side `footprint`) of a UAV at y still is before the
    /// entry edge (negative once it is past it).
    pub fn before_entry(&self, y: f64, footprint: f64) -> f64 {
        self.direction * (self.y_entry - y) - 0.5 * footprint
    }

    /// The point on the centreline `distance` [m] before the entry edge.
    pub fn staging_point(&self, distance: f64) -> V2 {
        V2::new(self.centre_x, self.y_entry - self.direction * distance)
    }
}

/// The automaton's constant data.
#[derive(Debug, Clone, PartialEq)]
pub struct Switching {
    pub plan: SweepPlan,
    /// The legs in the plan's order (`Phase::Sweep(k)` flies `columns[k - 1]`).
    pub columns: Vec<ColumnSweep>,
    /// m, the turn margin [m].
    pub turn_margin: f64,
    /// phi_g threshold of the go (scaled frame).
    pub go_threshold: f64,
    /// Side of a UAV's square footprint [m].
    pub footprint: f64,
    /// D [m]: how far before the first leg's entry edge the formation must be staged.
    pub run_up: f64,
}

impl Switching {
    /// The automaton of `plan` over the partition's columns.
    pub fn new(
        partition: &Partition,
        plan: SweepPlan,
        turn_margin: f64,
        go_threshold: f64,
        footprint: f64,
        run_up: f64,
    ) -> Self {
        let columns = plan.legs(&partition.columns);
        Switching { plan, columns, turn_margin, go_threshold, footprint, run_up }
    }

    /// C_k for the 1-based leg k at mean UAV y `ybar`.
    pub fn condition(&self, k: u32, ybar: f64) -> f64 {
        let c = &self.columns[(k - 1) as usize];
        c.direction * ybar - (c.direction * c.y_edge + self.turn_margin)
    }

    /// How far before leg k's entry edge the formation must be before it may enter:
    /// the run-up D on the first leg (where it forms up), 0 on the others (it comes
    /// out of the previous column's turn).
    pub fn staging_distance(&self, k: u32) -> f64 {
        if k == 1 {
            self.run_up
        } else {
            0.0
        }
    }

    /// Whether the UAVs at `uavs` [m] are staged for leg k: every footprint at least
    /// [`Switching::staging_distance`] before its entry edge and, on the first leg, the
    /// formation's mean no farther off the centreline than it is from the run-up (l_k,
    /// lateral and along-track terms each up to V, then brings it onto the centreline
    /// before the run-up; from farther aside it would cross the run-up sideways).
    pub fn staged(&self, k: u32, uavs: &[V2]) -> bool {
        let Some(c) = self.columns.get((k - 1) as usize) else { return false };
        if uavs.is_empty() {
            return false;
        }
        let need = self.staging_distance(k);
        let d = uavs.iter().map(|p| c.before_entry(p.y, self.footprint)).fold(f64::INFINITY, f64::min) - need;
        let aside = if k == 1 { (mean(uavs.iter().copied()).x - c.centre_x).abs() } else { 0.0 };
        d >= aside
    }

    /// Where a formation in Transit(k) that is not staged flies to: leg k's centreline,
    /// the turn margin beyond the staging distance (it is staged while still at speed).
    pub fn transit_point(&self, k: u32) -> Option<V2> {
        let c = self.columns.get((k - 1) as usize)?;
        Some(c.staging_point(self.staging_distance(k) + 0.5 * self.footprint + self.turn_margin))
    }

    /// The phase of this tick given the previous one and this tick's state; `uavs`:
    /// the positions of the live UAVs (as the caller perceives them) [m].
    pub fn next(&self, phase: Phase, phi_g: f64, fence_complete: bool, uavs: &[V2]) -> Phase {
        match phase {
            Phase::Assign => Phase::Converge,
            Phase::Converge if phi_g < self.go_threshold && fence_complete => Phase::Transit(1),
            Phase::Transit(k) if self.staged(k, uavs) => Phase::Sweep(k),
            Phase::Sweep(k) if !uavs.is_empty() && self.condition(k, mean(uavs.iter().copied()).y) > 0.0 => {
                if (k as usize) < self.columns.len() {
                    Phase::Transit(k + 1)
                } else {
                    Phase::Done
                }
            }
            p => p,
        }
    }

    /// The leg of a phase (Transit or Sweep), if any.
    pub fn sweep(&self, phase: Phase) -> Option<&ColumnSweep> {
        match phase {
            Phase::Transit(k) | Phase::Sweep(k) => self.columns.get((k - 1) as usize),
            _ => None,
        }
    }

    /// The 1-based column a phase flies, 0 outside the sweep.
    pub fn column_of(&self, phase: Phase) -> u32 {
        self.sweep(phase).map_or(0, |c| c.column)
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

    fn part() -> Partition {
        Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap()
    }

    fn sw() -> Switching {
        Switching::new(&part(), SweepPlan::PAPER, 300.0, 1e-3, 125.0, 250.0)
    }

    /// Three UAVs in line at mean y.
    fn at(y: f64) -> Vec<V2> {
        vec![V2::new(-125.0, y), V2::new(0.0, y), V2::new(125.0, y)]
    }

    #[test]
    fn southward_columns_do_not_switch_at_once() {
        let s = sw();
        // The paper's printed C_k (max y for both directions) would switch column 2 at once.
        // Ours: column 2 is southward; just after the turn ybar is still north.
        assert_eq!(s.next(Phase::Sweep(2), 0.0, true, &at(1000.0)), Phase::Sweep(2));
        assert_eq!(s.next(Phase::Sweep(2), 0.0, true, &at(-1051.0)), Phase::Transit(3));
        assert_eq!(s.next(Phase::Sweep(1), 0.0, true, &at(1049.0)), Phase::Sweep(1));
        assert_eq!(s.next(Phase::Sweep(1), 0.0, true, &at(1051.0)), Phase::Transit(2));
        // out of the turn the formation is outside column 2's entry edge: staged
        assert_eq!(s.next(Phase::Transit(2), 0.0, true, &at(1051.0)), Phase::Sweep(2));
        assert_eq!(s.next(Phase::Sweep(4), 0.0, true, &at(-1051.0)), Phase::Done);
    }

    #[test]
    fn go_needs_threshold_and_every_ugv() {
        let s = sw();
        let south = at(-3000.0);
        assert_eq!(s.next(Phase::Converge, 2e-3, true, &south), Phase::Converge);
        assert_eq!(s.next(Phase::Converge, 5e-4, false, &south), Phase::Converge);
        assert_eq!(s.next(Phase::Converge, 5e-4, true, &south), Phase::Transit(1));
        assert_eq!(s.next(Phase::Transit(1), 5e-4, true, &south), Phase::Sweep(1));
        for p in [Phase::Assign, Phase::Converge, Phase::Transit(2), Phase::Sweep(3), Phase::Done] {
            let (a, b) = p.code();
            assert_eq!(Phase::from_code(a, b), Some(p));
        }
        assert_eq!(Phase::from_code(2, 0), None);
        assert_eq!(Phase::from_code(4, 0), None);
        assert_eq!(Phase::from_code(9, 0), None);
        assert!(Phase::Transit(1).rank() < Phase::Sweep(1).rank());
        assert!(Phase::Sweep(1).rank() < Phase::Transit(2).rank());
        assert!(!Phase::Converge.uavs_active() && Phase::Transit(1).uavs_active());
    }

    /// From a start north of the area, inside it, or in its run-up the formation is not
    /// staged: C_1 cannot fire before it flew column 1 from its entry edge.
    #[test]
    fn a_column_is_not_counted_before_it_was_entered() {
        let s = sw();
        for y in [3000.0, 800.0, 0.0, -700.0, -900.0] {
            let p = s.next(Phase::Converge, 0.0, true, &at(y));
            assert_eq!(p, Phase::Transit(1));
            assert_eq!(s.next(p, 0.0, true, &at(y)), Phase::Transit(1), "staged at y = {y}");
        }
        // The paper's C_1 alone would fire at once from the north.
        assert!(s.condition(1, 3000.0) > 0.0);
        // Staged means every footprint D before the entry edge (-750 - 250 - 62.5), and
        // the mean no farther aside than that distance.
        let c1 = s.columns[0].centre_x;
        assert!(s.staged(1, &[V2::new(c1, -1062.5), V2::new(c1, -2000.0)]));
        assert!(!s.staged(1, &[V2::new(c1, -1062.4), V2::new(c1, -2000.0)]));
        assert!(s.staged(1, &[V2::new(c1 + 900.0, -2000.0), V2::new(c1 + 900.0, -2000.0)]));
        assert!(!s.staged(1, &[V2::new(c1 + 1000.0, -2000.0), V2::new(c1 + 1000.0, -2000.0)]));
        assert_eq!(s.transit_point(1), Some(V2::new(-562.5, -750.0 - 250.0 - 62.5 - 300.0)));
    }

    #[test]
    fn the_plan_begins_at_the_corner_nearest_the_formation() {
        let p = part();
        let cols = &p.columns;
        let plan = |x: f64, y: f64| SweepPlan::nearest(cols, V2::new(x, y), 125.0, 250.0);
        assert_eq!(plan(-200.0, -4000.0), SweepPlan::PAPER);
        assert_eq!(plan(3000.0, -4000.0), SweepPlan { first_column: Side::East, first_heading: Heading::North });
        assert_eq!(plan(-300.0, 5000.0), SweepPlan { first_column: Side::West, first_heading: Heading::South });
        assert_eq!(plan(4000.0, 100.0), SweepPlan { first_column: Side::East, first_heading: Heading::South });
        let legs = SweepPlan { first_column: Side::East, first_heading: Heading::South }.legs(cols);
        let order: Vec<(u32, Heading)> = legs.iter().map(|l| (l.column, l.heading)).collect();
        use Heading::{North, South};
        assert_eq!(order, vec![(4, South), (3, North), (2, South), (1, North)]);
        assert_eq!(legs[0].y_entry, 750.0);
        assert_eq!(legs[0].y_edge, -750.0);
    }
}
