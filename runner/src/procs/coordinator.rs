//! `cordon-coordinator`: assignment once, then globals(t) for every frame(t).

use super::{STARTUP, WORLD_SILENCE};
use crate::wire::{frame_from_wire, globals_to_wire};
use cordon_bus::{BusError, BusSpec, CoordinatorPort};
use cordon_coordinator::Coordinator;
use cordon_core::model::Model;
use std::time::Instant;

/// Runs until the world's stop frame. Err on a dead world or a broken frame.
pub fn run(model: &Model, spec: &BusSpec) -> Result<(), String> {
    let mut port = CoordinatorPort::new(spec).map_err(|e| format!("coordinator: {e}"))?;
    port.announce_ready().map_err(|e| e.to_string())?;
    let mut c = Coordinator::new(model);
    let mut last: Option<u64> = None;
    loop {
        let wait = if last.is_none() { STARTUP } else { WORLD_SILENCE };
        let view = match port.wait_frame(last, Instant::now() + wait) {
            Ok(v) => v,
            Err(BusError::Stopped) => return Ok(()),
            Err(e) if e.is_timeout() => {
                return Err(format!("coordinator: no frame from the world for {} s: {e}", wait.as_secs()))
            }
            Err(e) => return Err(format!("coordinator: {e}")),
        };
        if view.is_stop() {
            return Ok(());
        }
        let frame = frame_from_wire(&view)?;
        drop(view);
        if last.is_none() {
            let goals = c.assign(&frame)?;
            let pts: Vec<[f64; 2]> = goals.points.iter().map(|p| [p.x, p.y]).collect();
            port.publish_goals(goals.generation, &pts).map_err(|e| e.to_string())?;
        }
        let g = c.step(&frame);
        port.publish_globals(&globals_to_wire(&g)).map_err(|e| e.to_string())?;
        last = Some(frame.tick);
    }
}
