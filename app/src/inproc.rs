//! The in-process runner: world, coordinator and every agent in one process, called in
//! exactly the order of the multi-process lockstep protocol (DESIGN 3), so a
//! multi-process run of the same scenario and seed reproduces it bit for bit:
//!
//! ```text
//! tick t: frame(t) = world.frame() -> globals(t) = coordinator.step(frame(t))
//!         -> control_i(t) = agent_i.step(what i sees of frame(t), globals(t)) -> world.step(globals(t), controls(t))
//! ```
//!
//! A UGV agent is given the UGVs around it from the spatial index of frame(t) (cells of
//! side `ugv.sensing_zone`, `cordon_core::index::Grid`), the very index the world
//! process publishes with each frame; a UAV agent every UAV.

use cordon_agent::{Agent, Observation};
use cordon_coordinator::Coordinator;
use cordon_core::frame::AgentId;
use cordon_core::frame::Vehicle;
use cordon_core::index::ugv_index;
use cordon_core::init::initial_state;
use cordon_core::model::Model;

use crate::error::RunError;
use cordon_record::output::{Recorder, TickView};
use cordon_world::{Controls, World};

/// Fly one whole mission in this process; every tick goes to each recorder.
/// `on_tick(world)` runs after every tick (progress, fault injection in tests); it
/// returns false to stop the run early (an interrupted run).
/// Returns the final world (its `metrics` hold the summary's numbers).
pub fn run(
    model: &Model,
    recorders: &mut [&mut dyn Recorder],
    mut on_tick: impl FnMut(&mut World) -> bool,
) -> Result<World, RunError> {
    let init = initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let mut coordinator = Coordinator::new(model);
    let mut ugvs: Vec<Agent> = (0..model.n_ugv()).map(|i| Agent::new(model, AgentId::ugv(i))).collect();
    let mut uavs: Vec<Agent> = (0..model.n_uav()).map(|i| Agent::new(model, AgentId::uav(i))).collect();
    let goals = coordinator.assign(&world.frame())?.clone();
    world.set_goals(&goals);
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    let mut near = Vec::new();
    let mut around: Vec<(usize, Vehicle)> = Vec::new();
    loop {
        let frame = world.frame();
        let globals = coordinator.step(&frame);
        if coordinator.goals().generation != world.goals().generation {
            world.set_goals(coordinator.goals());
        }
        let goals = world.goals().clone();
        let grid = ugv_index(model, &frame);
        for (i, a) in ugvs.iter_mut().enumerate() {
            let me = frame.ugvs[i];
            grid.near(me.pos, a.radius().unwrap_or(f64::INFINITY), &mut near);
            around.clear();
            around.extend(near.iter().map(|&j| (j, frame.ugvs[j])));
            let obs = Observation { tick: frame.tick, frame_phase: frame.phase, me, around: &around };
            controls.ugv[i] = a.step(&obs, a.needs_globals().then_some(&globals), goals.points[i]);
        }
        around.clear();
        around.extend(frame.uavs.iter().copied().enumerate());
        for (i, a) in uavs.iter_mut().enumerate() {
            let obs = Observation { tick: frame.tick, frame_phase: frame.phase, me: frame.uavs[i], around: &around };
            controls.uav[i] = a.step(&obs, a.needs_globals().then_some(&globals), cordon_core::V2::zeros());
        }
        let target = world.target_pos();
        let done = world.step(&globals, &controls);
        let view = TickView {
            frame: &frame,
            globals: &globals,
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
