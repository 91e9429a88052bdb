//! World state and its tick.

use cordon_core::coverage::Coverage;
use cordon_core::frame::{AgentId, Answer, Frame, Globals, Goals, Kind, Msg, Vehicle, WORD_PHI};
use cordon_core::init::InitialState;
use cordon_core::metrics::{Detection, Fault, Metrics};
use cordon_core::model::Model;
use cordon_core::sensing::{detect, rays_hit};
use cordon_core::switching::Phase;
use cordon_core::target::Target;
use cordon_core::V2;

/// Every agent's control of one tick: UGV velocities [m/s], UAV accelerations [m/s^2],
/// and the rest of each agent's answer (its message, its announced phase).
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    pub ugv: Vec<V2>,
    pub uav: Vec<V2>,
    /// By fleet number (UGVs first).
    pub answers: Vec<Answer>,
}

impl Controls {
    pub fn zeros(n_ugv: usize, n_uav: usize) -> Self {
        Controls {
            ugv: vec![V2::zeros(); n_ugv],
            uav: vec![V2::zeros(); n_uav],
            answers: vec![Answer::default(); n_ugv + n_uav],
        }
    }

    /// Set one agent's control and answer of this tick.
    pub fn set(&mut self, agent: AgentId, u: V2, answer: Answer) {
        let n = match agent.kind {
            Kind::Ugv => {
                self.ugv[agent.index] = u;
                agent.index
            }
            Kind::Uav => {
                self.uav[agent.index] = u;
                self.ugv.len() + agent.index
            }
        };
        self.answers[n] = answer;
    }
}

/// The live UGVs (ascending) that may see a target moving from `p`: a superset of those
/// within `reach` of it — every one whose x and y are both within `2 reach` of `p`'s
/// (and any with a non-finite position, as an index returns those to every query).
/// One pass over the positions, O(N), with no index to build for a single query; the
/// consumers (`rays_hit`, `detect`) give the others no weight, so the answers are those
/// of checking every UGV, bit for bit.
pub fn near_target(ugvs: &[Vehicle], p: V2, reach: f64) -> Vec<usize> {
    let r = 2.0 * reach;
    (0..ugvs.len())
        .filter(|&i| {
            let d = ugvs[i].pos - p;
            ugvs[i].alive && !(d.x.abs() > r || d.y.abs() > r)
        })
        .collect()
}

/// The simulated world. Owns simulated time: `t = tick * dt`, never the wall clock.
#[derive(Debug, Clone)]
pub struct World {
    model: Model,
    tick: u64,
    ugvs: Vec<Vehicle>,
    uavs: Vec<Vehicle>,
    /// The phase the coordinator decided on the previous tick (frame(t).phase).
    last_phase: Phase,
    target: Target,
    goals: Goals,
    coverage: Coverage,
    /// Faults (index into metrics.faults) of lost UGVs and the guard point they held,
    /// waiting for the coordinator's reassignment.
    pending: Vec<(usize, Option<V2>)>,
    /// The messages relayed with the current frame (fleet order): what each live agent
    /// sent with its control of the previous tick.
    msgs: Vec<Option<Msg>>,
    /// The globals of the last step as applied: the coordinator's, with the phase the
    /// vehicles announced in a decentralised run.
    applied: Option<Globals>,
    pub metrics: Metrics,
}

impl World {
    pub fn new(model: &Model, init: &InitialState) -> Self {
        let ugvs = init.ugv_pos.iter().map(|&pos| Vehicle { pos, vel: V2::zeros(), alive: true }).collect();
        let uavs =
            init.uav_pos.iter().zip(&init.uav_vel).map(|(&pos, &vel)| Vehicle { pos, vel, alive: true }).collect();
        let target = Target::new(init.target_start, init.target_heading, &model.target, model.scenario.run.seed);
        World {
            model: model.clone(),
            tick: 0,
            ugvs,
            uavs,
            last_phase: Phase::Assign,
            target,
            goals: Goals { generation: 0, points: init.ugv_pos.clone() },
            coverage: Coverage::new(&model.partition.columns),
            pending: Vec::new(),
            msgs: vec![None; model.fleet().len()],
            applied: None,
            metrics: Metrics::new(model, init),
        }
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Simulated time of the current tick, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.model.dt()
    }

    /// frame(t) (DESIGN 3).
    pub fn frame(&self) -> Frame {
        Frame {
            tick: self.tick,
            t: self.time(),
            phase: self.last_phase,
            ugvs: self.ugvs.clone(),
            uavs: self.uavs.clone(),
        }
    }

    pub fn set_goals(&mut self, goals: &Goals) {
        if self.metrics.assignment_total_m.is_none() {
            self.metrics.set_assignment(goals, &self.model);
        }
        // Faults waiting for the coordinator's answer: who holds the orphaned point now?
        for (f, point) in self.pending.drain(..) {
            let fault = &mut self.metrics.faults[f];
            let Some(p) = point else { continue };
            let holder = goals.points.iter().enumerate().find(|(i, g)| **g == p && self.ugvs[*i].alive).map(|(i, _)| i);
            fault.action = match holder {
                Some(i) => format!("{}; guard point ({}, {}) reassigned to ugv {i}", fault.action, p.x, p.y),
                None => format!("{}; fence gap at guard point ({}, {}): no spare", fault.action, p.x, p.y),
            };
        }
        self.goals = goals.clone();
    }

    /// Guard points that no live UGV holds (the fence's gaps).
    /// The metrics as the run ends here, also when it is cut short (an interrupt): the
    /// coverage so far (the step fills it in only when the mission ends).
    pub fn final_metrics(&mut self) -> &Metrics {
        self.metrics.coverage = self.coverage.fractions();
        &self.metrics
    }

    pub fn fence_gaps(&self) -> Vec<V2> {
        self.model
            .partition
            .guard_points
            .iter()
            .copied()
            .filter(|p| !self.goals.points.iter().zip(&self.ugvs).any(|(g, v)| v.alive && g == p))
            .collect()
    }

    pub fn goals(&self) -> &Goals {
        &self.goals
    }

    /// The messages relayed with frame(t) (fleet order; all None in a run without
    /// messages).
    pub fn messages(&self) -> &[Option<Msg>] {
        &self.msgs
    }

    /// The globals the last [`World::step`] applied (what the tick records): the
    /// coordinator's; with `run.decentralised`, their phase is the latest of the live
    /// vehicles' announcements (`cordon_core::agreement`).
    pub fn applied(&self) -> Option<&Globals> {
        self.applied.as_ref()
    }

    /// The globals tick t applies given the coordinator's `g` and the answers `c`.
    fn decide(&self, g: &Globals, c: &Controls) -> Globals {
        if !self.model.scenario.run.decentralised {
            return *g;
        }
        let alive = self.ugvs.iter().chain(&self.uavs).map(|v| v.alive);
        let phase = c
            .answers
            .iter()
            .zip(alive)
            .filter(|(_, alive)| *alive)
            .fold(self.last_phase, |p, (a, _)| p.later(a.announce));
        Globals { phase, ..*g }
    }

    /// The messages' metrics of tick t, and the messages relayed with frame(t + 1).
    fn exchange(&mut self, g: &Globals, c: &Controls) {
        let n_ugv = self.ugvs.len();
        let alive: Vec<bool> = self.ugvs.iter().chain(&self.uavs).map(|v| v.alive).collect();
        let x = &mut self.metrics.exchange;
        // The estimate matters until the go; after it phi_g falls towards 0 and any error
        // is large relative to it.
        let converging = g.phase == Phase::Converge;
        for (n, a) in c.answers.iter().enumerate() {
            if let Some(c) = x.central.get_mut(n) {
                *c = (*c).max(a.central);
            }
            if !alive.get(n).copied().unwrap_or(false) {
                continue;
            }
            x.agent_ticks += 1;
            x.heard += u64::from(a.heard);
            if let Some(m) = a.msg {
                x.sent += 1;
                if n < n_ugv && converging && m[WORD_PHI] >= 0.0 && g.phi_g > 0.0 {
                    x.phi_error.add((m[WORD_PHI] - g.phi_g).abs() / g.phi_g);
                }
            }
        }
        if self.model.scenario.run.decentralised && x.observer_go_s.is_none() && g.phase.past_go() {
            x.observer_go_s = Some(self.tick as f64 * self.model.dt());
        }
        if self.model.messages() {
            for (n, m) in self.msgs.iter_mut().enumerate() {
                *m = if alive[n] { c.answers.get(n).and_then(|a| a.msg) } else { None };
            }
        }
    }

    /// The model this world integrates.
    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn target_pos(&self) -> V2 {
        self.target.pos
    }

    /// Mark a vehicle lost because of `what`: it stops and stays where it is, and a
    /// fault is recorded. A lost UGV's guard point is resolved when the coordinator's
    /// next goals arrive ([`World::set_goals`]).
    pub fn mark_lost(&mut self, agent: AgentId, what: &str) {
        let (kind, id) = (agent.kind, agent.index);
        let v = match kind {
            Kind::Ugv => self.ugvs.get_mut(id),
            Kind::Uav => self.uavs.get_mut(id),
        };
        let Some(v) = v else { return };
        if !v.alive {
            return;
        }
        v.alive = false;
        v.vel = V2::zeros();
        let point = match kind {
            Kind::Ugv => self.goals.points.get(id).copied().filter(|g| self.model.partition.guard_points.contains(g)),
            Kind::Uav => None,
        };
        self.metrics.faults.push(Fault {
            who: agent.to_string(),
            tick: self.tick,
            time_s: self.time(),
            what: what.to_string(),
            action: "vehicle marked lost and stopped".into(),
        });
        if kind == Kind::Ugv {
            self.pending.push((self.metrics.faults.len() - 1, point));
        }
    }

    /// Record a fault that is not a vehicle (e.g. the coordinator).
    pub fn note_fault(&mut self, who: &str, what: &str, action: &str) {
        let (tick, time_s) = (self.tick, self.time());
        self.metrics.faults.push(Fault { who: who.into(), tick, time_s, what: what.into(), action: action.into() });
    }

    /// The world's check of one received control (DESIGN: never feed on bad data):
    /// finite, and within the vehicle's limit (UGV: max_speed; UAV: max_accel, or
    /// 1e6 m/s^2 when unlimited). Err names the reason; the caller counts it.
    pub fn check_control(&self, kind: Kind, u: [f64; 2]) -> Result<V2, String> {
        let v = V2::new(u[0], u[1]);
        if !v.x.is_finite() || !v.y.is_finite() {
            return Err(format!("non-finite control {u:?}"));
        }
        let s = &self.model.scenario;
        let limit = match kind {
            Kind::Ugv => s.ugv.max_speed,
            Kind::Uav if s.uav.max_accel.is_finite() => s.uav.max_accel,
            Kind::Uav => 1e6,
        };
        if v.norm() > limit * (1.0 + 1e-9) {
            return Err(format!("control magnitude {} above the limit {limit}", v.norm()));
        }
        Ok(v)
    }

    /// The command that stops `agent` (a stale command on the wall clock,
    /// docs/realtime.md): a UGV's velocity 0; a UAV's deceleration -v / dt, within
    /// `uav.max_accel`.
    pub fn stop_command(&self, agent: AgentId) -> V2 {
        match agent.kind {
            Kind::Ugv => V2::zeros(),
            Kind::Uav => {
                let v = self.uavs.get(agent.index).map_or(V2::zeros(), |v| v.vel);
                let w = -v / self.model.dt();
                let max = self.model.scenario.uav.max_accel;
                if w.norm() > max {
                    w * (max / w.norm())
                } else {
                    w
                }
            }
        }
    }

    /// Whether a vehicle is alive.
    pub fn alive(&self, agent: AgentId) -> bool {
        match agent.kind {
            Kind::Ugv => self.ugvs.get(agent.index).is_some_and(|v| v.alive),
            Kind::Uav => self.uavs.get(agent.index).is_some_and(|v| v.alive),
        }
    }

    /// Integrate tick t -> t+1 with the coordinator's globals(t) and the controls(t)
    /// (in a decentralised run, with the phase the vehicles announced: [`World::applied`]).
    /// Returns true when the mission is over (Done, detection with
    /// `stop_on_detection`, or `max_time`).
    pub fn step(&mut self, coordinator: &Globals, c: &Controls) -> bool {
        let g = &self.decide(coordinator, c);
        self.exchange(coordinator, c);
        self.applied = Some(*g);
        let m = &self.model;
        let dt = m.dt();
        let t = self.time();
        let active = g.phase.uavs_active();
        self.metrics.observe(self.tick, t, g, &self.ugvs, m);

        // Target and sensors on the tick's positions.
        let p0 = self.target.pos;
        let active_uavs: Vec<V2> =
            if active { self.uavs.iter().filter(|v| v.alive).map(|v| v.pos).collect() } else { Vec::new() };
        // Only UGVs within reach of the target's motion can see it.
        let range = m.scenario.ugv.detection_range;
        let reach = range + 2.0 * m.scenario.target.speed * dt;
        let ugvs = &self.ugvs;
        let near = near_target(ugvs, p0, reach);
        let p1 = self.target.step(dt, &active_uavs, &m.target, |seg| {
            near.iter().any(|&i| ugvs[i].alive && rays_hit(ugvs[i].pos, range, seg))
        });
        if self.metrics.detection.is_none() {
            let fw = m.scenario.uav.footprint_width;
            if let Some(agent) = detect(&self.ugvs, Some(&near), &self.uavs, p0, Some(p1), active, range, fw) {
                self.metrics.detection = Some(Detection {
                    agent,
                    time_s: t,
                    tick: self.tick,
                    position: p0,
                    column: m.partition.column_of(p0),
                });
            }
        }
        if matches!(g.phase, Phase::Sweep(_)) {
            for v in &self.uavs {
                self.coverage.mark(v.pos, m.scenario.uav.footprint_width);
            }
        }

        // Integration: explicit Euler for xdot = u, semi-implicit Euler for yddot = w.
        for (v, u) in self.ugvs.iter_mut().zip(&c.ugv) {
            if v.alive {
                v.vel = *u;
                v.pos += *u * dt;
            }
        }
        if active {
            for (v, w) in self.uavs.iter_mut().zip(&c.uav) {
                if v.alive {
                    v.vel += *w * dt;
                    v.pos += v.vel * dt;
                }
            }
        }
        self.metrics.after_step(&self.ugvs, &self.uavs, dt);
        self.tick += 1;
        self.last_phase = g.phase;
        self.metrics.ticks = self.tick;
        let done = g.phase == Phase::Done
            || (m.scenario.run.stop_on_detection && self.metrics.detection.is_some())
            || self.time() >= m.scenario.run.max_time - 0.5 * dt;
        if done {
            self.metrics.coverage = self.coverage.fractions();
        }
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::init::initial_state;
    use cordon_core::scenario::parse;

    const PAPER: &str =
        "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 39\n[uav]\ncount = 3\n";

    fn world() -> (Model, World) {
        let s = parse(PAPER, "p.toml", "p", &["run.seed=5".into()]).unwrap();
        let m = Model::new(&s).unwrap();
        let init = initial_state(&s).unwrap();
        let w = World::new(&m, &init);
        (m, w)
    }

    #[test]
    fn a_lost_ugv_stops_and_its_point_is_resolved_by_the_next_goals() {
        let (m, mut w) = world();
        let mut goals = w.goals().clone();
        let p0 = m.partition.guard_points[0];
        goals.generation = 1;
        goals.points[4] = p0;
        w.set_goals(&goals);
        assert!(w.metrics.assignment_total_m.is_some());
        w.mark_lost(AgentId::ugv(4), "process 123 died");
        assert!(!w.alive(AgentId::ugv(4)));
        assert_eq!(w.frame().ugvs[4].vel, V2::zeros());
        assert_eq!(w.fence_gaps().len(), m.partition.guard_points.len(), "no live UGV holds a point yet");
        // marking again changes nothing; an unknown agent is ignored
        w.mark_lost(AgentId::ugv(4), "again");
        w.mark_lost(AgentId::uav(99), "nobody");
        assert_eq!(w.metrics.faults.len(), 1);
        assert_eq!(w.metrics.faults[0].who, "ugv 4");
        // the coordinator's answer: ugv 38 (a spare) takes point 0
        let mut next = goals.clone();
        next.generation = 2;
        next.points[4] = w.frame().ugvs[4].pos;
        next.points[38] = p0;
        w.set_goals(&next);
        let f = &w.metrics.faults[0];
        assert!(f.action.contains("reassigned to ugv 38"), "{}", f.action);
        assert_eq!(w.goals().generation, 2);
    }

    #[test]
    fn a_lost_ugv_without_a_spare_is_reported_as_a_gap() {
        let (m, mut w) = world();
        let mut goals = w.goals().clone();
        goals.generation = 1;
        goals.points[4] = m.partition.guard_points[0];
        w.set_goals(&goals);
        w.mark_lost(AgentId::ugv(4), "hung");
        let mut next = goals.clone();
        next.generation = 2;
        w.set_goals(&next);
        assert!(w.metrics.faults[0].action.contains("fence gap"), "{}", w.metrics.faults[0].action);
    }

    /// The target's candidates from [`near_target`], from the spatial index (what the
    /// world used before) and every UGV give the same detections, target steps included:
    /// random fences, UGVs exactly on the index's cell edges and exactly `reach` away.
    #[test]
    fn near_target_sees_what_every_ugv_and_the_index_see() {
        use cordon_core::geometry::Segment;
        use cordon_core::index::Grid;
        use cordon_core::rng::{Rng, Stream};
        let (range, reach) = (300.0, 300.5);
        let mut rng = Rng::new(11, Stream::Target, 0);
        let mut checked = 0;
        for round in 0..200 {
            let p0 = V2::new(rng.range(-400.0, 400.0), rng.range(-400.0, 400.0));
            let mut ugvs: Vec<Vehicle> = (0..60)
                .map(|i| Vehicle {
                    pos: V2::new(rng.range(-900.0, 900.0), rng.range(-900.0, 900.0)),
                    vel: V2::zeros(),
                    alive: i % 9 != 4,
                })
                .collect();
            // exactly reach away on both axes, on the index's cell edges (multiples of reach
            // from the smallest coordinates), exactly on the motion's line
            for (dx, dy) in [(reach, 0.0), (0.0, -reach), (-reach, reach), (range, 0.0), (0.0, 0.0)] {
                ugvs.push(Vehicle { pos: p0 + V2::new(dx, dy), vel: V2::zeros(), alive: true });
            }
            let heading = rng.range(0.0, std::f64::consts::TAU);
            let p1 = p0 + V2::new(heading.cos(), heading.sin()) * (0.25 * (round % 3) as f64);
            let pos: Vec<V2> = ugvs.iter().map(|v| v.pos).collect();
            let grid = Grid::build(&pos, |i| ugvs[i].alive, reach);
            let mut indexed = Vec::new();
            grid.near(p0, reach, &mut indexed);
            let scanned = near_target(&ugvs, p0, reach);
            let every: Vec<usize> = (0..ugvs.len()).collect();
            let seg = Segment::new(p0, p1);
            let seen = |ids: &[usize]| ids.iter().any(|&i| ugvs[i].alive && rays_hit(ugvs[i].pos, range, &seg));
            assert_eq!(seen(&scanned), seen(&every));
            assert_eq!(seen(&indexed), seen(&every));
            let d = |ids: Option<&[usize]>| detect(&ugvs, ids, &[], p0, Some(p1), false, range, 10.0);
            assert_eq!(d(Some(&scanned)), d(None));
            assert_eq!(d(Some(&indexed)), d(None));
            checked += usize::from(d(None).is_some());
        }
        assert!(checked > 20, "too few detections exercised: {checked}");
    }

    #[test]
    fn controls_are_checked_against_the_limits() {
        let (_, w) = world();
        assert!(w.check_control(Kind::Ugv, [3.0, 4.0]).is_ok());
        assert!(w.check_control(Kind::Ugv, [f64::NAN, 0.0]).is_err());
        assert!(w.check_control(Kind::Ugv, [100.0, 0.0]).is_err());
        assert!(w.check_control(Kind::Uav, [1e7, 0.0]).is_err());
    }
}
