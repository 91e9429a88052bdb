//! # cordon-coordinator
//!
//! The coordinator's per-tick step (DESIGN 3): the central guard-point assignment once,
//! then each tick the global UGV terms (gamma, B, phi_g), the UAV formation terms
//! (gamma_a, B_a), and the phase / column switching. Plain functions over plain data:
//! the `cordon-coordinator` process ([`node`]) and the in-process runner both call
//! exactly these.

pub mod node;

use cordon_core::assignment::{self, AssignError, Assignment, Solver};
use cordon_core::frame::{Frame, Globals, Goals};
use cordon_core::grid;
use cordon_core::model::Model;
use cordon_core::navigation::{phi, ugv_gamma, NavTerms};
use cordon_core::par::{Par, Serial};
use cordon_core::scenario::AssignmentKind;
use cordon_core::switching::Phase;
use cordon_core::V2;

/// Coordinator state.
#[derive(Debug, Clone)]
pub struct Coordinator {
    model: Model,
    goals: Goals,
    assignment: Option<Assignment>,
    /// The Hungarian's solver state (duals included) on the frame-0 positions: a loss is
    /// repaired from it with one augmenting path.
    solver: Option<Solver>,
    /// `holder[p]`: the UGV holding guard point p, None for a fence gap.
    holder: Vec<Option<usize>>,
    /// UGVs seen lost (alive = false in a frame).
    lost: Vec<bool>,
    phase: Phase,
}

impl Coordinator {
    pub fn new(model: &Model) -> Self {
        Coordinator {
            model: model.clone(),
            goals: Goals { generation: 0, points: Vec::new() },
            assignment: None,
            solver: None,
            holder: Vec::new(),
            lost: vec![false; model.n_ugv()],
            phase: Phase::Assign,
        }
    }

    /// Assign guard points from the initial frame (paper III-B): rows are guard points,
    /// columns UGVs; a spare's goal is its own initial position (DESIGN 2.5).
    pub fn assign(&mut self, frame0: &Frame) -> Result<&Goals, AssignError> {
        let ugv: Vec<V2> = frame0.ugvs.iter().map(|v| v.pos).collect();
        let points = &self.model.partition.guard_points;
        let a = match self.model.scenario.ugv.assignment {
            // costs from the coordinates: no n x n matrix (core/src/assignment/)
            AssignmentKind::Hungarian => {
                let solver = Solver::new(points, &ugv)?;
                let a = solver.assignment().ok_or(AssignError::NotAMatching { detail: "a point is unheld".into() })?;
                self.solver = Some(solver);
                a
            }
            AssignmentKind::Bottleneck => assignment::bottleneck_points(points, &ugv)?,
            AssignmentKind::Greedy => assignment::greedy(&assignment::distance_matrix(points, &ugv))?,
            // The same rounds the UGV agents run over shared memory (bus/src/auction/),
            // here all in one process: identical goals in both modes.
            AssignmentKind::Auction => cordon_core::auction::auction(&assignment::distance_matrix(points, &ugv))?,
        };
        Ok(self.install(ugv, a))
    }

    /// Take an assignment computed elsewhere — the UGV agents' auction
    /// (`ugv.assignment = "auction"`, multi-process): `vehicle_of_point[p]` is the UGV
    /// holding guard point p. Checked to be a matching, then installed exactly as
    /// [`Coordinator::assign`] installs its own (same goals, same generation).
    pub fn adopt(&mut self, frame0: &Frame, vehicle_of_point: Vec<usize>) -> Result<&Goals, AssignError> {
        let ugv: Vec<V2> = frame0.ugvs.iter().map(|v| v.pos).collect();
        let cost = assignment::distance_matrix(&self.model.partition.guard_points, &ugv);
        let a = assignment::evaluate(&cost, vehicle_of_point)?;
        Ok(self.install(ugv, a))
    }

    /// Goals of assignment `a` from initial UGV positions `ugv` (spares keep theirs).
    fn install(&mut self, ugv: Vec<V2>, a: Assignment) -> &Goals {
        let points = &self.model.partition.guard_points;
        let mut goals = ugv;
        for (p, &v) in a.vehicle_of_point.iter().enumerate() {
            goals[v] = points[p];
        }
        self.holder = a.vehicle_of_point.iter().map(|&v| Some(v)).collect();
        self.goals = Goals { generation: self.goals.generation + 1, points: goals };
        self.assignment = Some(a);
        &self.goals
    }

    /// UGVs were lost (their frame entries say not alive): with the Hungarian, each loss
    /// is repaired on the kept duals (one augmenting path: the optimal assignment of
    /// the frame-0 problem without the lost UGV, so a spare or a chain ending at one
    /// takes the orphaned point); with the other assignments the Hungarian re-runs over
    /// the live UGVs from where they are now. Without enough UGVs the others keep their
    /// points and the orphan is a fence gap (no go while a gap is open). The lost UGVs'
    /// goals are where they stopped. Bumps the goal generation.
    fn reassign(&mut self, frame: &Frame, newly_lost: &[usize]) {
        let points = &self.model.partition.guard_points;
        let mut goals = self.goals.points.clone();
        for &i in newly_lost {
            goals[i] = frame.ugvs[i].pos;
        }
        if let Some(solver) = self.solver.as_mut() {
            for &i in newly_lost {
                match solver.remove_vehicle(i) {
                    Ok(repair) => {
                        for (p, v) in repair.moved {
                            goals[v] = points[p];
                            self.holder[p] = Some(v);
                        }
                    }
                    Err(AssignError::NoSpareVehicle { point }) => self.holder[point] = None,
                    // an unknown or already removed vehicle: nothing to repair
                    Err(_) => {}
                }
            }
        } else {
            let alive: Vec<usize> = (0..frame.ugvs.len()).filter(|&i| frame.ugvs[i].alive).collect();
            if alive.len() >= points.len() {
                let pos: Vec<V2> = alive.iter().map(|&i| frame.ugvs[i].pos).collect();
                // from the current positions: UGVs already on their point cost 0
                if let Ok(a) = assignment::assign_points(points, &pos) {
                    for &i in &alive {
                        goals[i] = frame.ugvs[i].pos;
                    }
                    self.holder = a.vehicle_of_point.iter().map(|&k| Some(alive[k])).collect();
                    for (p, h) in self.holder.iter().enumerate() {
                        if let Some(i) = h {
                            goals[*i] = points[p];
                        }
                    }
                }
            } else {
                for h in self.holder.iter_mut() {
                    if h.is_some_and(|i| !frame.ugvs[i].alive) {
                        *h = None;
                    }
                }
            }
        }
        self.goals = Goals { generation: self.goals.generation + 1, points: goals };
    }

    /// Every guard point is held by a UGV that is alive.
    pub fn fence_complete(&self) -> bool {
        self.holder.iter().all(|h| h.is_some_and(|i| !self.lost[i]))
    }

    pub fn goals(&self) -> &Goals {
        &self.goals
    }

    pub fn assignment(&self) -> Option<&Assignment> {
        self.assignment.as_ref()
    }

    /// The globals of tick `frame.tick`, and the phase decided on this frame.
    pub fn step(&mut self, frame: &Frame) -> Globals {
        self.step_on(frame, &Serial)
    }

    /// [`Coordinator::step`] with the neighbour search on `par` (the same bits).
    pub fn step_on(&mut self, frame: &Frame, par: &dyn Par) -> Globals {
        let newly_lost: Vec<usize> = (0..frame.ugvs.len())
            .filter(|&i| !frame.ugvs[i].alive && !self.lost.get(i).copied().unwrap_or(true))
            .collect();
        if !newly_lost.is_empty() {
            for &i in &newly_lost {
                self.lost[i] = true;
            }
            // decentralised: nothing of the coordinator's reaches an agent after the
            // assignment, so a lost UGV's point stays a gap (its neighbours see it lost)
            if !self.model.scenario.run.decentralised {
                self.reassign(frame, &newly_lost);
            }
        }
        let fence_complete = self.fence_complete();
        let m = &self.model;
        let ugv_pos: Vec<V2> = frame.ugvs.iter().map(|v| v.pos).collect();
        let alive: Vec<bool> = frame.ugvs.iter().map(|v| v.alive).collect();
        // Lost vehicles are still physical obstacles: B runs over every UGV; gamma over
        // the live ones. Pairs through the spatial index (bit-identical to all pairs).
        let all = vec![true; ugv_pos.len()];
        let (shell, lu) = (&m.ugv_nav.shell, m.ugv_nav.length_unit);
        let lists = grid::neighbour_lists_on(&ugv_pos, &all, shell, lu, par);
        let gamma = ugv_gamma(&ugv_pos, &self.goals.points, &alive, lu);
        let (log_beta, _) = grid::log_beta(&ugv_pos, &all, &lists, shell, lu);
        let t = NavTerms { gamma, log_beta, breaches: 0 };
        let phi_g = phi(t.gamma, t.log_beta, m.ugv_nav.k);
        let uav_pos: Vec<V2> = frame.uavs.iter().map(|v| v.pos).collect();
        let ualive = vec![true; uav_pos.len()];
        let lu = m.uav.nav.length_unit;
        let gamma_a = m.formation.gamma(&uav_pos, lu, None);
        let (log_beta_a, _) = grid::global_log_beta(&uav_pos, &ualive, &m.uav.nav.shell, lu);
        let live: Vec<V2> = frame.uavs.iter().filter(|v| v.alive).map(|v| v.pos).collect();
        self.phase = m.switching.next(self.phase, phi_g, fence_complete, &live);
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

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::init::initial_state;
    use cordon_core::scenario::parse;

    const PAPER: &str =
        "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 38\n[uav]\ncount = 3\n";

    fn setup(ugvs: u32) -> (Model, Frame, Coordinator) {
        let s = parse(PAPER, "p.toml", "p", &[format!("ugv.count={ugvs}"), "run.seed=3".into()]).unwrap();
        let m = Model::new(&s).unwrap();
        let init = initial_state(&s).unwrap();
        let v = |p: V2| cordon_core::frame::Vehicle { pos: p, vel: V2::zeros(), alive: true };
        let f = Frame {
            tick: 0,
            t: 0.0,
            phase: Phase::Assign,
            ugvs: init.ugv_pos.iter().map(|&p| v(p)).collect(),
            uavs: init.uav_pos.iter().map(|&p| v(p)).collect(),
        };
        let mut c = Coordinator::new(&m);
        c.assign(&f).unwrap();
        (m, f, c)
    }

    /// The UGV that holds guard point 0, and the frame one tick later with it lost.
    fn lose_holder(c: &Coordinator, f: &Frame, m: &Model) -> (usize, Frame) {
        let p0 = m.partition.guard_points[0];
        let victim = c.goals().points.iter().position(|g| *g == p0).unwrap();
        let mut g = f.clone();
        g.tick = 1;
        g.ugvs[victim].alive = false;
        (victim, g)
    }

    #[test]
    fn a_spare_takes_the_orphaned_guard_point() {
        let (m, f, mut c) = setup(40);
        assert!(c.fence_complete());
        c.step(&f);
        let (victim, g) = lose_holder(&c, &f, &m);
        let generation = c.goals().generation;
        c.step(&g);
        assert_eq!(c.goals().generation, generation + 1);
        assert!(c.fence_complete(), "a spare holds every point again");
        let goals = &c.goals().points;
        assert_eq!(goals[victim], g.ugvs[victim].pos, "the lost UGV's goal is where it stopped");
        let p0 = m.partition.guard_points[0];
        let holder = goals.iter().enumerate().find(|(i, p)| **p == p0 && g.ugvs[*i].alive).map(|(i, _)| i);
        assert!(holder.is_some_and(|h| h != victim), "point 0 held by a live UGV: {holder:?}");
        // every guard point has exactly one live holder
        for p in &m.partition.guard_points {
            assert_eq!(goals.iter().enumerate().filter(|(i, q)| *q == p && g.ugvs[*i].alive).count(), 1);
        }
    }

    #[test]
    fn without_a_spare_the_orphan_is_a_fence_gap() {
        let (m, f, mut c) = setup(38);
        c.step(&f);
        let (_, g) = lose_holder(&c, &f, &m);
        let generation = c.goals().generation;
        let globals = c.step(&g);
        assert_eq!(c.goals().generation, generation + 1);
        assert!(!c.fence_complete());
        assert_eq!(globals.goal_generation, generation + 1);
        // the go never comes with a gap, however small phi_g gets
        assert_ne!(globals.phase, Phase::Transit(1));
    }
}
