//! Mission metrics (DESIGN 2.6, 5): go time, assignment, separation and breaches,
//! distance travelled, sweep times, coverage, detection.

use crate::frame::{AgentId, Globals, Goals, Vehicle};
use crate::grid::neighbour_lists;
use crate::index::closest_pair_distance2;
use crate::init::InitialState;
use crate::model::Model;
use crate::switching::Phase;

/// The footprint coverage at which a column counts as swept (`summary.columns_swept`).
pub const SWEPT_COVERAGE: f64 = 0.999;
use crate::V2;

/// The first detection of the target (the rule: [`crate::sensing::detect`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Detection {
    /// Who saw it.
    pub agent: AgentId,
    pub time_s: f64,
    pub tick: u64,
    pub position: V2,
    /// 0-based column index, None outside the area.
    pub column: Option<usize>,
}

/// A fault the world noticed and what was done about it (summary.json `faults`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fault {
    /// "ugv 5", "uav 1", "coordinator".
    pub who: String,
    pub tick: u64,
    pub time_s: f64,
    /// What happened ("process died", "no control within 1000 ms", ...).
    pub what: String,
    /// What was done ("vehicle marked lost and stopped; guard point (x, y) reassigned
    /// to ugv 39", "... fence gap at guard point (x, y): no spare").
    pub action: String,
}

/// Everything the summary reports, accumulated by the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    initial_ugv: Vec<V2>,
    pub assignment_total_m: Option<f64>,
    pub go_time_lower_bound_s: Option<f64>,
    pub go_time_s: Option<f64>,
    /// (start, end) time of each column's sweep, s.
    pub column_times: Vec<(Option<f64>, Option<f64>)>,
    pub sweep_end_time_s: Option<f64>,
    /// Legs of the plan whose C_k fired (a column is swept when its coverage says so:
    /// `coverage`).
    pub legs_flown: u32,
    /// Minimum pairwise UGV distance of the latest observed tick, and over the run.
    pub current_min_sep_m: f64,
    pub min_ugv_separation_m: f64,
    /// Times a UGV pair went from r >= R to r < R (the shell was breached).
    pub shell_breaches: u64,
    /// The UGV pairs (i < j) inside R on the latest observed tick, ascending.
    breached: Vec<(u32, u32)>,
    pub ugv_distance_m: f64,
    pub uav_distance_m: f64,
    pub coverage: Vec<f64>,
    pub detection: Option<Detection>,
    pub ticks: u64,
    pub faults: Vec<Fault>,
    /// Controls rejected by the world's validation (NaN, inf, above the limit, wrong
    /// publisher), per reason.
    pub rejected_controls: u64,
    /// Neighbour messages and decentralised decisions.
    pub exchange: Exchange,
    last_phase: Phase,
}

/// What the agents exchanged and who decided (summary.json `decentralised`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Exchange {
    /// Messages the live agents sent, summed over ticks.
    pub sent: u64,
    /// Messages the live agents perceived, summed over ticks.
    pub heard: u64,
    /// Live agent-ticks.
    pub agent_ticks: u64,
    /// Relative error of the UGVs' estimates of phi_g against the coordinator's, one
    /// sample per UGV and tick of the convergence, before the go (a law that makes no
    /// estimate adds none).
    pub phi_error: LogHistogram,
    /// When the coordinator, only observing, would have given the go (decentralised).
    pub observer_go_s: Option<f64>,
    /// Samples from the coordinator each agent (fleet order) was handed after the
    /// assignment, as it last reported.
    pub central: Vec<u32>,
}

/// Positive numbers in bins of 1/20 decade from 1e-15 to 1e5 (a quantile's error is at
/// most one bin, 12 %); smaller ones count in the first bin, larger in the last.
#[derive(Debug, Clone, PartialEq)]
pub struct LogHistogram {
    bins: Vec<u64>,
    count: u64,
}

const LOG_LO: f64 = -15.0;
const LOG_BINS_PER_DECADE: f64 = 20.0;
const LOG_BINS: usize = 400;

impl Default for LogHistogram {
    fn default() -> Self {
        LogHistogram { bins: vec![0; LOG_BINS], count: 0 }
    }
}

impl LogHistogram {
    /// Counts x (NaN is not counted).
    pub fn add(&mut self, x: f64) {
        if x.is_nan() {
            return;
        }
        let b = ((x.max(1e-300).log10() - LOG_LO) * LOG_BINS_PER_DECADE).floor();
        self.bins[b.clamp(0.0, (LOG_BINS - 1) as f64) as usize] += 1;
        self.count += 1;
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// The q-quantile (0..=1), as its bin's upper edge; None when empty.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        if self.count == 0 {
            return None;
        }
        let want = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut seen = 0;
        for (b, n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= want {
                return Some(10f64.powf(LOG_LO + (b + 1) as f64 / LOG_BINS_PER_DECADE));
            }
        }
        None
    }
}

impl Metrics {
    pub fn new(model: &Model, init: &InitialState) -> Self {
        Metrics {
            initial_ugv: init.ugv_pos.clone(),
            assignment_total_m: None,
            go_time_lower_bound_s: None,
            go_time_s: None,
            column_times: vec![(None, None); model.partition.columns.len()],
            sweep_end_time_s: None,
            legs_flown: 0,
            current_min_sep_m: f64::INFINITY,
            min_ugv_separation_m: f64::INFINITY,
            shell_breaches: 0,
            breached: Vec::new(),
            ugv_distance_m: 0.0,
            uav_distance_m: 0.0,
            coverage: vec![0.0; model.partition.columns.len()],
            detection: None,
            ticks: 0,
            faults: Vec::new(),
            rejected_controls: 0,
            exchange: Exchange { central: vec![0; model.fleet().len()], ..Exchange::default() },
            last_phase: Phase::Assign,
        }
    }

    /// Assignment total and the go-time lower bound (farthest assigned distance / max speed).
    pub fn set_assignment(&mut self, goals: &Goals, model: &Model) {
        let d: Vec<f64> = self.initial_ugv.iter().zip(&goals.points).map(|(a, b)| (a - b).norm()).collect();
        self.assignment_total_m = Some(d.iter().sum());
        self.go_time_lower_bound_s = Some(d.iter().copied().fold(0.0, f64::max) / model.scenario.ugv.max_speed);
    }

    /// Called with tick t's globals and UGV states before integrating. The minimum
    /// separation is exactly the smallest pairwise distance of every UGV (lost ones are
    /// obstacles too) and the breaches are the pairs that went inside R, both through the
    /// spatial index: O(N) at bounded density, the same numbers as comparing every pair.
    pub fn observe(&mut self, _tick: u64, t: f64, g: &Globals, ugvs: &[Vehicle], model: &Model) {
        let r = model.scenario.ugv.protected_radius;
        let pos: Vec<V2> = ugvs.iter().map(|v| v.pos).collect();
        let all = vec![true; pos.len()];
        // the pairs within eps (R < eps): the closest pair is among them if there is one
        let lists = neighbour_lists(&pos, &all, &model.ugv_nav.shell, model.ugv_nav.length_unit);
        let mut min2 = f64::INFINITY;
        let mut inside = Vec::new();
        for i in 0..pos.len() {
            for &j in lists.of(i).iter().filter(|&&j| j > i) {
                let d2 = (pos[i] - pos[j]).norm_squared();
                min2 = min2.min(d2);
                if d2 < r * r {
                    inside.push((i as u32, j as u32));
                }
            }
        }
        if lists.total() == 0 {
            let eps = model.scenario.ugv.sensing_zone;
            min2 = closest_pair_distance2(&pos, |_| true, 2.0 * eps).unwrap_or(f64::INFINITY);
        }
        inside.sort_unstable();
        self.shell_breaches += inside.iter().filter(|p| self.breached.binary_search(p).is_err()).count() as u64;
        self.breached = inside;
        self.current_min_sep_m = min2.sqrt();
        self.min_ugv_separation_m = self.min_ugv_separation_m.min(self.current_min_sep_m);
        if g.phase != self.last_phase {
            let sw = &model.switching;
            if let Phase::Sweep(_) = self.last_phase {
                if let Some(c) = self.column_times.get_mut(sw.column_of(self.last_phase) as usize - 1) {
                    c.1 = Some(t);
                }
                self.legs_flown += 1;
            }
            if g.phase.past_go() && self.go_time_s.is_none() {
                self.go_time_s = Some(t);
            }
            match g.phase {
                Phase::Sweep(_) => {
                    if let Some(c) = self.column_times.get_mut(sw.column_of(g.phase) as usize - 1) {
                        c.0 = Some(t);
                    }
                }
                Phase::Done => self.sweep_end_time_s = Some(t),
                _ => {}
            }
            self.last_phase = g.phase;
        }
    }

    /// Columns whose footprint coverage is at least [`SWEPT_COVERAGE`].
    pub fn columns_swept(&self) -> u32 {
        self.coverage.iter().filter(|&&c| c >= SWEPT_COVERAGE).count() as u32
    }

    /// The columns below [`SWEPT_COVERAGE`]: (1-based column, coverage fraction).
    pub fn columns_short(&self) -> Vec<(u32, f64)> {
        self.coverage.iter().enumerate().filter(|(_, &c)| c < SWEPT_COVERAGE).map(|(i, &c)| (i as u32 + 1, c)).collect()
    }

    /// Called after integrating with the new states.
    pub fn after_step(&mut self, ugvs: &[Vehicle], uavs: &[Vehicle], dt: f64) {
        self.ugv_distance_m += ugvs.iter().filter(|v| v.alive).map(|v| v.vel.norm() * dt).sum::<f64>();
        if self.last_phase.uavs_active() {
            self.uav_distance_m += uavs.iter().filter(|v| v.alive).map(|v| v.vel.norm() * dt).sum::<f64>();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::LogHistogram;

    #[test]
    fn quantiles_are_within_one_bin() {
        let mut h = LogHistogram::default();
        assert_eq!(h.quantile(0.5), None);
        for k in 1..=1000 {
            h.add(k as f64 * 1e-4);
        }
        h.add(f64::NAN);
        h.add(f64::INFINITY);
        assert_eq!(h.count(), 1001);
        let p50 = h.quantile(0.5).unwrap();
        assert!((0.05..=0.05 * 1.13).contains(&p50), "{p50}");
        let p99 = h.quantile(0.99).unwrap();
        assert!((0.099..=0.099 * 1.13).contains(&p99), "{p99}");
        assert!(h.quantile(1.0).unwrap() > 1e4);
    }
}
