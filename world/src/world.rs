//! World state and its tick.

use crate::metrics::{Detection, Metrics};
use cordon_core::coverage::Coverage;
use cordon_core::frame::{Frame, Globals, Goals, Kind, Vehicle};
use cordon_core::geometry::Segment;
use cordon_core::init::InitialState;
use cordon_core::model::Model;
use cordon_core::sensing::{footprint_contains, rays_hit};
use cordon_core::switching::Phase;
use cordon_core::target::Target;
use cordon_core::V2;

/// Every agent's control of one tick: UGV velocities [m/s], UAV accelerations [m/s^2].
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    pub ugv: Vec<V2>,
    pub uav: Vec<V2>,
}

impl Controls {
    pub fn zeros(n_ugv: usize, n_uav: usize) -> Self {
        Controls { ugv: vec![V2::zeros(); n_ugv], uav: vec![V2::zeros(); n_uav] }
    }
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
        self.goals = goals.clone();
    }

    pub fn goals(&self) -> &Goals {
        &self.goals
    }

    pub fn target_pos(&self) -> V2 {
        self.target.pos
    }

    /// Mark a vehicle lost: it stops and stays where it is.
    pub fn mark_lost(&mut self, kind: Kind, id: usize) {
        let v = match kind {
            Kind::Ugv => self.ugvs.get_mut(id),
            Kind::Uav => self.uavs.get_mut(id),
        };
        if let Some(v) = v {
            v.alive = false;
            v.vel = V2::zeros();
        }
    }

    /// Integrate tick t -> t+1 with the coordinator's globals(t) and the controls(t).
    /// Returns true when the mission is over (Done, detection with
    /// `stop_on_detection`, or `max_time`).
    pub fn step(&mut self, g: &Globals, c: &Controls) -> bool {
        let m = &self.model;
        let dt = m.dt();
        let t = self.time();
        let active = g.phase.uavs_active();
        self.metrics.observe(self.tick, t, g, &self.ugvs, m);

        // Target and sensors on the tick's positions.
        let p0 = self.target.pos;
        let active_uavs: Vec<V2> =
            if active { self.uavs.iter().filter(|v| v.alive).map(|v| v.pos).collect() } else { Vec::new() };
        let range = m.scenario.ugv.detection_range;
        let ugvs = &self.ugvs;
        let p1 = self
            .target
            .step(dt, &active_uavs, &m.target, |seg| ugvs.iter().any(|v| v.alive && rays_hit(v.pos, range, seg)));
        if self.metrics.detection.is_none() {
            let seg = Segment::new(p0, p1);
            let by_ugv = self.ugvs.iter().position(|v| v.alive && rays_hit(v.pos, range, &seg));
            let fw = m.scenario.uav.footprint_width;
            let by_uav =
                if active { self.uavs.iter().position(|v| v.alive && footprint_contains(v.pos, fw, p0)) } else { None };
            let hit = match (by_ugv, by_uav) {
                (Some(i), _) => Some((Kind::Ugv, i)),
                (None, Some(i)) => Some((Kind::Uav, i)),
                _ => None,
            };
            if let Some((by, agent)) = hit {
                self.metrics.detection = Some(Detection {
                    by,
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
