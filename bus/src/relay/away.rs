//! The other host's side of the relay (a host of remote agents only).
//!
//! * [`AwayWriter`]: holds the world's and the coordinator's places in this host's
//!   iceoryx2 domain of the run. It creates the run's `roster` here (the only
//!   publisher, as the world does at home) naming *its own* frame, globals and goals
//!   publishers, and re-publishes what the first host relays through them, under the
//!   same service names and limits; it plays the world's part on this host's futex page
//!   (`begin_tick` with the local agents as target, one wake for all, the per-core
//!   leaders) or its events (`frame.ev`, `globals.ev`). The agents cannot tell it from
//!   a local world.
//! * [`AwayReader`]: plays the world's part for the answers. It takes each local agent's
//!   registration from its ready announcement (as the world does), relays only controls
//!   from the registered publisher (others dropped and counted) and relays the local
//!   agents' lifecycle announcements. One batch of controls per tick: the last local
//!   agent to answer wakes it, exactly as it would wake the world.

use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use super::codec::{self, CodecError, Decoded};
use super::split::AgentSet;
use crate::domain::{create_node, create_node_for_publishers};
use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::futex::{TickPage, NO_LEADER};
use crate::lifecycle::Announcements;
use crate::limits::{EVENT_FRAME, EVENT_GLOBALS};
use crate::names::{Role, Topic};
use crate::roster::RosterWriter;
use crate::services::{self, ControlSubscriber, FramePublisher, GlobalsPublisher, GoalsPublisher, MessagesPublisher};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wire::{
    split_id, Control, FrameHeader, Globals, GoalsHeader, Lifecycle, MessagesHeader, Roster, VehicleState, STATE_READY,
};
use cordon_core::frame::MSG_WORDS;

#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Down {
    Futex { page: TickPage, leaders: Vec<u32> },
    Events { frame: Notifier<ipc::Service>, globals: Notifier<ipc::Service> },
}

/// What [`AwayWriter::publish`] re-published.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relayed {
    /// frame(tick), or the stop frame.
    Frame {
        /// Its tick.
        tick: u64,
        /// It is the stop frame: the run is over.
        stop: bool,
    },
    /// Globals, goals or messages.
    Other,
    /// Nothing: the bytes were dropped and counted.
    Dropped,
}

/// Re-publishes the first host's samples on this host.
#[derive(Debug)]
pub struct AwayWriter {
    spec: BusSpec,
    frame: FramePublisher,
    globals: GlobalsPublisher,
    goals: GoalsPublisher,
    messages: Option<MessagesPublisher>,
    roster: RosterWriter,
    down: Down,
    /// `local[number]`: the agent runs on this host.
    local: Vec<bool>,
    dropped: Dropped,
    _node: Node<ipc::Service>,
}

impl AwayWriter {
    /// Creates the publishers and this host's roster (node `cordon/RUN/gateway/0`).
    /// Fails if another process already created the roster here (a world, or a second
    /// gateway of the run on this host).
    pub fn new(spec: &BusSpec, local: &AgentSet) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Gateway(0))?;
        let down = match spec.strategy {
            WakeStrategy::Futex => {
                let mut page = spec.open_tick_page()?;
                // this host's page lives as long as its stand-in world
                page.unlink_on_drop();
                page.set_needs_globals(false);
                Down::Futex { page, leaders: Vec::new() }
            }
            WakeStrategy::Events => Down::Events {
                frame: services::notifier(&node, spec, Topic::FrameEvent, EVENT_FRAME)?,
                globals: services::notifier(&node, spec, Topic::GlobalsEvent, EVENT_GLOBALS)?,
            },
        };
        let frame = services::frame_publisher(&node, spec)?;
        let globals = services::globals_publisher(&node, spec)?;
        let goals = services::goals_publisher(&node, spec)?;
        let messages = if spec.messages { Some(services::messages_publisher(&node, spec)?) } else { None };
        let mut roster = RosterWriter::new(&node, spec)?;
        roster.publish(&Roster {
            frame: split_id(frame.id().value()),
            globals: split_id(globals.id().value()),
            goals: split_id(goals.id().value()),
            messages: messages.as_ref().map_or([0, 0], |m| split_id(m.id().value())),
        })?;
        Ok(AwayWriter {
            local: local.mask(&spec.shape.fleet),
            frame,
            globals,
            goals,
            messages,
            roster,
            down,
            dropped: Dropped::default(),
            spec: spec.clone(),
            _node: node,
        })
    }

    /// What this writer dropped.
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// Delivers the roster and the goals' history to late subscribers.
    pub fn housekeep(&self) {
        self.roster.housekeep();
        let _ = self.goals.update_connections();
    }

    fn drop_bytes(&mut self, topic: Topic, e: &dyn std::fmt::Display) -> Relayed {
        self.dropped.note(topic, Why::Malformed, e);
        Relayed::Dropped
    }

    /// Re-publishes one relayed sample (the frame with this host's wake-ups).
    pub fn publish(&mut self, bytes: &[u8]) -> Result<Relayed, BusError> {
        let d = match Decoded::new(bytes) {
            Ok(d) => d,
            Err(e) => return Ok(self.drop_bytes(Topic::Frame, &e)),
        };
        let too_long = |max: usize| d.count > max;
        match d.tag {
            codec::TAG_FRAME => {
                if too_long(self.spec.limits.frame.max_slice_len) {
                    return Ok(self.drop_bytes(Topic::Frame, &format_args!("{} slots", d.count)));
                }
                self.frame(&d)
            }
            codec::TAG_GLOBALS => {
                let g = d.header::<Globals>();
                self.globals.send_copy(g).map_err(|e| BusError::iox("gateway: send globals", e))?;
                match &self.down {
                    Down::Futex { page, .. } => page.bump_globals(),
                    Down::Events { globals, .. } => {
                        globals.notify().map_err(|e| BusError::iox("gateway: notify globals", e))?;
                    }
                }
                Ok(Relayed::Other)
            }
            codec::TAG_GOALS => {
                if too_long(self.spec.limits.goals.max_slice_len) {
                    return Ok(self.drop_bytes(Topic::Goals, &format_args!("{} points", d.count)));
                }
                let h = d.header::<GoalsHeader>();
                let mut s =
                    self.goals.loan_slice_uninit(d.count).map_err(|e| BusError::iox("gateway: loan goals", e))?;
                *s.user_header_mut() = h;
                s.write_from_fn(|i| d.item::<GoalsHeader, [f64; 2]>(i).unwrap_or([f64::NAN; 2]))
                    .send()
                    .map_err(|e| BusError::iox("gateway: send goals", e))?;
                Ok(Relayed::Other)
            }
            codec::TAG_MESSAGES => {
                let Some(p) = self.messages.as_mut() else {
                    return Ok(self.drop_bytes(Topic::Messages, &"messages in a run without them"));
                };
                if d.count > self.spec.limits.messages.max_slice_len {
                    return Ok(self.drop_bytes(Topic::Messages, &format_args!("{} messages", d.count)));
                }
                let h = d.header::<MessagesHeader>();
                let mut s = p.loan_slice_uninit(d.count).map_err(|e| BusError::iox("gateway: loan messages", e))?;
                *s.user_header_mut() = h;
                s.write_from_fn(|i| d.item::<MessagesHeader, [f64; MSG_WORDS]>(i).unwrap_or([f64::NAN; MSG_WORDS]))
                    .send()
                    .map_err(|e| BusError::iox("gateway: send messages", e))?;
                Ok(Relayed::Other)
            }
            t => Ok(self.drop_bytes(Topic::Frame, &CodecError::Tag(t))),
        }
    }

    /// Which local agents the world expects an answer from (alive in the frame), per
    /// core slot: counts and leaders, as `WorldPort::core_plan`.
    fn plan(&self, d: &Decoded<'_>, n_cores: u32) -> (u32, Vec<u32>, Vec<u32>) {
        let n_ugv = self.spec.shape.fleet.n_ugv;
        let n = n_cores as usize;
        let (mut targets, mut leaders) =
            if n > 1 { (vec![0; n], vec![NO_LEADER; n]) } else { (Vec::new(), Vec::new()) };
        let mut target = 0;
        for i in 0..d.count {
            let Some(v) = d.item::<FrameHeader, VehicleState>(i) else { break };
            let number = if i < n_ugv { v.id as usize } else { n_ugv + v.id as usize };
            if !v.is_alive() || !self.local.get(number).copied().unwrap_or(false) {
                continue;
            }
            target += 1;
            if n > 1 {
                targets[number % n] += 1;
                leaders[number % n] = leaders[number % n].min(number as u32);
            }
        }
        (target, targets, leaders)
    }

    fn frame(&mut self, d: &Decoded<'_>) -> Result<Relayed, BusError> {
        let h = d.header::<FrameHeader>();
        let stop = h.is_stop();
        let mut new_leaders = Vec::new();
        if let Down::Futex { page, .. } = &self.down {
            let (target, targets, leaders) = self.plan(d, page.n_cores());
            page.begin_tick(h.tick, target, &targets, &leaders);
            new_leaders = leaders;
        }
        let mut s = self.frame.loan_slice_uninit(d.count).map_err(|e| BusError::iox("gateway: loan frame", e))?;
        *s.user_header_mut() = h;
        s.write_from_fn(|i| d.item::<FrameHeader, VehicleState>(i).unwrap_or_default())
            .send()
            .map_err(|e| BusError::iox("gateway: send frame", e))?;
        match &mut self.down {
            Down::Futex { page, leaders } => {
                page.bump_frame();
                if stop {
                    page.bump_globals();
                }
                for (c, l) in new_leaders.iter().enumerate() {
                    if stop || leaders.get(c) != Some(l) {
                        page.bump_core(c as u32);
                    }
                }
                *leaders = new_leaders;
            }
            Down::Events { frame, .. } => {
                frame.notify().map_err(|e| BusError::iox("gateway: notify frame", e))?;
            }
        }
        Ok(Relayed::Frame { tick: h.tick, stop })
    }
}

#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Inbox {
    Futex(TickPage),
    Events(Listener<ipc::Service>),
}

/// Collects the local agents' controls and lifecycle as relay bytes.
#[derive(Debug)]
pub struct AwayReader {
    controls: Vec<ControlSubscriber>,
    /// The local agents' announcements (they come on the control services).
    table: Announcements,
    registered: Vec<Option<u128>>,
    local: Vec<bool>,
    /// The latest relayed state of each local agent (to relay only changes).
    states: Vec<Option<Lifecycle>>,
    inbox: Inbox,
    dropped: Dropped,
    last_full: Option<Instant>,
    _node: Node<ipc::Service>,
}

/// How often every local agent's latest state is relayed again (the other side keeps
/// only changes): a relayed sample lost while the hosts' sessions were still setting up
/// their routes is made good.
const FULL_EVERY: Duration = Duration::from_millis(500);

impl AwayReader {
    /// Opens the control shards (node `cordon/RUN/gateway/2`).
    pub fn new(spec: &BusSpec, local: &AgentSet) -> Result<Self, BusError> {
        // every local agent may leave with its `exiting` unread: room for all of them
        let node = create_node_for_publishers(&spec.run, Role::Gateway(2), local.agents().len() + 2)?;
        let inbox = match spec.strategy {
            WakeStrategy::Futex => Inbox::Futex(spec.open_tick_page()?),
            WakeStrategy::Events => Inbox::Events(services::listener(&node, spec, Topic::WorldEvent)?),
        };
        let n = spec.n_agents() as usize;
        Ok(AwayReader {
            controls: services::control_subscribers(&node, spec)?,
            table: Announcements::new(spec.shape.fleet),
            registered: vec![None; n],
            local: local.mask(&spec.shape.fleet),
            states: vec![None; n],
            inbox,
            dropped: Dropped::default(),
            last_full: None,
            _node: node,
        })
    }

    /// What this reader dropped.
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// The local agents' latest lifecycle states, as relayed.
    pub fn states(&self) -> impl Iterator<Item = (u32, Option<u32>)> + '_ {
        (0..self.local.len()).filter(|&i| self.local[i]).map(|i| (i as u32, self.states[i].map(|l| l.state)))
    }

    /// Appends the relay bytes of new controls (one batch) and of lifecycle changes to
    /// `out`; waits up to `slice` if there is nothing.
    pub fn poll(&mut self, slice: Duration, out: &mut Vec<Vec<u8>>) -> Result<(), BusError> {
        let seen = match &self.inbox {
            Inbox::Futex(p) => p.done_word(),
            Inbox::Events(_) => 0,
        };
        let before = out.len();
        self.drain(out)?;
        if out.len() == before {
            match &self.inbox {
                Inbox::Futex(p) => {
                    let _ = p.wait_done(seen, slice);
                }
                Inbox::Events(l) => {
                    l.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("gateway: wait on world.ev", e))?;
                }
            }
            self.drain(out)?;
        }
        Ok(())
    }

    fn drain(&mut self, out: &mut Vec<Vec<u8>>) -> Result<(), BusError> {
        let mut changed = Vec::new();
        let mut batch: Vec<Control> = Vec::new();
        for sub in &self.controls {
            while let Some(s) = sub.receive().map_err(|e| BusError::iox("gateway: receive control", e))? {
                let c = *s.payload();
                let from = s.header().publisher_id().value();
                drop(s);
                let i = c.id as usize;
                let local = self.local.get(i).copied().unwrap_or(false);
                if local && c.is_announcement() && self.registered[i].is_none_or(|p| p == from) {
                    let Some(l) = self.table.agent(&c, from) else { continue };
                    if l.state == STATE_READY {
                        self.registered[i] = Some(from);
                    }
                    if self.states[i].is_none_or(|s| s.state != l.state) {
                        self.states[i] = Some(l);
                        changed.push(l);
                    }
                    continue;
                }
                if !local || self.registered[i] != Some(from) || c.is_announcement() {
                    self.dropped.note(
                        Topic::Control,
                        Why::Unregistered,
                        &format_args!("control for agent {} from publisher {from:#x}", c.id),
                    );
                    continue;
                }
                batch.push(c);
            }
        }
        if self.last_full.is_none_or(|t| t.elapsed() >= FULL_EVERY) {
            self.last_full = Some(Instant::now());
            changed = self.states.iter().flatten().copied().collect();
        }
        if !changed.is_empty() {
            out.push(codec::encode_lifecycle(&changed));
        }
        if !batch.is_empty() {
            out.push(codec::encode_controls(&batch));
        }
        Ok(())
    }
}
