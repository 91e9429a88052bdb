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

use cordon_core::agreement::{Agreement, UgvView};
use cordon_core::frame::{AgentId, Answer, Globals, Kind, Msg, Vehicle, LAW_WORDS, WORD_NOT_YET, WORD_PHI};
use cordon_core::model::Model;
use cordon_core::scenario::ScenarioError;
use cordon_core::switching::Phase;
use cordon_core::V2;

use laws::{Registry, UavInput, UavLaw, UgvInput, UgvLaw};
use perception::{Messages, Perception};
use std::sync::Arc;

/// What an agent is given on one tick.
#[derive(Clone, Copy)]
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
    /// The messages of the vehicles of its kind relayed with this frame (what they
    /// sent with their controls of the previous tick), by number within the kind;
    /// None when the run relays none (`Model::messages`).
    pub msgs: Messages<'a>,
    /// The generation of the goal set in force (UGVs; 0 for UAVs).
    pub goal_generation: u32,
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
    /// Its side of the decentralised decisions (`run.decentralised`).
    agreement: Option<Agreement>,
    /// The goal generation of the assignment (the first it was given).
    assigned: Option<u32>,
    /// The newest goal generation it was given.
    generation: u32,
    /// Samples from the coordinator it was handed after the assignment (globals, newer
    /// goal sets).
    central: u32,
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
        let comm = &model.scenario.comm;
        let comm = match agent.kind {
            Kind::Ugv => comm.clone(),
            Kind::Uav => cordon_core::scenario::Comm { range: comm.uav_range, ..comm.clone() },
        };
        let perception = Perception::new(&comm, model.scenario.run.seed, number);
        let law = match agent.kind {
            Kind::Ugv => Control::Ugv(laws.ugv(model)?),
            Kind::Uav => Control::Uav(laws.uav(model)?),
        };
        let s = &model.scenario;
        let agreement = s.run.decentralised.then(Agreement::default);
        let a = Agent {
            kind: agent.kind,
            id: agent.index,
            model: Arc::clone(model),
            perception,
            law,
            agreement,
            assigned: None,
            generation: 0,
            central: 0,
        };
        if s.run.decentralised && a.needs_globals() {
            let key = format!("{}.controller", agent.kind.name());
            let name = match agent.kind {
                Kind::Ugv => &s.ugv.controller,
                Kind::Uav => &s.uav.controller,
            };
            return Err(ScenarioError {
                file: s.run.name.clone(),
                key: "run.decentralised".into(),
                message: format!(
                    "the {} law {name:?} ({key}) needs the coordinator's globals (comm.nav = \"central\"); a decentralised run needs a law that does not: {}",
                    agent.kind.name(),
                    match agent.kind {
                        Kind::Ugv => "\"dnf\", \"consensus\" or \"local\"",
                        Kind::Uav => "\"local\"",
                    }
                ),
            });
        }
        Ok(a)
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
            // with messages, everyone within comm.range (their radios' reach), not only
            // those within the sensing zone
            Kind::Ugv => {
                let reach = if self.model.messages() { f64::INFINITY } else { s.ugv.sensing_zone };
                Some(self.perception.radius(reach, s.ugv.max_speed, s.run.dt))
            }
            Kind::Uav => None,
        }
    }

    /// The control of tick `obs.tick`: a velocity [m/s] for a UGV, an acceleration
    /// [m/s^2] for a UAV, and the rest of its answer (its message, the phase it
    /// announces). `globals` must be of the same tick when `needs_globals()`;
    /// `goals` is every UGV's goal by number, the goal set in force (empty for UAVs).
    pub fn step(&mut self, obs: &Observation, globals: Option<&Globals>, goals: &[V2]) -> (V2, Answer) {
        let msgs = if self.model.messages() { obs.msgs } else { None };
        let seen = self.perception.perceive(obs.tick, obs.me, self.id, obs.around, msgs);
        self.count_central(obs.tick, globals.is_some(), obs.goal_generation);
        let heard = seen.iter().filter(|s| s.msg.is_some()).count() as u32;
        let (tick, id, me) = (obs.tick, self.id, obs.me);
        let mut answer = Answer { msg: None, announce: obs.frame_phase, heard, central: self.central };
        let (u, words, phi) = match &mut self.law {
            Control::Ugv(law) => {
                // a UGV without a goal in the set holds still (the process checks first)
                let Some(&goal) = goals.get(id).filter(|_| me.alive) else { return (V2::zeros(), answer) };
                let u = law.velocity(&UgvInput { tick, id, me, goal, goals, seen: &seen, globals });
                if let (Some(a), Some(rule)) = (self.agreement.as_mut(), self.model.go_rule.as_ref()) {
                    let view: Vec<(Option<usize>, bool, Option<f64>)> = seen
                        .iter()
                        .filter(|s| s.id != id)
                        .map(|s| {
                            let holds = goals.get(s.id).and_then(|g| rule.point_of(*g));
                            (holds, s.vehicle.alive, s.msg.map(|m| m[WORD_NOT_YET]))
                        })
                        .collect();
                    let v = UgvView {
                        tick,
                        me,
                        goal,
                        holds: rule.point_of(goal),
                        seen: &view,
                        frame_phase: obs.frame_phase,
                    };
                    answer.announce = a.ugv(rule, &v);
                }
                (u, law.message(), law.phi_estimate())
            }
            Control::Uav(law) => {
                let phase = match self.agreement.as_mut() {
                    Some(a) => a.uav(&self.model.switching, obs.frame_phase, seen.iter().map(|s| s.vehicle)),
                    None => obs.frame_phase,
                };
                answer.announce = phase;
                let w = law.accel(&UavInput { tick, id, me, frame_phase: phase, seen: &seen, globals });
                (w, law.message(), None)
            }
        };
        if self.model.messages() {
            answer.msg = Some(self.message(&words, phi));
        }
        (u, answer)
    }

    /// Its message: the law's words, its estimate of phi_g, the go agreement's word.
    fn message(&self, words: &[f64; LAW_WORDS], phi: Option<f64>) -> Msg {
        let mut m = [0.0; cordon_core::frame::MSG_WORDS];
        m[..LAW_WORDS].copy_from_slice(words);
        m[WORD_PHI] = phi.unwrap_or(-1.0);
        m[WORD_NOT_YET] = self.agreement.as_ref().map_or(0.0, |a| a.not_yet() as f64);
        // the world drops a message with a non-finite word (and the control with it)
        m
    }

    /// Counts what the coordinator sent it after the assignment (tick 0): every globals
    /// sample of a later tick, and every goal set newer than the assignment's.
    fn count_central(&mut self, tick: u64, globals: bool, generation: u32) {
        if generation > 0 {
            match self.assigned {
                None => self.assigned = Some(generation),
                Some(_) if generation != self.generation => self.central += 1,
                Some(_) => {}
            }
            self.generation = generation;
        }
        if globals && tick > 0 {
            self.central += 1;
        }
    }

    /// Samples from the coordinator it was handed after the assignment, so far.
    pub fn central_samples(&self) -> u32 {
        self.central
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
                    let obs = |around| Observation {
                        tick,
                        frame_phase: Phase::Converge,
                        me: frame[i],
                        around,
                        msgs: None,
                        goal_generation: 1,
                    };
                    let goals = vec![V2::new(450.0, 450.0); n];
                    let ua = by_index[i].step(&obs(&a), Some(&g), &goals).0;
                    let ub = by_lists[i].step(&obs(&b), Some(&g), &goals).0;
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
