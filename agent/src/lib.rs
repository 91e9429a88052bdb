//! # cordon-agent
//!
//! One vehicle's control step (DESIGN 2.2, 2.3, 3): from its own state, the vehicles of
//! its kind around it ([`Observation`]) as it perceives them ([`perception`]), the goal
//! set and — only when its law needs them — the coordinator's globals of the same tick.
//! The law is a plug-in chosen by `ugv.controller` / `uav.controller` ([`laws`]). The
//! `cordon-agent` process ([`node`]) and the in-process runner both call
//! [`Agent::step`]; there is no second copy of the math.

pub mod faults;
pub mod laws;
pub mod node;
pub mod perception;

use cordon_core::frame::{AgentId, Globals, Kind, Vehicle};
use cordon_core::model::Model;
use cordon_core::scenario::ScenarioError;
use cordon_core::switching::Phase;
use cordon_core::V2;

use laws::{Registry, UavInput, UavLaw, UgvInput, UgvLaw};
use perception::Perception;
use std::sync::Arc;

/// What an agent is given on one tick.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    pub tick: u64,
    /// frame(t)'s phase: the coordinator's decision of the previous tick.
    pub frame_phase: Phase,
    /// The agent's own state (exact).
    pub me: Vehicle,
    /// The vehicles of its kind around it, `(number within the kind, state)`, ascending:
    /// at least every one within [`Agent::radius`] (UAVs: all of them); it may include
    /// the agent itself and vehicles farther away.
    pub around: &'a [(usize, Vehicle)],
}

/// One vehicle's law.
#[derive(Debug)]
enum Control {
    Ugv(Box<dyn UgvLaw>),
    Uav(Box<dyn UavLaw>),
}

/// One vehicle's controller: its perception filter and its law.
#[derive(Debug)]
pub struct Agent {
    pub kind: Kind,
    pub id: usize,
    /// Shared: the in-process runner holds thousands of agents, and the model holds
    /// every guard point.
    model: Arc<Model>,
    perception: Perception,
    law: Control,
}

impl Agent {
    /// The agent with the law its scenario names among the built-in laws.
    pub fn new(model: &Arc<Model>, agent: AgentId) -> Result<Self, ScenarioError> {
        Agent::with_laws(model, agent, &Registry::builtin())
    }

    /// The agent with the law its scenario names in `laws`; an unknown law or a bad
    /// key of it is the scenario's error.
    pub fn with_laws(model: &Arc<Model>, agent: AgentId, laws: &Registry) -> Result<Self, ScenarioError> {
        let number = model.fleet().number(agent) as u32;
        let perception = Perception::new(&model.scenario.comm, model.scenario.run.seed, number);
        let law = match agent.kind {
            Kind::Ugv => Control::Ugv(laws.ugv(model)?),
            Kind::Uav => Control::Uav(laws.uav(model)?),
        };
        Ok(Agent { kind: agent.kind, id: agent.index, model: Arc::clone(model), perception, law })
    }

    /// Whether this agent needs the coordinator's globals of the tick before it can
    /// act: its law says.
    pub fn needs_globals(&self) -> bool {
        match &self.law {
            Control::Ugv(l) => l.needs_globals(),
            Control::Uav(l) => l.needs_globals(),
        }
    }

    /// How far around itself (metres) the agent must be given the vehicles of its kind;
    /// None: all of them (the UAVs fly in formation with every other UAV).
    pub fn radius(&self) -> Option<f64> {
        let s = &self.model.scenario;
        match self.kind {
            Kind::Ugv => Some(self.perception.radius(s.ugv.sensing_zone, s.ugv.max_speed, s.run.dt)),
            Kind::Uav => None,
        }
    }

    /// The control of tick `obs.tick`: a velocity [m/s] for a UGV, an acceleration
    /// [m/s^2] for a UAV. `globals` must be of the same tick when `needs_globals()`;
    /// `goals` is every UGV's goal by number, the goal set in force (empty for UAVs).
    pub fn step(&mut self, obs: &Observation, globals: Option<&Globals>, goals: &[V2]) -> V2 {
        let seen = self.perception.perceive(obs.tick, obs.me, self.id, obs.around);
        let (tick, id, me) = (obs.tick, self.id, obs.me);
        match &mut self.law {
            Control::Ugv(law) => {
                // a UGV without a goal in the set holds still (the process checks first)
                let Some(&goal) = goals.get(id).filter(|_| me.alive) else { return V2::zeros() };
                law.velocity(&UgvInput { tick, id, me, goal, goals, seen: &seen, globals })
            }
            Control::Uav(law) => {
                law.accel(&UavInput { tick, id, me, frame_phase: obs.frame_phase, seen: &seen, globals })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::grid::within;
    use cordon_core::index::Grid;
    use cordon_core::rng::{Rng, Stream};
    use cordon_core::scenario::parse;

    const CELLS: &str =
        "[area]\nlayout = \"cells\"\ncells = 4\ncolumn_width = 600.0\n[ugv]\ncount = 40\n[uav]\ncount = 4\n";

    /// A UGV agent (paper and dnf laws) given the vehicles within its radius from
    /// [`within`] (all agents at once) computes the same bits as one given an index query's superset
    /// ([`Grid::near`]), tick after tick, with perfect perception and with a delay and
    /// drops (whose history holds what the agent was given): dense random fleets, UGVs
    /// exactly on cell edges and exactly the radius apart.
    #[test]
    fn within_lists_give_the_controls_of_the_index_query() {
        let knobs = [vec![], vec!["comm.delay_ticks=2".to_string(), "comm.drop_prob=0.3".to_string()]];
        let laws = ["ugv.controller=\"paper\"", "ugv.controller=\"dnf\""];
        for (comm, law) in knobs.iter().flat_map(|k| laws.iter().map(move |l| (k, l))) {
            let set: Vec<String> = comm.iter().cloned().chain([law.to_string()]).collect();
            let s = parse(CELLS, "c.toml", "c", &set).unwrap();
            let m = Arc::new(Model::new(&s).unwrap());
            let n = m.n_ugv();
            let agents = || (0..n).map(|i| Agent::new(&m, AgentId::ugv(i))).collect::<Result<Vec<Agent>, _>>();
            let mut by_index = agents().unwrap();
            let mut by_lists = agents().unwrap();
            let r = by_index[0].radius().unwrap();
            let mut rng = Rng::new(13, Stream::Target, 0);
            let mut pos: Vec<V2> = (0..n).map(|_| V2::new(rng.range(0.0, 900.0), rng.range(0.0, 900.0))).collect();
            pos[1] = pos[0] + V2::new(r, 0.0);
            pos[2] = pos[0] + V2::new(0.0, 2.0 * r);
            pos[3] = pos[0] + V2::new(150.0, 0.0);
            let mut nonzero = 0;
            for tick in 0..8u64 {
                let frame: Vec<Vehicle> =
                    pos.iter().map(|&p| Vehicle { pos: p, vel: V2::zeros(), alive: true }).collect();
                let g = Globals {
                    tick,
                    gamma: 40.0,
                    log_beta: -0.7,
                    phi_g: 1.0,
                    gamma_a: 0.0,
                    log_beta_a: 0.0,
                    phase: Phase::Converge,
                    goal_generation: 1,
                };
                let grid = Grid::build(&pos, |_| true, m.scenario.ugv.sensing_zone);
                let lists = within(&pos, r);
                let mut near = Vec::new();
                for i in 0..n {
                    grid.near(pos[i], r, &mut near);
                    let a: Vec<(usize, Vehicle)> = near.iter().map(|&j| (j, frame[j])).collect();
                    let b: Vec<(usize, Vehicle)> = lists.of(i).iter().map(|&j| (j, frame[j])).collect();
                    let obs = |around| Observation { tick, frame_phase: Phase::Converge, me: frame[i], around };
                    let goals = vec![V2::new(450.0, 450.0); n];
                    let ua = by_index[i].step(&obs(&a), Some(&g), &goals);
                    let ub = by_lists[i].step(&obs(&b), Some(&g), &goals);
                    assert_eq!(
                        (ua.x.to_bits(), ua.y.to_bits()),
                        (ub.x.to_bits(), ub.y.to_bits()),
                        "tick {tick} ugv {i}"
                    );
                    nonzero += usize::from(b.len() > 1);
                }
                for (k, p) in pos.iter_mut().enumerate() {
                    *p += V2::new((k % 3) as f64 - 1.0, (k % 5) as f64 - 2.0) * 0.5;
                }
            }
            assert!(nonzero > 50, "too few agents with neighbours: {nonzero}");
        }
    }
}
