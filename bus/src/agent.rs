//! An agent's side of the lockstep.

use std::cell::Cell;
use std::time::Instant;

use cordon_core::frame::{AgentId, Control, Globals, Goals, Kind};
use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::frame::{FrameMsg, FrameReader, FrameView};
use crate::futex::TickPage;
use crate::goals::GoalsReader;
use crate::lifecycle::AgentAnnouncer;
use crate::limits::EVENT_CONTROL;
use crate::messages::MessagesReader;
use crate::names::{Role, Topic};
use crate::roster::RosterReader;
use crate::services::{self, ControlPublisher, GlobalsSubscriber};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wait::bounded;
use crate::wire::{Control as WireControl, STATE_READY};

/// One per port, created once and never moved in a hot path: its size does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Wake {
    Events {
        frames: Listener<ipc::Service>,
        globals: Listener<ipc::Service>,
        world: Notifier<ipc::Service>,
    },
    Futex {
        page: TickPage,
        /// Core slot when pinning (the page has more than one core).
        core: Option<u32>,
    },
}

impl Wake {
    /// Loads the word this agent will sleep on while waiting for `global`
    /// (frame_seq or globals_seq). A pinned agent that does not currently lead
    /// its core sleeps on the core's word instead; `on_core` remembers which.
    fn token(&self, id: u32, on_core: &Cell<bool>, global: impl Fn(&TickPage) -> u32) -> u32 {
        match self {
            Wake::Futex { page, core: Some(c) } if page.leader(*c) != id => {
                on_core.set(true);
                page.core_seq(*c)
            }
            Wake::Futex { page, .. } => {
                on_core.set(false);
                global(page)
            }
            Wake::Events { .. } => 0,
        }
    }

    /// Leader: new data was seen, wake the core's followers.
    fn fan_out(&self, id: u32) {
        if let Wake::Futex { page, core: Some(c) } = self {
            if page.leader(*c) == id {
                page.bump_core(*c);
            }
        }
    }
}

/// The port of one agent: reads frames, globals and goals, publishes its control.
#[derive(Debug)]
pub struct AgentPort {
    spec: BusSpec,
    agent: AgentId,
    /// Its fleet number (the wire's agent id).
    id: u32,
    frames: FrameReader,
    roster: RosterReader,
    /// Only an agent whose law needs the coordinator's globals reads them.
    globals: Option<GlobalsSubscriber>,
    /// Globals of a tick after the one waited for, received while draining: kept for
    /// the next wait. On the wall clock globals(t + 1) can come while the agent is still
    /// on tick t; thrown away, the agent never found its own tick's globals again and
    /// skipped every frame (docs/realtime.md). In lockstep it stays empty.
    ahead: Option<Globals>,
    /// Only UGVs read goals.
    goals: Option<GoalsReader>,
    /// The neighbours' messages (a run with `comm.messages`).
    messages: Option<MessagesReader>,
    control: ControlPublisher,
    wake: Wake,
    /// Its `ready` / `exiting`, sent on `control` (`crate::lifecycle`).
    announcer: AgentAnnouncer,
    dropped: Dropped,
    node: Node<ipc::Service>,
}

impl AgentPort {
    /// Creates the node and ports of `agent`; `globals`: its law reads the
    /// coordinator's globals (central laws).
    pub fn new(spec: &BusSpec, agent: AgentId, globals: bool) -> Result<Self, BusError> {
        let fleet = spec.shape.fleet;
        if !fleet.contains(agent) {
            return Err(BusError::InvalidSize {
                what: "agent",
                detail: format!("{agent} is not in the run ({} UGVs, {} UAVs)", fleet.n_ugv, fleet.n_uav),
            });
        }
        let id = fleet.number(agent) as u32;
        let node = create_node(&spec.run, Role::Agent(id))?;
        let wake = match spec.strategy {
            WakeStrategy::Events => Wake::Events {
                frames: services::listener(&node, spec, Topic::FrameEvent)?,
                globals: services::listener(&node, spec, Topic::GlobalsEvent)?,
                world: services::notifier(&node, spec, Topic::WorldEvent, EVENT_CONTROL)?,
            },
            WakeStrategy::Futex => {
                let page = spec.open_tick_page()?;
                let n_cores = page.n_cores();
                let core = (n_cores > 1).then_some(id % n_cores);
                if let Some(c) = core {
                    crate::pinning::pin_to(page.cpu_of(c));
                }
                Wake::Futex { page, core }
            }
        };
        let control = services::control_publisher(&node, spec, spec.shape.fleet.number(agent))?;
        let announcer = AgentAnnouncer::new(id);
        Ok(AgentPort {
            frames: FrameReader::new(services::frame_subscriber(&node, spec)?),
            roster: RosterReader::default(),
            globals: if globals { Some(services::globals_subscriber(&node, spec)?) } else { None },
            ahead: None,
            goals: match agent.kind {
                Kind::Ugv => Some(GoalsReader::new(services::goals_subscriber(&node, spec)?)),
                Kind::Uav => None,
            },
            messages: match spec.messages {
                true => Some(MessagesReader::new(services::messages_subscriber(&node, spec)?)),
                false => None,
            },
            control,
            wake,
            announcer,
            dropped: Dropped::default(),
            agent,
            id,
            spec: spec.clone(),
            node,
        })
    }

    /// This agent.
    pub fn agent(&self) -> AgentId {
        self.agent
    }

    /// What this port dropped so far.
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// Counts a frame whose slots failed when read (`FrameView::ugv_around`): it is
    /// dropped like any malformed sample.
    pub fn drop_malformed_frame(&mut self, e: &crate::wire::WireError) {
        self.dropped.note(crate::names::Topic::Frame, Why::Malformed, e);
    }

    /// Announces the agent as ready. Call after setup, before the first `wait_frame`.
    pub fn announce_ready(&mut self) -> Result<(), BusError> {
        self.announcer.announce(&self.control, STATE_READY, self.dropped.total())
    }

    /// Waits for the newest frame with tick > `after_tick` (any frame if `None`),
    /// or the stop frame. [`BusError::Timeout`] after `deadline`.
    ///
    /// Measured and not kept: a central agent sleeping on the globals word instead
    /// (one wake-up a tick instead of two) made the tick slower, at 43 and at 1,018
    /// processes (docs/benchmarks.md, "Scale").
    pub fn wait_frame(&mut self, after_tick: Option<u64>, deadline: Instant) -> Result<FrameMsg<FrameView>, BusError> {
        let AgentPort { wake, frames, roster, announcer, control, dropped, spec, node, id, .. } = self;
        let (id, wake) = (*id, &*wake);
        let on_core = Cell::new(false);
        let taken = Cell::new(false);
        let r = bounded(
            "frame",
            deadline,
            spec.slice,
            || wake.token(id, &on_core, TickPage::frame_seq),
            || {
                let world = roster.poll(node, spec)?.map(|r| r.frame);
                taken.set(world.is_some());
                frames.drain(world, &spec.shape, dropped)?;
                Ok(frames.take_view(after_tick, &spec.shape, dropped))
            },
            |seen, slice| {
                match wake {
                    Wake::Futex { page, core: Some(c) } if on_core.get() => {
                        page.wait_core(*c, seen, slice);
                    }
                    Wake::Futex { page, .. } => {
                        page.wait_frame(seen, slice);
                    }
                    Wake::Events { frames, .. } => {
                        frames.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("wait on frame.ev", e))?;
                    }
                }
                announcer.housekeep(control, taken.get());
                Ok(())
            },
        );
        if !matches!(r, Err(BusError::Timeout { .. })) {
            wake.fan_out(id);
        }
        r
    }

    /// Waits for globals(`tick`) (central mode). Fails fast with
    /// [`BusError::Superseded`] if globals or a frame of a newer tick arrive (the
    /// agent fell behind), [`BusError::Stopped`] on the stop frame, and
    /// [`BusError::Timeout`] after `deadline`.
    pub fn wait_globals(&mut self, tick: u64, deadline: Instant) -> Result<Globals, BusError> {
        let AgentPort { wake, frames, roster, globals, ahead, announcer, control, dropped, spec, node, id, .. } = self;
        let (id, wake) = (*id, &*wake);
        let Some(globals) = globals.as_ref() else {
            return Err(BusError::InvalidSize { what: "globals", detail: "this agent's port reads no globals".into() });
        };
        let on_core = Cell::new(false);
        let taken = Cell::new(false);
        let r = bounded(
            "globals",
            deadline,
            spec.slice,
            || wake.token(id, &on_core, TickPage::globals_seq),
            || {
                let reg = roster.poll(node, spec)?;
                taken.set(reg.is_some());
                let mut found = None;
                // what an earlier wait received ahead of its tick
                match ahead.take() {
                    Some(g) if g.tick == tick => found = Some(g),
                    Some(g) if g.tick > tick => *ahead = Some(g),
                    _ => {}
                }
                while let Some(s) = globals.receive().map_err(|e| BusError::iox("receive globals", e))? {
                    let w = *s.payload();
                    let from = s.header().publisher_id().value();
                    drop(s);
                    let g = match w.to_model(&spec.shape) {
                        Ok(g) => g,
                        Err(e) => {
                            dropped.note(Topic::Globals, Why::Malformed, &e);
                            continue;
                        }
                    };
                    if reg.is_none_or(|r| r.globals != from) {
                        dropped.note(Topic::Globals, Why::Unregistered, &format_args!("publisher {from:#x}"));
                        continue;
                    }
                    if g.tick == tick {
                        found = Some(g);
                    } else if g.tick > tick && ahead.is_none_or(|a| g.tick > a.tick) {
                        *ahead = Some(g);
                    }
                }
                if found.is_some() {
                    return Ok(found);
                }
                let superseded = |newest| BusError::Superseded { what: "globals", wanted: tick, newest };
                if let Some(a) = ahead.as_ref() {
                    return Err(superseded(a.tick));
                }
                frames.drain(reg.map(|r| r.frame), &spec.shape, dropped)?;
                match frames.peek() {
                    Some((_, true)) => Err(BusError::Stopped),
                    Some((t, false)) if t > tick => Err(superseded(t)),
                    _ => Ok(None),
                }
            },
            |seen, slice| {
                match wake {
                    Wake::Futex { page, core: Some(c) } if on_core.get() => {
                        page.wait_core(*c, seen, slice);
                    }
                    Wake::Futex { page, .. } => {
                        page.wait_globals(seen, slice);
                    }
                    Wake::Events { globals, .. } => {
                        globals.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("wait on globals.ev", e))?;
                    }
                }
                announcer.housekeep(control, taken.get());
                Ok(())
            },
        );
        if !matches!(r, Err(BusError::Timeout { .. })) {
            wake.fan_out(id);
        }
        r
    }

    /// Publishes this agent's control (with its count of dropped samples) and wakes the
    /// world (Futex: only if this control completes the tick). `c.agent` must be this
    /// agent.
    pub fn publish_control(&mut self, c: &Control) -> Result<(), BusError> {
        if c.agent != self.agent {
            return Err(BusError::InvalidSize {
                what: "control",
                detail: format!("{} cannot publish a control for {}", self.agent, c.agent),
            });
        }
        let w = WireControl::of(c, &self.spec.shape.fleet, self.dropped.total());
        self.control.send_copy(w).map_err(|e| BusError::iox("send control", e))?;
        match &self.wake {
            Wake::Futex { page, core, .. } => {
                page.mark_done(c.tick, *core, 0);
            }
            Wake::Events { world, .. } => {
                world.notify().map_err(|e| BusError::iox("notify world", e))?;
            }
        }
        Ok(())
    }

    /// The messages the world relayed with frame(`tick`), in fleet order (None: the run
    /// relays none, or that sample has not come: the world publishes it before the
    /// frame, so after `wait_frame` it is there unless it was malformed).
    pub fn messages(&mut self, tick: u64) -> Result<Option<&[[f64; cordon_core::frame::MSG_WORDS]]>, BusError> {
        let AgentPort { messages, roster, spec, dropped, node, .. } = self;
        let Some(m) = messages.as_mut() else { return Ok(None) };
        let world = roster.poll(node, spec)?.map(|r| r.messages);
        m.drain(world, &spec.shape, dropped)?;
        Ok(m.of_tick(tick))
    }

    fn no_goals() -> BusError {
        BusError::InvalidSize { what: "goals", detail: "only UGVs read goals".into() }
    }

    /// The newest goal set received so far (non-blocking; drains the subscriber).
    pub fn latest_goals(&mut self) -> Result<Option<&Goals>, BusError> {
        let from = self.roster.poll(&self.node, &self.spec)?.map(|r| r.goals);
        let goals = self.goals.as_mut().ok_or_else(Self::no_goals)?;
        goals.drain(from, &self.spec.shape, &mut self.dropped)?;
        Ok(goals.latest())
    }

    /// Waits (polling every millisecond; meant for start-up) until a goal set of
    /// generation >= `min_generation` arrived.
    pub fn wait_goals(&mut self, min_generation: u32, deadline: Instant) -> Result<&Goals, BusError> {
        let AgentPort { goals, roster, announcer, control, dropped, spec, node, .. } = self;
        let goals = goals.as_mut().ok_or_else(Self::no_goals)?;
        goals.wait(min_generation, deadline, |g| {
            let reg = roster.poll(node, spec)?;
            announcer.housekeep(control, reg.is_some());
            let from = reg.map(|r| r.goals);
            g.drain(from, &spec.shape, dropped)
        })
    }
}

impl Drop for AgentPort {
    /// Announces `exiting` (if `ready` went out): the world and a gateway see it leave.
    fn drop(&mut self) {
        self.announcer.leave(&self.control, self.dropped.total());
    }
}
