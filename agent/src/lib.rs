//! # cordon-agent
//!
//! One vehicle's control step (DESIGN 2.2, 2.3, 3): from the world's frame, its
//! neighbours (r < eps) and — in `comm.nav = "central"` — the coordinator's globals of
//! the same tick. The `cordon-agent` process and the in-process runner both call
//! [`Agent::step`]; there is no second copy of the math.

pub mod faults;
pub mod node;
pub mod perception;

use cordon_core::flocking::{guidance, uav_accel, Formation};
use cordon_core::frame::{AgentId, Frame, Globals, Kind};
use cordon_core::model::Model;
use cordon_core::navigation::{neighbour_terms, ugv_velocity, NavMode, NavTerms};
use cordon_core::switching::mean;
use cordon_core::V2;

use perception::Perception;

/// One vehicle's controller.
#[derive(Debug, Clone)]
pub struct Agent {
    pub kind: Kind,
    pub id: usize,
    model: Model,
    perception: Perception,
}

impl Agent {
    pub fn new(model: &Model, agent: AgentId) -> Self {
        let number = model.fleet().number(agent) as u32;
        let perception = Perception::new(&model.scenario.comm, model.scenario.run.seed, number);
        Agent { kind: agent.kind, id: agent.index, model: model.clone(), perception }
    }

    /// Whether this agent needs the coordinator's globals of the tick before it can act.
    pub fn needs_globals(&self) -> bool {
        self.model.nav_mode == NavMode::Central
    }

    /// The control of tick `frame.tick`: a velocity [m/s] for a UGV, an acceleration
    /// [m/s^2] for a UAV. `globals` must be of the same tick when `needs_globals()`;
    /// `goal` is this UGV's goal (ignored for UAVs).
    pub fn step(&mut self, frame: &Frame, globals: Option<&Globals>, goal: V2) -> V2 {
        match self.kind {
            Kind::Ugv => self.ugv(frame, globals, goal),
            Kind::Uav => self.uav(frame, globals),
        }
    }

    fn ugv(&mut self, frame: &Frame, globals: Option<&Globals>, goal: V2) -> V2 {
        let seen = self.perception.perceive(self.id, &frame.ugvs);
        let m = &self.model;
        let me = frame.ugvs[self.id];
        if !me.alive {
            return V2::zeros();
        }
        let others = seen.iter().enumerate().filter(|(_, s)| s.visible).map(|(j, s)| (j, s.pos));
        let nb = neighbour_terms(self.id, me.pos, others, &m.ugv_nav.shell, m.ugv_nav.length_unit);
        let global = match (m.nav_mode, globals) {
            (NavMode::Central, Some(g)) => Some(NavTerms { gamma: g.gamma, log_beta: g.log_beta, breaches: 0 }),
            _ => None,
        };
        ugv_velocity(me.pos, goal, &nb, global.as_ref(), &m.ugv_nav, m.scenario.ugv.max_speed)
    }

    fn uav(&mut self, frame: &Frame, globals: Option<&Globals>) -> V2 {
        let seen = self.perception.perceive(self.id, &frame.uavs);
        let m = &self.model;
        let (phase, global) = match (m.nav_mode, globals) {
            (NavMode::Central, Some(g)) => {
                (g.phase, Some(NavTerms { gamma: g.gamma_a, log_beta: g.log_beta_a, breaches: 0 }))
            }
            _ => (frame.phase, None),
        };
        if !phase.uavs_active() {
            return V2::zeros();
        }
        let sweep = m.switching.sweep(phase).or(m.switching.columns.last());
        let Some(sweep) = sweep else { return V2::zeros() };
        let pos: Vec<V2> = seen.iter().map(|s| s.pos).collect();
        let vel: Vec<V2> = seen.iter().map(|s| s.vel).collect();
        let mean_x = mean(seen.iter().filter(|s| s.visible).map(|s| s.pos)).x;
        let l = guidance(sweep.centre_x, sweep.direction, mean_x, &m.uav);
        let lu = m.uav.nav.length_unit;
        let visible = seen.iter().enumerate().filter(|(_, s)| s.visible).map(|(j, s)| (j, s.pos));
        let nb = neighbour_terms(self.id, pos[self.id], visible, &m.uav.nav.shell, lu);
        // Formation edges to vehicles this agent cannot see drop out of its terms.
        let formation = if self.perception.is_perfect() {
            std::borrow::Cow::Borrowed(&m.formation)
        } else {
            let edges =
                m.formation.edges.iter().copied().filter(|&(a, b, _)| seen[a].visible && seen[b].visible).collect();
            std::borrow::Cow::Owned(Formation { edges })
        };
        uav_accel(self.id, &pos, &vel, &formation, &nb, global.as_ref(), l, &m.uav)
    }
}
