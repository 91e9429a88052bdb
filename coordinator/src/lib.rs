//! # cordon-coordinator
//!
//! The coordinator's per-tick step (DESIGN 3): the central guard-point assignment once,
//! then each tick the global UGV terms (gamma, B, phi_g), the UAV formation terms
//! (gamma_a, B_a), and the phase / column switching. Plain functions over plain data:
//! the `cordon-coordinator` process and the in-process runner both call exactly these.

use cordon_core::assignment::{self, Assignment};
use cordon_core::frame::{Frame, Globals, Goals};
use cordon_core::model::Model;
use cordon_core::navigation::{global_log_beta, phi, ugv_terms};
use cordon_core::scenario::AssignmentKind;
use cordon_core::switching::{mean, Phase};
use cordon_core::V2;

/// Coordinator state.
#[derive(Debug, Clone)]
pub struct Coordinator {
    model: Model,
    goals: Goals,
    assignment: Option<Assignment>,
    phase: Phase,
}

impl Coordinator {
    pub fn new(model: &Model) -> Self {
        Coordinator {
            model: model.clone(),
            goals: Goals { generation: 0, points: Vec::new() },
            assignment: None,
            phase: Phase::Assign,
        }
    }

    /// Assign guard points from the initial frame (paper III-B): rows are guard points,
    /// columns UGVs; a spare's goal is its own initial position (DESIGN 2.5).
    pub fn assign(&mut self, frame0: &Frame) -> Result<&Goals, String> {
        let ugv: Vec<V2> = frame0.ugvs.iter().map(|v| v.pos).collect();
        let points = &self.model.partition.guard_points;
        let cost = assignment::distance_matrix(points, &ugv);
        let a = match self.model.scenario.ugv.assignment {
            AssignmentKind::Hungarian => assignment::hungarian(&cost),
            AssignmentKind::Bottleneck => assignment::bottleneck(&cost),
            AssignmentKind::Greedy => assignment::greedy(&cost),
            AssignmentKind::Auction => {
                return Err("ugv.assignment = \"auction\" needs the agent processes (not implemented yet)".into())
            }
        }
        .map_err(|e| e.to_string())?;
        let mut goals = ugv.clone();
        for (p, &v) in a.vehicle_of_point.iter().enumerate() {
            goals[v] = points[p];
        }
        self.goals = Goals { generation: self.goals.generation + 1, points: goals };
        self.assignment = Some(a);
        Ok(&self.goals)
    }

    pub fn goals(&self) -> &Goals {
        &self.goals
    }

    pub fn assignment(&self) -> Option<&Assignment> {
        self.assignment.as_ref()
    }

    /// The globals of tick `frame.tick`, and the phase decided on this frame.
    pub fn step(&mut self, frame: &Frame) -> Globals {
        let m = &self.model;
        let ugv_pos: Vec<V2> = frame.ugvs.iter().map(|v| v.pos).collect();
        let alive: Vec<bool> = frame.ugvs.iter().map(|v| v.alive).collect();
        let all = vec![true; ugv_pos.len()];
        let mut t = ugv_terms(&ugv_pos, &self.goals.points, &alive, &m.ugv_nav);
        // Lost vehicles are still physical obstacles: B runs over every UGV.
        (t.log_beta, t.breaches) = global_log_beta(&ugv_pos, &all, &m.ugv_nav.shell, m.ugv_nav.length_unit);
        let phi_g = phi(t.gamma, t.log_beta, m.ugv_nav.k);
        let uav_pos: Vec<V2> = frame.uavs.iter().map(|v| v.pos).collect();
        let ualive = vec![true; uav_pos.len()];
        let lu = m.uav.nav.length_unit;
        let gamma_a = m.formation.gamma(&uav_pos, lu, None);
        let (log_beta_a, _) = global_log_beta(&uav_pos, &ualive, &m.uav.nav.shell, lu);
        let all_alive = alive.iter().all(|a| *a);
        let ybar = mean(uav_pos.iter().copied()).y;
        self.phase = m.switching.next(self.phase, phi_g, all_alive, ybar);
        Globals {
            tick: frame.tick,
            gamma: t.gamma,
            log_beta: t.log_beta,
            phi_g,
            gamma_a,
            log_beta_a,
            phase: self.phase,
            goal_generation: self.goals.generation,
        }
    }
}
