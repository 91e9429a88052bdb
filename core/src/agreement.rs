//! Decisions without a coordinator (`run.decentralised = true`, issue 11; docs/laws.md
//! "Decentralised decisions").
//!
//! - **The go**, agreed by the UGVs. UGV i holding guard point p is *ready* when it is
//!   within [`GoRule::ready_distance`] of p and perceives, alive, the holder of every
//!   guard point adjacent to p (within `comm.range` of p, [`GoRule::new`]):
//!   so a holder whose neighbours on the fence are missing, lost or out of reach is
//!   not ready. Every UGV keeps `n_i(t)`, the newest tick at which it knew of a UGV not
//!   yet ready, and sends it in its messages ([`crate::frame::WORD_NOT_YET`]):
//!
//!   ```text
//!   n_i(t) = t                                              if i holds a point and is not ready
//!          = max(n_i(t-1), max_{j perceived} n_j(sent))     otherwise     (max-consensus)
//!   go_i(t) = i holds a point and t - n_i(t) >= W
//!   ```
//!
//!   A "not yet" travels one hop per `1 + d` ticks (relayed with the next frame, then
//!   `comm.delay_ticks = d`), so with W at least the graph's diameter D in hops times
//!   `1 + d`, a holder that calls the go knows that every UGV was ready over a window
//!   of at least `W - D (1 + d)` ticks. The window used, `W = (2 e + 1)(1 + d)(1 +
//!   ceil(3 p / (1 - p)))` with e the eccentricity of guard point 0 (D <= 2 e) and p
//!   the drop probability, adds slack for drops (a dropped update delays a hop by
//!   p / (1 - p) ticks on average); with drops the bound holds with high probability,
//!   not surely. UGVs that hold no point (spares) relay and never call.
//! - **The column switches**, by the UAVs: each keeps its own phase, the later of its
//!   last one and the phase the frame carries (a later leg's sweep taken as that leg's
//!   transit), and advances it with the switching automaton (`Switching::next`: staged
//!   for a leg, then C_k > 0) on the UAVs it perceives.
//!
//! Every vehicle announces its phase with its control; the world's phase of a tick is
//! the latest of its live vehicles' announcements (the broadcast of the go and of each
//! switch), so an announcement reaches every vehicle with the next frame.

use crate::frame::Vehicle;
use crate::geometry::V2;
use crate::grid::within;
use crate::switching::{Phase, Switching};

/// The go rule's constants, the same for every agent of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct GoRule {
    /// `adjacent[p]`: the guard points within reach of guard point p, ascending.
    pub adjacent: Vec<Vec<usize>>,
    /// W, ticks.
    pub window: u64,
    /// A holder within this of its point is ready (m): `L sqrt(go_threshold / n_ugv)`,
    /// the per-UGV share of the central go's phi_g threshold (the scaled gamma of all
    /// UGVs at that distance is `go_threshold`).
    pub ready_distance: f64,
    /// Guard point index by its coordinates' bits.
    index: std::collections::HashMap<[u64; 2], usize>,
}

/// Why the guard points do not allow an agreed go.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the guard points are not connected within comm.range = {reach} m: guard point {point} cannot be reached from guard point 0, so the UGVs cannot agree on the go")]
pub struct Disconnected {
    pub reach: f64,
    pub point: usize,
}

impl GoRule {
    /// From the guard points, the reach within which a UGV perceives another and its
    /// messages (`comm.range`, m; inf: everyone), the comm knobs and the central go's
    /// data.
    pub fn new(
        points: &[V2],
        reach: f64,
        delay_ticks: u32,
        drop_prob: f64,
        length_unit: f64,
        go_threshold: f64,
        n_ugv: usize,
    ) -> Result<Self, Disconnected> {
        // strictly inside the reach: a pair exactly at it is seen or not by rounding
        let lists = within(points, if reach.is_finite() { reach * (1.0 - 1e-9) } else { reach });
        let adjacent: Vec<Vec<usize>> =
            (0..points.len()).map(|p| lists.of(p).iter().copied().filter(|&q| q != p).collect()).collect();
        let mut hops = vec![u64::MAX; points.len()];
        let mut queue = std::collections::VecDeque::new();
        if !points.is_empty() {
            hops[0] = 0;
            queue.push_back(0);
        }
        while let Some(p) = queue.pop_front() {
            for &q in &adjacent[p] {
                if hops[q] == u64::MAX {
                    hops[q] = hops[p] + 1;
                    queue.push_back(q);
                }
            }
        }
        if let Some(point) = hops.iter().position(|&h| h == u64::MAX) {
            return Err(Disconnected { reach, point });
        }
        let ecc = hops.iter().copied().max().unwrap_or(0);
        let p = drop_prob.min(0.99);
        let slack = 1 + (3.0 * p / (1.0 - p)).ceil() as u64;
        let window = (2 * ecc + 1) * (1 + u64::from(delay_ticks)) * slack;
        let ready_distance = length_unit * (go_threshold / n_ugv.max(1) as f64).sqrt();
        let index = points.iter().enumerate().map(|(p, v)| ([v.x.to_bits(), v.y.to_bits()], p)).collect();
        Ok(GoRule { adjacent, window, ready_distance, index })
    }

    /// The guard point at exactly `p` (a goal), if any.
    pub fn point_of(&self, p: V2) -> Option<usize> {
        self.index.get(&[p.x.to_bits(), p.y.to_bits()]).copied()
    }
}

/// One agent's side of the decentralised decisions.
#[derive(Debug, Clone, PartialEq)]
pub struct Agreement {
    /// n_i, the newest tick of a known "not yet" (0 before the first tick).
    not_yet: u64,
    /// The phase this agent believes in.
    phase: Phase,
}

impl Default for Agreement {
    fn default() -> Self {
        Agreement { not_yet: 0, phase: Phase::Converge }
    }
}

/// What a UGV knows for its go decision on one tick.
#[derive(Debug, Clone, Copy)]
pub struct UgvView<'a> {
    pub tick: u64,
    pub me: Vehicle,
    pub goal: V2,
    /// The guard point it holds (its goal is that point), if any.
    pub holds: Option<usize>,
    /// The guard point each perceived UGV holds (by their goals), with whether it is
    /// alive, and the "not yet" tick of its message if one came.
    pub seen: &'a [(Option<usize>, bool, Option<f64>)],
    pub frame_phase: Phase,
}

impl Agreement {
    /// The phase this agent believes in.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// n_i, for this agent's message.
    pub fn not_yet(&self) -> u64 {
        self.not_yet
    }

    /// A UGV's tick: updates n_i and its phase (the go when its rule fires).
    pub fn ugv(&mut self, rule: &GoRule, v: &UgvView) -> Phase {
        let t = v.tick;
        // what the neighbours knew (never a tick later than now: a bad word changes nothing)
        let heard = v
            .seen
            .iter()
            .filter_map(|s| s.2)
            .filter(|n| n.is_finite() && *n >= 0.0)
            .map(|n| (n as u64).min(t))
            .max()
            .unwrap_or(0);
        let ready = match v.holds {
            None => true,
            Some(p) => {
                let close = (v.me.pos - v.goal).norm() <= rule.ready_distance;
                let adj = rule.adjacent.get(p).map_or(&[][..], |a| a.as_slice());
                // every adjacent point's holder perceived alive (O(seen log degree))
                let mut held: Vec<usize> = v
                    .seen
                    .iter()
                    .filter(|s| s.1)
                    .filter_map(|s| s.0)
                    .filter(|q| adj.binary_search(q).is_ok())
                    .collect();
                held.sort_unstable();
                held.dedup();
                close && held.len() == adj.len() && v.me.alive
            }
        };
        self.not_yet = if ready { self.not_yet.max(heard) } else { t };
        self.phase = self.phase.later(v.frame_phase).later(Phase::Converge);
        if v.holds.is_some() && t - self.not_yet >= rule.window && self.phase == Phase::Converge {
            self.phase = Phase::Transit(1);
        }
        self.phase
    }

    /// A UAV's tick: its phase, advanced on the mean y of the UAVs it perceives
    /// (`perceived` includes itself, alive ones only count).
    pub fn uav(&mut self, sw: &Switching, frame_phase: Phase, perceived: impl IntoIterator<Item = Vehicle>) -> Phase {
        // A later leg learnt from the others begins with its transit: this UAV is staged
        // for it and crosses it by its own position, so it never skips a column because
        // another UAV flew it.
        self.phase = match self.phase.later(frame_phase) {
            Phase::Sweep(k) if self.phase != Phase::Sweep(k) => Phase::Transit(k),
            p => p,
        };
        if matches!(self.phase, Phase::Transit(_) | Phase::Sweep(_)) {
            let uavs: Vec<V2> = perceived.into_iter().filter(|v| v.alive).map(|v| v.pos).collect();
            // no phi_g here: the automaton never gives the go from the UAVs' side
            self.phase = sw.next(self.phase, f64::INFINITY, false, &uavs);
        }
        self.phase
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ring of 8 points 100 m apart, reach 150 m.
    fn ring() -> (Vec<V2>, GoRule) {
        let pts: Vec<V2> = (0..8).map(|k| V2::new(100.0 * k as f64, 0.0)).collect();
        let rule = GoRule::new(&pts, 150.0, 0, 0.0, 100.0, 1e-3, 8).unwrap();
        (pts, rule)
    }

    fn v(p: V2) -> Vehicle {
        Vehicle { pos: p, vel: V2::zeros(), alive: true }
    }

    #[test]
    fn the_window_covers_the_diameter_and_a_gap_is_refused() {
        let (pts, rule) = ring();
        assert_eq!(rule.adjacent[0], vec![1]);
        assert_eq!(rule.adjacent[3], vec![2, 4]);
        // a line of 8: eccentricity of point 0 is 7 hops
        assert_eq!(rule.window, 15);
        let r = GoRule::new(&pts, 150.0, 2, 0.3, 100.0, 1e-3, 8).unwrap();
        assert_eq!(r.window, 15 * 3 * 3);
        assert!((rule.ready_distance - 100.0 * (1e-3f64 / 8.0).sqrt()).abs() < 1e-12);
        let e = GoRule::new(&pts, 90.0, 0, 0.0, 100.0, 1e-3, 8).unwrap_err();
        assert_eq!(e.point, 1);
        assert!(e.to_string().contains("90 m"), "{e}");
        // unlimited range: every point is adjacent to every other, one hop
        let all = GoRule::new(&pts, f64::INFINITY, 0, 0.0, 100.0, 1e-3, 8).unwrap();
        assert_eq!(all.adjacent[0], (1..8).collect::<Vec<_>>());
        assert_eq!(all.window, 3);
    }

    /// Eight holders on a line, each seeing its two neighbours, messages relayed one
    /// tick late: nobody calls the go while one holder is away from its point, and every
    /// holder calls it within the window once all are ready.
    #[test]
    fn the_go_comes_only_after_everyone_was_ready_for_the_window() {
        let (pts, rule) = ring();
        let n = pts.len();
        let mut agents = vec![Agreement::default(); n];
        let mut sent = vec![0u64; n];
        let late_until = 40u64;
        let mut first_go = None;
        for t in 0..200u64 {
            let mut next = sent.clone();
            for i in 0..n {
                // ugv 5 reaches its point only at tick 40
                let pos = if i == 5 && t < late_until { pts[i] + V2::new(0.0, 10.0) } else { pts[i] };
                let seen: Vec<(Option<usize>, bool, Option<f64>)> =
                    rule.adjacent[i].iter().map(|&j| (Some(j), true, (t > 0).then_some(sent[j] as f64))).collect();
                let view = UgvView {
                    tick: t,
                    me: v(pos),
                    goal: pts[i],
                    holds: Some(i),
                    seen: &seen,
                    frame_phase: Phase::Converge,
                };
                let ph = agents[i].ugv(&rule, &view);
                next[i] = agents[i].not_yet();
                if ph == Phase::Transit(1) && first_go.is_none() {
                    first_go = Some(t);
                }
            }
            sent = next;
        }
        let go = first_go.expect("the go came");
        assert!(go >= late_until - 1 + rule.window, "go at {go}: before the window after tick {late_until}");
        assert!(go <= late_until + rule.window + n as u64, "go at {go}: too late");
        assert!(agents.iter().all(|a| a.phase() == Phase::Transit(1)));
    }

    #[test]
    fn a_missing_neighbour_keeps_a_holder_not_ready() {
        let (pts, rule) = ring();
        let mut a = Agreement::default();
        for t in 0..100u64 {
            // neighbour 2 is seen dead
            let seen = [(Some(2), false, Some(0.0)), (Some(4), true, Some(0.0))];
            let view = UgvView {
                tick: t,
                me: v(pts[3]),
                goal: pts[3],
                holds: Some(3),
                seen: &seen,
                frame_phase: Phase::Converge,
            };
            assert_eq!(a.ugv(&rule, &view), Phase::Converge);
            assert_eq!(a.not_yet(), t);
        }
        // a spare relays and never calls, but adopts the frame's phase
        let mut s = Agreement::default();
        let seen = [(Some(2), true, Some(3.0))];
        let view =
            UgvView { tick: 500, me: v(pts[0]), goal: pts[0], holds: None, seen: &seen, frame_phase: Phase::Converge };
        assert_eq!(s.ugv(&rule, &view), Phase::Converge);
        assert_eq!(s.not_yet(), 3);
        let view = UgvView { frame_phase: Phase::Sweep(2), ..view };
        assert_eq!(s.ugv(&rule, &view), Phase::Sweep(2));
    }

    /// A UAV south of the area that learns from the frame that the others sweep the
    /// southward column 2 does not fire C_2 from where it is (it would skip column 2):
    /// it takes column 2's transit and must be staged for it first.
    #[test]
    fn a_uav_never_skips_a_column_another_uav_flew() {
        use crate::partition::{Layout, Partition};
        use crate::switching::SweepPlan;
        let part =
            Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap();
        let sw = Switching::new(&part, SweepPlan::PAPER, 400.0, 1e-3, 125.0, 250.0);
        let mut a = Agreement { not_yet: 0, phase: Phase::Sweep(1) };
        let me = v(V2::new(sw.columns[1].centre_x, -1200.0));
        assert!(sw.condition(2, me.pos.y) > 0.0, "the positional C_2 alone would fire here");
        assert_eq!(a.uav(&sw, Phase::Sweep(2), [me]), Phase::Transit(2));
        assert_eq!(a.uav(&sw, Phase::Sweep(2), [me]), Phase::Transit(2));
        // north of the area, out of column 1's turn, it is staged for column 2
        let north = v(V2::new(sw.columns[1].centre_x, 1200.0));
        assert_eq!(a.uav(&sw, Phase::Sweep(2), [north]), Phase::Sweep(2));
    }
}
