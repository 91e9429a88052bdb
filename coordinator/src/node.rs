//! The `cordon-coordinator` process: the assignment once, then globals(t) for every
//! frame(t), over the bus.
//!
//! ```text
//! ports (+ the auction observer in auction mode) -> announce ready
//! loop { wait frame(t) (a dead or silent world ends it) -> stop? exit
//!        [tick 0: announce "assigning", assign (or relay the UGV agents' auction)]
//!        Coordinator::step -> [new goals: publish them] -> publish globals(t) }
//! ```
//! The step is [`crate::Coordinator::step`], the very function the in-process runner calls.

use cordon_bus::auction::{observer_port, relay, AuctionError};
use cordon_bus::process::{wait_for_world, PeerError};
use cordon_bus::{BusError, BusSpec, CoordinatorPort, Deadlines, FrameMsg};
use cordon_core::assignment::AssignError;
use cordon_core::model::Model;

use crate::Coordinator;

/// Why the coordinator stopped before the stop frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NodeError {
    #[error("coordinator: {0}")]
    Bus(#[from] BusError),
    #[error("coordinator: {0}")]
    World(#[from] PeerError),
    #[error("coordinator: the assignment: {0}")]
    Assignment(#[from] AssignError),
    #[error("coordinator: the UGV agents' auction: {0}")]
    Auction(#[from] AuctionError),
}

/// Runs until the world's stop frame. `world_pid`: exit as soon as the world is gone.
pub fn run(model: &Model, spec: &BusSpec, world_pid: Option<u32>) -> Result<(), NodeError> {
    let d = Deadlines::default();
    let mut port = CoordinatorPort::new(spec)?;
    // the auction observer exists before we are ready
    let mut auction = observer_port(model, spec)?;
    port.announce_ready()?;
    let mut c = Coordinator::new(model);
    let mut last: Option<u64> = None;
    loop {
        let frame = match wait_for_world(|dl| port.wait_frame(last, dl), world_pid, d.world_silence)? {
            Some(FrameMsg::Frame(f)) => f,
            Some(FrameMsg::Stop { .. }) | None => return Ok(()),
        };
        if last.is_none() {
            // tick 0 may take long: the world waits while we say so and live
            port.announce_assigning()?;
            match auction.as_mut() {
                // auction: relay what the UGV agents agreed on, assign nothing here
                Some(a) => {
                    let of_point = relay(a, model, world_pid)?;
                    c.adopt(&frame, of_point)?
                }
                None => c.assign(&frame)?,
            };
            port.announce_ready()?;
        }
        let before = c.goals().generation;
        let g = c.step(&frame);
        // New goals (the first assignment, or a reassignment after a loss) go out
        // before the globals that name their generation.
        if last.is_none() || c.goals().generation != before {
            port.publish_goals(c.goals())?;
        }
        port.publish_globals(&g)?;
        last = Some(frame.tick);
    }
}
