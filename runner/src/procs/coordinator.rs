//! `cordon-coordinator`: assignment once, then globals(t) for every frame(t).

use super::{STARTUP, WORLD_SILENCE};
use crate::wire::{frame_from_wire, globals_to_wire};
use cordon_bus::{BusSpec, CoordinatorPort};
use cordon_coordinator::Coordinator;
use cordon_core::model::Model;

/// Runs until the world's stop frame. Err on a dead world or a broken frame.
pub fn run(model: &Model, spec: &BusSpec, world_pid: Option<u32>) -> Result<(), String> {
    let mut port = CoordinatorPort::new(spec).map_err(|e| format!("coordinator: {e}"))?;
    // auction assignment (procs/auction.rs): the port exists before we are ready
    let mut auction = super::auction::observer_port(model, spec).map_err(|e| format!("coordinator: {e}"))?;
    port.announce_ready().map_err(|e| e.to_string())?;
    let mut c = Coordinator::new(model);
    let mut last: Option<u64> = None;
    loop {
        let wait = if last.is_none() { STARTUP } else { WORLD_SILENCE };
        let view = match super::wait_frame(|d| port.wait_frame(last, d), world_pid, wait, "coordinator")? {
            Some(v) => v,
            None => return Ok(()),
        };
        if view.is_stop() {
            return Ok(());
        }
        let frame = frame_from_wire(&view)?;
        drop(view);
        if last.is_none() {
            match auction.as_mut() {
                // auction: relay what the UGV agents agreed on, assign nothing here
                Some(a) => c.adopt(&frame, super::auction::relay(a, model, world_pid)?)?,
                None => c.assign(&frame)?,
            };
        }
        let before = c.goals().generation;
        let g = c.step(&frame);
        // New goals (the first assignment, or a reassignment after a loss) go out
        // before the globals that name their generation.
        if last.is_none() || c.goals().generation != before {
            let goals = c.goals();
            let pts: Vec<[f64; 2]> = goals.points.iter().map(|p| [p.x, p.y]).collect();
            port.publish_goals(goals.generation, &pts).map_err(|e| e.to_string())?;
        }
        port.publish_globals(&globals_to_wire(&g)).map_err(|e| e.to_string())?;
        last = Some(frame.tick);
    }
}
