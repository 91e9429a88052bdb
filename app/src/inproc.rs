//! The in-process runner: world, coordinator and every agent in one process, called in
//! exactly the order of the multi-process lockstep protocol (DESIGN 3), so a
//! multi-process run of the same scenario and seed reproduces it bit for bit:
//!
//! ```text
//! tick t: frame(t) = world.frame() -> globals(t) = coordinator.step(frame(t))
//!         -> control_i(t) = agent_i.step(what i sees of frame(t), globals(t)) -> world.step(globals(t), controls(t))
//! ```
//!
//! A UGV agent is given the UGVs within its radius of frame(t), all agents' lists built
//! at once a tick (`cordon_core::grid::within`, O(N)): a subset of the cells around it
//! that an agent process reads from the frame the world publishes in index order
//! (`cordon_core::index`), and the same bits (the far ones weigh nothing). A UAV agent
//! is given every UAV.
//!
//! The runner keeps freed memory in glibc's heap for the whole process
//! ([`crate::malloc::retain_freed_memory`]): a tick's large blocks are reused, not
//! faulted in again.
//!
//! With [`Options::threads`] > 1 the coordinator's step runs beside the agents' lists,
//! and the agents' steps of a tick run on a thread pool. Each
//! agent's step reads only frame(t), globals(t) and its own state, so the controls, and
//! everything after them, are the same bits on any number of threads.

use std::sync::Arc;

use cordon_agent::laws::Registry;
use cordon_agent::{Agent, Observation};
use cordon_coordinator::Coordinator;
use cordon_core::frame::{AgentId, Answer, Frame, Globals, Goals, Msg, Vehicle};
use cordon_core::grid::{within_on, NeighbourLists};
use cordon_core::index::{ugv_index, Grid};
use cordon_core::init::initial_state;
use cordon_core::model::Model;
use cordon_core::par::{Par, Serial};
use cordon_core::V2;
use rayon::prelude::*;

use crate::error::RunError;
use cordon_record::output::{Recorder, TickView};
use cordon_world::{Controls, World};

/// How the in-process runner runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Threads for the agents' steps and the neighbour search (the coordinator's and the
    /// agents' lists); 1: all on the calling thread (what `cordon sweep` uses, one
    /// mission per core).
    pub threads: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { threads: 1 }
    }
}

/// Fly one whole mission in this process on the calling thread; see [`run_with`].
pub fn run(
    model: &Model,
    recorders: &mut [&mut dyn Recorder],
    on_tick: impl FnMut(&mut World) -> bool,
) -> Result<World, RunError> {
    run_with(model, &Options::default(), recorders, on_tick)
}

/// Fly one whole mission in this process; every tick goes to each recorder.
/// `on_tick(world)` runs after every tick (progress, fault injection in tests); it
/// returns false to stop the run early (an interrupted run).
/// Returns the final world (its `metrics` hold the summary's numbers).
pub fn run_with(
    model: &Model,
    opts: &Options,
    recorders: &mut [&mut dyn Recorder],
    on_tick: impl FnMut(&mut World) -> bool,
) -> Result<World, RunError> {
    run_hooked(model, opts, recorders, |_, _, _| Ok(true), on_tick)
}

/// What is applied to the world before its step of tick t, from outside the scenario
/// (a re-simulation injects a recorded run's events here, `crate::replay`): it may mark
/// vehicles lost and change the controls; it returns false to end the run before tick t
/// is stepped or recorded.
pub trait BeforeStep: FnMut(u64, &mut World, &mut Controls) -> Result<bool, RunError> {}
impl<F: FnMut(u64, &mut World, &mut Controls) -> Result<bool, RunError>> BeforeStep for F {}

/// [`run_with`] with `before_step(t, world, controls)` called before every
/// `World::step` (after every agent's control of tick t).
pub fn run_hooked(
    model: &Model,
    opts: &Options,
    recorders: &mut [&mut dyn Recorder],
    before_step: impl BeforeStep,
    on_tick: impl FnMut(&mut World) -> bool,
) -> Result<World, RunError> {
    run_laws(model, opts, &Registry::builtin(), recorders, before_step, on_tick)
}

/// [`run_hooked`] with the laws of `laws` (a registry with laws of its own, README
/// "Write your own controller") in place of the built-in ones.
pub fn run_laws(
    model: &Model,
    opts: &Options,
    laws: &Registry,
    recorders: &mut [&mut dyn Recorder],
    before_step: impl BeforeStep,
    on_tick: impl FnMut(&mut World) -> bool,
) -> Result<World, RunError> {
    if opts.threads <= 1 {
        return mission(model, laws, recorders, before_step, on_tick, None);
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build().map_err(RunError::threads)?;
    mission(model, laws, recorders, before_step, on_tick, Some(&pool))
}

/// The runner's pool as the core's executor: pieces as rayon tasks.
struct Pool<'a>(&'a rayon::ThreadPool);

impl Par for Pool<'_> {
    fn run(&self, n: usize, job: &(dyn Fn(usize) + Sync)) {
        self.0.install(|| (0..n).into_par_iter().for_each(job));
    }

    fn pieces(&self) -> usize {
        // a few per thread, so that one slow piece does not hold the others up
        4 * self.0.current_num_threads()
    }
}

/// What every UGV agent of a tick reads.
struct TickCtx<'a> {
    frame: &'a Frame,
    globals: &'a Globals,
    goals: &'a Goals,
    /// The index of the frame's UGVs, built only when there are no `lists`.
    grid: Option<&'a Grid>,
    /// Every UGV's neighbours within the agents' common radius, built once a tick
    /// (`cordon_core::grid::within`, O(N)); None when the law has no radius.
    lists: Option<&'a NeighbourLists>,
    /// The messages relayed with this frame, fleet order (UGVs first); None: the run
    /// relays none.
    msgs: Option<&'a [Option<Msg>]>,
}

/// One thread's buffers for building observations.
#[derive(Default)]
struct Scratch {
    near: Vec<usize>,
    around: Vec<(usize, Vehicle)>,
}

fn ugv_control(a: &mut Agent, i: usize, ctx: &TickCtx, s: &mut Scratch) -> (V2, Answer) {
    let frame = ctx.frame;
    let me = frame.ugvs[i];
    s.around.clear();
    match ctx.lists {
        // the vehicles within the radius: a subset of what Grid::near gives (and what an
        // agent process reads from the frame), the same bits (agent/src/lib.rs tests)
        Some(l) => s.around.extend(l.of(i).iter().map(|&j| (j, frame.ugvs[j]))),
        None => match ctx.grid {
            Some(g) => {
                g.near(me.pos, a.radius().unwrap_or(f64::INFINITY), &mut s.near);
                s.around.extend(s.near.iter().map(|&j| (j, frame.ugvs[j])));
            }
            None => s.around.extend(frame.ugvs.iter().copied().enumerate()),
        },
    }
    let lookup = |j: usize| ctx.msgs.and_then(|m| m.get(j).copied().flatten());
    let obs = Observation {
        tick: frame.tick,
        frame_phase: frame.phase,
        me,
        around: &s.around,
        msgs: ctx.msgs.map(|_| &lookup as &dyn Fn(usize) -> Option<Msg>),
        goal_generation: ctx.goals.generation,
    };
    a.step(&obs, a.needs_globals().then_some(ctx.globals), &ctx.goals.points)
}

fn mission(
    model: &Model,
    laws: &Registry,
    recorders: &mut [&mut dyn Recorder],
    mut before_step: impl BeforeStep,
    mut on_tick: impl FnMut(&mut World) -> bool,
    pool: Option<&rayon::ThreadPool>,
) -> Result<World, RunError> {
    crate::malloc::retain_freed_memory();
    let init = initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let mut coordinator = Coordinator::new(model);
    let shared = Arc::new(model.clone());
    let agent = |id| Agent::with_laws(&shared, id, laws);
    let mut ugvs: Vec<Agent> = (0..model.n_ugv()).map(|i| agent(AgentId::ugv(i))).collect::<Result<_, _>>()?;
    let mut uavs: Vec<Agent> = (0..model.n_uav()).map(|i| agent(AgentId::uav(i))).collect::<Result<_, _>>()?;
    let goals = coordinator.assign(&world.frame())?.clone();
    world.set_goals(&goals);
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    let mut around: Vec<(usize, Vehicle)> = Vec::new();
    loop {
        let frame = world.frame();
        let radius = ugvs.first().and_then(Agent::radius).filter(|r| r.is_finite() && *r > 0.0);
        let lists_of = |frame: &Frame, par: &dyn Par| {
            radius.map(|r| {
                let pos: Vec<V2> = frame.ugvs.iter().map(|v| v.pos).collect();
                within_on(&pos, r, par)
            })
        };
        // The coordinator's step and the agents' lists read only frame(t): on a pool they
        // run side by side, each searching its cells in pieces (the largest parts of a
        // tick after the agents', docs/benchmarks.md 3).
        let (globals, lists) = match pool {
            Some(p) => {
                let par = Pool(p);
                p.install(|| rayon::join(|| coordinator.step_on(&frame, &par), || lists_of(&frame, &par)))
            }
            None => (coordinator.step(&frame), lists_of(&frame, &Serial)),
        };
        if coordinator.goals().generation != world.goals().generation {
            world.set_goals(coordinator.goals());
        }
        let goals = world.goals().clone();
        // the index only where no lists were built (an O(N log N) sort a tick saved)
        let grid = lists.is_none().then(|| ugv_index(model, &frame));
        let relayed = model.messages().then(|| world.messages().to_vec());
        let ctx = TickCtx {
            frame: &frame,
            globals: &globals,
            goals: &goals,
            grid: grid.as_ref(),
            lists: lists.as_ref(),
            msgs: relayed.as_deref(),
        };
        let n_ugv = model.n_ugv();
        let (ugv_answers, uav_answers) = controls.answers.split_at_mut(n_ugv);
        match pool {
            Some(p) => p.install(|| {
                ugvs.par_iter_mut()
                    .zip(controls.ugv.par_iter_mut())
                    .zip(ugv_answers.par_iter_mut())
                    .enumerate()
                    .for_each_init(Scratch::default, |s, (i, ((a, u), ans))| (*u, *ans) = ugv_control(a, i, &ctx, s))
            }),
            None => {
                let mut scratch = Scratch::default();
                for (i, ((a, u), ans)) in
                    ugvs.iter_mut().zip(controls.ugv.iter_mut()).zip(ugv_answers.iter_mut()).enumerate()
                {
                    (*u, *ans) = ugv_control(a, i, &ctx, &mut scratch);
                }
            }
        }
        around.clear();
        around.extend(frame.uavs.iter().copied().enumerate());
        let uav_msgs = relayed.as_deref().map(|m| &m[n_ugv..]);
        let lookup = |j: usize| uav_msgs.and_then(|m| m.get(j).copied().flatten());
        for (i, a) in uavs.iter_mut().enumerate() {
            let obs = Observation {
                tick: frame.tick,
                frame_phase: frame.phase,
                me: frame.uavs[i],
                around: &around,
                msgs: uav_msgs.map(|_| &lookup as &dyn Fn(usize) -> Option<Msg>),
                goal_generation: 0,
            };
            (controls.uav[i], uav_answers[i]) = a.step(&obs, a.needs_globals().then_some(&globals), &[]);
        }
        if !before_step(frame.tick, &mut world, &mut controls)? {
            return Ok(world);
        }
        let target = world.target_pos();
        let done = world.step(&globals, &controls);
        let applied = world.applied().copied().unwrap_or(globals);
        let view = TickView {
            frame: &frame,
            globals: &applied,
            goals: world.goals(),
            min_sep_m: world.metrics.current_min_sep_m,
            target,
        };
        for r in recorders.iter_mut() {
            r.record(&view)?;
        }
        if !on_tick(&mut world) || done {
            return Ok(world);
        }
    }
}
