//! `cordon-agent --kind ugv|uav --id N`: one vehicle's control every tick.

use super::{STARTUP, WORLD_SILENCE};
use crate::wire::{frame_from_wire, globals_from_wire, goals_from_wire};
use cordon_agent::Agent;
use cordon_bus::{AgentPort, BusError, BusSpec, Control};
use cordon_core::frame::{Goals, Kind};
use cordon_core::model::Model;
use cordon_core::V2;
use std::time::Instant;

/// The bus id of a vehicle: UGVs first, then UAVs.
pub fn bus_id(model: &Model, kind: Kind, id: usize) -> u32 {
    match kind {
        Kind::Ugv => id as u32,
        Kind::Uav => (model.n_ugv() + id) as u32,
    }
}

/// Runs until the stop frame; Err when the world is gone or the data is broken.
pub fn run(model: &Model, spec: &BusSpec, kind: Kind, id: usize, world_pid: Option<u32>) -> Result<(), String> {
    let n = match kind {
        Kind::Ugv => model.n_ugv(),
        Kind::Uav => model.n_uav(),
    };
    if id >= n {
        return Err(format!("--id {id}: allowed 0..{} for --kind {}", n.saturating_sub(1), kind.name()));
    }
    let me = format!("agent {} {id}", kind.name());
    let bid = bus_id(model, kind, id);
    let mut port = AgentPort::new(spec, bid).map_err(|e| format!("{me}: {e}"))?;
    // auction assignment (procs/auction.rs): UGVs only; the port exists before we are ready
    let mut auction = super::auction::agent_port(model, spec, kind, bid).map_err(|e| format!("{me}: {e}"))?;
    port.announce_ready().map_err(|e| format!("{me}: {e}"))?;
    let mut agent = Agent::new(model, kind, id);
    let mut goals: Option<Goals> = None;
    let mut last: Option<u64> = None;
    loop {
        let wait = if last.is_none() { STARTUP } else { WORLD_SILENCE };
        let view = match super::wait_frame(|d| port.wait_frame(last, d), world_pid, wait, &me)? {
            Some(v) => v,
            None => return Ok(()),
        };
        if view.is_stop() {
            return Ok(());
        }
        let frame = frame_from_wire(&view)?;
        drop(view);
        let tick = frame.tick;
        // auction assignment: on frame 0 the UGVs agree on every goal before control 0
        if let Some(a) = auction.as_mut().filter(|_| goals.is_none()) {
            let g = super::auction::agree_on_goals(a, model, &frame, bid, world_pid);
            goals = Some(g.map_err(|e| format!("{me}: {e}"))?);
        }
        let globals = if agent.needs_globals() {
            match port.wait_globals(tick, Instant::now() + WORLD_SILENCE) {
                Ok(g) => Some(globals_from_wire(&g)?),
                Err(BusError::Stopped) => return Ok(()),
                Err(BusError::Superseded { .. }) => {
                    // fell behind: skip to the newest frame
                    last = Some(tick);
                    continue;
                }
                Err(e) => return Err(format!("{me}: globals of tick {tick}: {e}")),
            }
        } else {
            None
        };
        let goal = if kind == Kind::Ugv {
            // Central: the globals name the generation in force. Local: take whatever
            // newer goal set has arrived (a reassignment after a loss).
            let need = globals.map_or(1, |g| g.goal_generation.max(1));
            if globals.is_none() {
                if let Some(g) = port.latest_goals().map_err(|e| format!("{me}: goals: {e}"))? {
                    if goals.as_ref().is_none_or(|have| g.generation > have.generation) {
                        goals = Some(goals_from_wire(g));
                    }
                }
            }
            if goals.as_ref().is_none_or(|g| g.generation < need) {
                let g =
                    port.wait_goals(need, Instant::now() + WORLD_SILENCE).map_err(|e| format!("{me}: goals: {e}"))?;
                goals = Some(goals_from_wire(g));
            }
            goals
                .as_ref()
                .and_then(|g| g.points.get(id).copied())
                .ok_or_else(|| format!("{me}: no goal for id {id}"))?
        } else {
            V2::zeros()
        };
        let u = agent.step(&frame, globals.as_ref(), goal);
        port.publish_control(&Control { tick, id: bid, _pad: 0, value: [u.x, u.y] })
            .map_err(|e| format!("{me}: {e}"))?;
        last = Some(tick);
    }
}
