//! The coordinator's side of the lockstep.

use std::time::Instant;

use cordon_core::frame::{Globals, Goals};
use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::dropped::Dropped;
use crate::error::BusError;
use crate::frame::{FrameMsg, FrameReader};
use crate::futex::TickPage;
use crate::lifecycle::Announcer;
use crate::limits::EVENT_GLOBALS;
use crate::names::{Role, Topic};
use crate::roster::RosterReader;
use crate::services::{self, GlobalsPublisher, GoalsPublisher};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wait::bounded;
use crate::wire::{goals_to_wire, Globals as WireGlobals, KIND_COORDINATOR, STATE_ASSIGNING, STATE_READY};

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
    roster: RosterReader,
    globals: GlobalsPublisher,
    goals: GoalsPublisher,
    wake: Wake,
    announcer: Announcer,
    dropped: Dropped,
    node: Node<ipc::Service>,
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
        let globals = services::globals_publisher(&node, spec)?;
        let goals = services::goals_publisher(&node, spec)?;
        let mut announcer = Announcer::new(&node, spec, 0, KIND_COORDINATOR)?;
        announcer.register([globals.id().value(), goals.id().value()]);
        Ok(CoordinatorPort {
            frames: FrameReader::new(services::frame_subscriber(&node, spec)?),
            roster: RosterReader::default(),
            globals,
            goals,
            wake,
            announcer,
            dropped: Dropped::default(),
            spec: spec.clone(),
            node,
        })
    }

    /// Announces the coordinator as ready. Call after every port exists.
    pub fn announce_ready(&mut self) -> Result<(), BusError> {
        self.announcer.announce(STATE_READY)
    }

    /// Announces that the assignment is being computed (tick 0 may take long; the world
    /// waits as long as this process lives). The next globals end it.
    pub fn announce_assigning(&mut self) -> Result<(), BusError> {
        self.announcer.announce(STATE_ASSIGNING)
    }

    /// What this port dropped so far.
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// Waits for the newest frame with tick > `after_tick` (any frame if `None`),
    /// or the stop frame. [`BusError::Timeout`] after `deadline`.
    pub fn wait_frame(&mut self, after_tick: Option<u64>, deadline: Instant) -> Result<FrameMsg, BusError> {
        let CoordinatorPort { wake, frames, roster, announcer, goals, dropped, spec, node, .. } = self;
        let wake = &*wake;
        bounded(
            "frame",
            deadline,
            spec.slice,
            || match wake {
                Wake::Futex(page) => page.frame_seq(),
                Wake::Events { .. } => 0,
            },
            || {
                let world = roster.poll(node, spec)?.map(|r| r.frame);
                frames.drain(world, &spec.shape, dropped)?;
                Ok(frames.take_newer(after_tick, &spec.shape, dropped))
            },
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
        self.globals
            .send_copy(WireGlobals::of(g, self.dropped.total()))
            .map_err(|e| BusError::iox("send globals", e))?;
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
    pub fn publish_goals(&mut self, g: &Goals) -> Result<(), BusError> {
        let max = self.spec.limits.goals.max_slice_len;
        if g.points.len() > max {
            return Err(BusError::InvalidSize {
                what: "goals",
                detail: format!("{} points, the run supports {max}", g.points.len()),
            });
        }
        let (header, points) = goals_to_wire(g);
        let mut sample = self.goals.loan_slice_uninit(points.len()).map_err(|e| BusError::iox("loan goals", e))?;
        *sample.user_header_mut() = header;
        sample.write_from_slice(&points).send().map(|_| ()).map_err(|e| BusError::iox("send goals", e))
    }
}
