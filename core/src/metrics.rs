//! Mission metrics (DESIGN 2.6, 5): go time, assignment, separation and breaches,
//! distance travelled, sweep times, coverage, detection.

use crate::frame::{AgentId, Globals, Goals, Vehicle};
use crate::grid::neighbour_lists;
use crate::index::closest_pair_distance2;
use crate::init::InitialState;
use crate::model::Model;
use crate::switching::Phase;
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
    pub columns_swept: u32,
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
    last_phase: Phase,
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
            columns_swept: 0,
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
            if let Phase::Sweep(k) = self.last_phase {
                self.column_times[(k - 1) as usize].1 = Some(t);
                self.columns_swept += 1;
            }
            match g.phase {
                Phase::Sweep(k) => {
                    if k == 1 {
                        self.go_time_s = Some(t);
                    }
                    if let Some(c) = self.column_times.get_mut((k - 1) as usize) {
                        c.0 = Some(t);
                    }
                }
                Phase::Done => self.sweep_end_time_s = Some(t),
                _ => {}
            }
            self.last_phase = g.phase;
        }
    }

    /// Called after integrating with the new states.
    pub fn after_step(&mut self, ugvs: &[Vehicle], uavs: &[Vehicle], dt: f64) {
        self.ugv_distance_m += ugvs.iter().filter(|v| v.alive).map(|v| v.vel.norm() * dt).sum::<f64>();
        if self.last_phase.uavs_active() {
            self.uav_distance_m += uavs.iter().filter(|v| v.alive).map(|v| v.vel.norm() * dt).sum::<f64>();
        }
    }
}
