//! The coordinator's side of the lockstep.

use std::time::Instant;

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::error::BusError;
use crate::frame::{FrameReader, FrameView};
use crate::futex::TickPage;
use crate::lifecycle::Announcer;
use crate::limits::EVENT_GLOBALS;
use crate::names::{Role, Topic};
use crate::services::{self, GlobalsPublisher, GoalsPublisher};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wait::bounded;
use crate::wire::{Globals, GoalsHeader, KIND_COORDINATOR, STATE_READY};

/// One per port, created once and never moved in a hot path: its size does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Wake {
    Events { frames: Listener<ipc::Service>, globals: Notifier<ipc::Service>, world: Notifier<ipc::Service> },
    Futex(TickPage),
}

/// The coordinator's port: reads frames, publishes globals and goals.
#[derive(Debug)]
pub struct CoordinatorPort {
    spec: BusSpec,
    frames: FrameReader,
    globals: GlobalsPublisher,
    goals: GoalsPublisher,
    wake: Wake,
    announcer: Announcer,
    _node: Node<ipc::Service>,
}

impl CoordinatorPort {
    /// Creates the coordinator's node and ports.
    pub fn new(spec: &BusSpec) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Coordinator)?;
        let wake = match spec.strategy {
            WakeStrategy::Events => Wake::Events {
                frames: services::listener(&node, spec, Topic::FrameEvent)?,
                globals: services::notifier(&node, spec, Topic::GlobalsEvent, EVENT_GLOBALS)?,
                world: services::notifier(&node, spec, Topic::WorldEvent, EVENT_GLOBALS)?,
            },
            WakeStrategy::Futex => {
                let page = spec.open_tick_page()?;
                if page.n_cores() > 1 {
                    crate::pinning::pin_to(page.cpu_of(page.n_cores() - 1));
                }
                Wake::Futex(page)
            }
        };
        Ok(CoordinatorPort {
            frames: FrameReader::new(services::frame_subscriber(&node, spec)?),
            globals: services::globals_publisher(&node, spec)?,
            goals: services::goals_publisher(&node, spec)?,
            wake,
            announcer: Announcer::new(&node, spec, 0, KIND_COORDINATOR)?,
            spec: spec.clone(),
            _node: node,
        })
    }

    /// Announces the coordinator as ready. Call after every port exists.
    pub fn announce_ready(&mut self) -> Result<(), BusError> {
        self.announcer.announce(STATE_READY)
    }

    /// Waits for the newest frame with tick > `after_tick` (any frame if `None`),
    /// or the stop frame. [`BusError::Timeout`] after `deadline`.
    pub fn wait_frame(&mut self, after_tick: Option<u64>, deadline: Instant) -> Result<FrameView, BusError> {
        let (wake, frames, announcer, goals) = (&self.wake, &mut self.frames, &self.announcer, &self.goals);
        bounded(
            "frame",
            deadline,
            self.spec.slice,
            || match wake {
                Wake::Futex(page) => page.frame_seq(),
                Wake::Events { .. } => 0,
            },
            || frames.take_newer(after_tick),
            |seen, slice| {
                match wake {
                    Wake::Futex(page) => {
                        page.wait_frame(seen, slice);
                    }
                    Wake::Events { frames, .. } => {
                        frames.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("wait on frame.ev", e))?;
                    }
                }
                announcer.housekeep();
                let _ = goals.update_connections();
                Ok(())
            },
        )
    }

    /// Publishes globals(`g.tick`) and wakes the agents and the world.
    pub fn publish_globals(&mut self, g: &Globals) -> Result<(), BusError> {
        self.globals.send_copy(*g).map_err(|e| BusError::iox("send globals", e))?;
        match &self.wake {
            Wake::Futex(page) => {
                page.bump_globals();
                if page.needs_globals() {
                    page.mark_done(g.tick, None, 0);
                }
            }
            Wake::Events { globals, world, .. } => {
                globals.notify().map_err(|e| BusError::iox("notify globals", e))?;
                world.notify().map_err(|e| BusError::iox("notify world", e))?;
            }
        }
        // Delivers the goals history to agents that subscribed after publish_goals.
        let _ = self.goals.update_connections();
        Ok(())
    }

    /// Publishes a new goal set (one point per UGV). Agents pick it up with
    /// `latest_goals` / `wait_goals`; late subscribers get it from the history.
    pub fn publish_goals(&mut self, generation: u32, goals: &[[f64; 2]]) -> Result<(), BusError> {
        let max = self.spec.limits.goals.max_slice_len;
        if goals.len() > max {
            return Err(BusError::InvalidSize {
                what: "goals",
                detail: format!("{} points, the run supports {max}", goals.len()),
            });
        }
        let mut sample = self.goals.loan_slice_uninit(goals.len()).map_err(|e| BusError::iox("loan goals", e))?;
        *sample.user_header_mut() = GoalsHeader { generation, n: goals.len() as u32 };
        sample.write_from_slice(goals).send().map(|_| ()).map_err(|e| BusError::iox("send goals", e))
    }
}
