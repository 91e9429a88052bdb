//! The in-process runner: world, coordinator and every agent in one process, called in
//! exactly the order of the multi-process lockstep protocol (DESIGN 3), so a
//! multi-process run of the same scenario and seed reproduces it bit for bit:
//!
//! ```text
//! tick t: frame(t) = world.frame() -> globals(t) = coordinator.step(frame(t))
//!         -> control_i(t) = agent_i.step(frame(t), globals(t)) -> world.step(globals(t), controls(t))
//! ```

use cordon_agent::Agent;
use cordon_coordinator::Coordinator;
use cordon_core::frame::AgentId;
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
    loop {
        let frame = world.frame();
        let globals = coordinator.step(&frame);
        if coordinator.goals().generation != world.goals().generation {
            world.set_goals(coordinator.goals());
        }
        let goals = world.goals().clone();
        for (i, a) in ugvs.iter_mut().enumerate() {
            let g = a.needs_globals().then_some(&globals);
            controls.ugv[i] = a.step(&frame, g, goals.points[i]);
        }
        for (i, a) in uavs.iter_mut().enumerate() {
            let g = a.needs_globals().then_some(&globals);
            controls.uav[i] = a.step(&frame, g, cordon_core::V2::zeros());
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
