//! `paper`: the paper's laws (DESIGN 2.2, 2.3), in the mode `comm.nav` names.
//!
//! - UGV: u_i = sat_vmax(-K_g L grad_i phi_g) with the coordinator's global (gamma, B)
//!   of the tick in `comm.nav = "central"`, the agent's own (gamma_i, B_i) in `"local"`.
//! - UAV: the flocking law w_i of section III-D with the coordinator's (gamma_a, B_a)
//!   and phase of the tick in central mode, its own terms and frame(t)'s phase in local.

use std::borrow::Cow;
use std::sync::Arc;

use cordon_core::flocking::{entry_share, guidance, lateral_centre, run_up, transit_guidance, uav_accel, Formation};
use cordon_core::model::Model;
use cordon_core::navigation::{neighbour_terms, ugv_velocity, NavMode, NavTerms};
use cordon_core::switching::{mean, Phase};
use cordon_core::V2;

use super::{Law, LawCtx, Spec, UavInput, UavLaw, UgvInput, UgvLaw};

pub const LAWS: &[Law] = &[
    Law::Ugv(Spec { name: "paper", keys: &[], messages: false, make: |c| Box::new(PaperUgv::new(c.model, c.model.nav_mode)) }),
    Law::Uav(Spec { name: "paper", keys: &[], messages: false, make: |c| Box::new(PaperUav::new(c.model, c.model.nav_mode)) }),
];

/// The paper's UGV law in one `NavMode`.
#[derive(Debug, Clone)]
pub struct PaperUgv {
    mode: NavMode,
    model: Arc<Model>,
}

impl PaperUgv {
    pub fn new(model: &Arc<Model>, mode: NavMode) -> Self {
        PaperUgv { mode, model: Arc::clone(model) }
    }
}

impl UgvLaw for PaperUgv {
    fn needs_globals(&self) -> bool {
        self.mode == NavMode::Central
    }

    fn velocity(&mut self, x: &UgvInput) -> V2 {
        let m = &self.model;
        let others = x.seen.iter().map(|s| (s.id, s.vehicle.pos));
        let nb = neighbour_terms(x.id, x.me.pos, others, &m.ugv_nav.shell, m.ugv_nav.length_unit);
        let global = match (self.mode, x.globals) {
            (NavMode::Central, Some(g)) => Some(NavTerms { gamma: g.gamma, log_beta: g.log_beta, breaches: 0 }),
            _ => None,
        };
        ugv_velocity(x.me.pos, x.goal, &nb, global.as_ref(), &m.ugv_nav, m.scenario.ugv.max_speed)
    }
}

/// The paper's UAV law in one `NavMode`.
#[derive(Debug, Clone)]
pub struct PaperUav {
    mode: NavMode,
    model: Arc<Model>,
    /// The first tick on which it waited in the run-up for UAVs it did not see
    /// (`uav.entry_wait`).
    waiting_since: Option<u64>,
}

impl PaperUav {
    pub fn new(model: &Arc<Model>, mode: NavMode) -> Self {
        PaperUav { mode, model: Arc::clone(model), waiting_since: None }
    }
}

impl UavLaw for PaperUav {
    fn needs_globals(&self) -> bool {
        self.mode == NavMode::Central
    }

    fn accel(&mut self, x: &UavInput) -> V2 {
        let m = &self.model;
        let seen = x.seen;
        let (phase, global) = match (self.mode, x.globals) {
            (NavMode::Central, Some(g)) => {
                (g.phase, Some(NavTerms { gamma: g.gamma_a, log_beta: g.log_beta_a, breaches: 0 }))
            }
            _ => (x.frame_phase, None),
        };
        if !phase.uavs_active() {
            return V2::zeros();
        }
        let sw = &m.switching;
        // In Transit(k) the formation flies to leg k's entry edge; once staged there it
        // flies as in Sweep(k) (the coordinator's switch follows on its next tick).
        let transit_to = match phase {
            Phase::Transit(k) => {
                let at: Vec<V2> = seen.iter().map(|s| s.vehicle.pos).collect();
                if sw.staged(k, &at) {
                    None
                } else {
                    sw.transit_point(k)
                }
            }
            _ => None,
        };
        let phase = match phase {
            Phase::Transit(k) => Phase::Sweep(k),
            p => p,
        };
        let sweep = sw.sweep(phase).or(sw.columns.last());
        let Some(sweep) = sweep else { return V2::zeros() };
        // Every UAV by its number; the ones not seen drop out of the terms.
        let n = m.n_uav();
        let mut pos = vec![x.me.pos; n];
        let mut vel = vec![x.me.vel; n];
        let mut visible = vec![false; n];
        for s in seen.iter().filter(|s| s.id < n) {
            (pos[s.id], vel[s.id], visible[s.id]) = (s.vehicle.pos, s.vehicle.vel, true);
        }
        let mean_x = mean(seen.iter().map(|s| s.vehicle.pos)).x;
        let mean_vx = mean(seen.iter().map(|s| s.vehicle.vel)).x;
        let centre_x = match phase {
            Phase::Sweep(k) => {
                let ys = seen.iter().map(|s| s.vehicle.pos.y);
                lateral_centre(&m.switching, k, ys, m.scenario.uav.footprint_width, &m.uav)
            }
            _ => sweep.centre_x,
        };
        // Formation edges to vehicles this agent cannot see drop out of its terms.
        let formation = if visible.iter().all(|v| *v) {
            Cow::Borrowed(&m.formation)
        } else {
            let edges = m.formation.edges.iter().copied().filter(|&(a, b, _)| visible[a] && visible[b]).collect();
            Cow::Owned(Formation { edges })
        };
        let along = match phase {
            Phase::Sweep(k) => {
                let ys = seen.iter().map(|s| s.vehicle.pos.y);
                match run_up(k, sweep, ys, m.scenario.uav.footprint_width, &m.uav) {
                    Some(d) => {
                        // Waits in the run-up for the UAVs it does not see, at most
                        // uav.entry_wait from the first tick it waited (once a mission).
                        let mut all_seen = visible.iter().all(|v| *v);
                        if !all_seen {
                            let since = *self.waiting_since.get_or_insert(x.tick);
                            all_seen = x.tick.saturating_sub(since) as f64 * m.dt() >= m.uav.entry_wait;
                        }
                        entry_share(d, centre_x, &pos, mean_x, &formation, all_seen, &m.uav)
                    }
                    None => 1.0,
                }
            }
            _ => 1.0,
        };
        let l = match transit_to {
            Some(point) => {
                let mean_vel = mean(seen.iter().map(|s| s.vehicle.vel));
                transit_guidance(point, mean(seen.iter().map(|s| s.vehicle.pos)), mean_vel, &m.uav)
            }
            None => guidance(centre_x, sweep.direction, mean_x, mean_vx, along, &m.uav),
        };
        let lu = m.uav.nav.length_unit;
        let nb = neighbour_terms(x.id, x.me.pos, seen.iter().map(|s| (s.id, s.vehicle.pos)), &m.uav.nav.shell, lu);
        uav_accel(x.id, &pos, &vel, &formation, &nb, global.as_ref(), l, &m.uav)
    }
}

/// Builds the paper laws in local mode (the `local` law).
pub(super) fn local_ugv(c: &LawCtx) -> Box<dyn UgvLaw> {
    Box::new(PaperUgv::new(c.model, NavMode::Local))
}

/// Builds the paper UAV law in local mode (the `local` law).
pub(super) fn local_uav(c: &LawCtx) -> Box<dyn UavLaw> {
    Box::new(PaperUav::new(c.model, NavMode::Local))
}
