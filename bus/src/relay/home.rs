//! The first host's side of the relay (the host of the world and the coordinator).
//!
//! * [`HomeReader`]: what the remote agents need, as the registered world and
//!   coordinator published it: frames and messages (stream [`Stream::Frames`], woken
//!   like an agent by the frame word / `frame.ev`), globals and goals
//!   ([`Stream::Globals`], woken by the globals word / `globals.ev`). One per thread;
//!   each has its own node.
//! * [`HomeWriter`]: stands in for the remote agents. For each it holds a control
//!   publisher on the agent's control shard and announces through it the agent's
//!   `ready` / `exiting` as relayed from the other host, with *its own* pid, so that
//!   publisher is the agent's registration (`roster.rs`, `lifecycle.rs`). The world's rules are
//!   unchanged: it takes a remote agent's controls only from that publisher, and the
//!   agent is lost at once when that pid dies (a killed gateway loses its agents).

use std::time::Duration;

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use super::codec::{self, Decoded, NoHeader};
use super::split::AgentSet;
use crate::domain::create_node;
use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::futex::TickPage;
use crate::limits::EVENT_CONTROL;
use crate::names::{Role, Topic};
use crate::roster::RosterReader;
use crate::services::{
    self, ControlPublisher, FrameSubscriber, GlobalsSubscriber, GoalsSubscriber, MessagesSubscriber,
};
use crate::spec::{BusSpec, WakeStrategy};
use crate::wire::{Control, Lifecycle, STATE_EXITING, STATE_READY};

/// Which samples a [`HomeReader`] relays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// Frames and the neighbour messages.
    Frames,
    /// Globals and goals.
    Globals,
}

#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Wake {
    Futex(TickPage),
    Events(Listener<ipc::Service>),
}

/// Reads the samples of one [`Stream`] on the first host, in the order they were
/// published, as relay bytes.
#[derive(Debug)]
pub struct HomeReader {
    spec: BusSpec,
    stream: Stream,
    roster: RosterReader,
    frame: Option<FrameSubscriber>,
    messages: Option<MessagesSubscriber>,
    globals: Option<GlobalsSubscriber>,
    goals: Option<GoalsSubscriber>,
    wake: Wake,
    /// `remote[number]`: the agent runs on the other host.
    remote: Vec<bool>,
    dropped: Dropped,
    node: Node<ipc::Service>,
}

impl HomeReader {
    /// Opens the stream's subscribers (node `cordon/RUN/gateway/0` or `/1`).
    pub fn new(spec: &BusSpec, stream: Stream, remote: &AgentSet) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Gateway(stream as u32))?;
        let wake = match spec.strategy {
            WakeStrategy::Futex => Wake::Futex(spec.open_tick_page()?),
            WakeStrategy::Events => Wake::Events(services::listener(
                &node,
                spec,
                match stream {
                    Stream::Frames => Topic::FrameEvent,
                    Stream::Globals => Topic::GlobalsEvent,
                },
            )?),
        };
        let frames = stream == Stream::Frames;
        Ok(HomeReader {
            frame: if frames { Some(services::frame_subscriber(&node, spec)?) } else { None },
            messages: if frames && spec.messages { Some(services::messages_subscriber(&node, spec)?) } else { None },
            globals: if frames { None } else { Some(services::globals_subscriber(&node, spec)?) },
            goals: if frames { None } else { Some(services::goals_subscriber(&node, spec)?) },
            roster: RosterReader::default(),
            wake,
            remote: remote.mask(&spec.shape.fleet),
            dropped: Dropped::default(),
            stream,
            spec: spec.clone(),
            node,
        })
    }

    /// What this reader dropped (samples from publishers the roster does not name).
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    fn token(&self) -> u32 {
        match &self.wake {
            Wake::Futex(p) => match self.stream {
                Stream::Frames => p.frame_seq(),
                Stream::Globals => p.globals_seq(),
            },
            Wake::Events(_) => 0,
        }
    }

    /// Appends every new sample's relay bytes to `out`; waits up to `slice` if there is
    /// none. Returns true if the stop frame was among them.
    pub fn poll(&mut self, slice: Duration, out: &mut Vec<Vec<u8>>) -> Result<bool, BusError> {
        let seen = self.token();
        let before = out.len();
        let mut stop = self.drain(out)?;
        if out.len() == before {
            match &self.wake {
                Wake::Futex(p) => {
                    let _ = match self.stream {
                        Stream::Frames => p.wait_frame(seen, slice),
                        Stream::Globals => p.wait_globals(seen, slice),
                    };
                }
                Wake::Events(l) => {
                    l.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("gateway: wait on event", e))?;
                }
            }
            stop |= self.drain(out)?;
        }
        if out.len() > before {
            self.fan_out();
        }
        Ok(stop)
    }

    /// Futex with pinning: a core whose leader is a remote agent has nobody here to
    /// wake its followers; the relay does.
    fn fan_out(&self) {
        if let Wake::Futex(p) = &self.wake {
            for c in 0..p.n_cores() {
                let l = p.leader(c) as usize;
                if p.n_cores() > 1 && self.remote.get(l).copied().unwrap_or(false) {
                    p.bump_core(c);
                }
            }
        }
    }

    fn drain(&mut self, out: &mut Vec<Vec<u8>>) -> Result<bool, BusError> {
        let Some(reg) = self.roster.poll(&self.node, &self.spec)? else { return Ok(false) };
        let mut stop = false;
        if let Some(m) = &self.messages {
            while let Some(s) = m.receive().map_err(|e| BusError::iox("gateway: receive messages", e))? {
                out.push(codec::encode(codec::TAG_MESSAGES, s.user_header(), s.payload()));
            }
        }
        if let Some(f) = &self.frame {
            while let Some(s) = f.receive().map_err(|e| BusError::iox("gateway: receive frame", e))? {
                let from = s.header().publisher_id().value();
                if from != reg.frame {
                    self.dropped.note(Topic::Frame, Why::Unregistered, &format_args!("publisher {from:#x}"));
                    continue;
                }
                stop |= s.user_header().is_stop();
                out.push(codec::encode(codec::TAG_FRAME, s.user_header(), s.payload()));
            }
        }
        if let Some(g) = &self.goals {
            while let Some(s) = g.receive().map_err(|e| BusError::iox("gateway: receive goals", e))? {
                let from = s.header().publisher_id().value();
                if from != reg.goals {
                    self.dropped.note(Topic::Goals, Why::Unregistered, &format_args!("publisher {from:#x}"));
                    continue;
                }
                out.push(codec::encode(codec::TAG_GOALS, s.user_header(), s.payload()));
            }
        }
        if let Some(g) = &self.globals {
            while let Some(s) = g.receive().map_err(|e| BusError::iox("gateway: receive globals", e))? {
                let from = s.header().publisher_id().value();
                if from != reg.globals {
                    self.dropped.note(Topic::Globals, Why::Unregistered, &format_args!("publisher {from:#x}"));
                    continue;
                }
                out.push(codec::encode::<_, NoHeader>(codec::TAG_GLOBALS, s.payload(), &[]));
            }
        }
        Ok(stop)
    }
}

/// One remote agent's stand-in ports.
#[derive(Debug)]
struct Stand {
    /// Speaks the remote agent's controls and its announcements (`crate::lifecycle`).
    control: ControlPublisher,
    core: Option<u32>,
    /// The state last announced (the other host relays its full table now and then).
    state: Option<u32>,
}

#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Up {
    Futex(TickPage),
    Events(Notifier<ipc::Service>),
}

/// Publishes the remote agents' controls and lifecycle on the first host.
#[derive(Debug)]
pub struct HomeWriter {
    stands: Vec<Option<Stand>>,
    up: Up,
    dropped: Dropped,
    _node: Node<ipc::Service>,
}

impl HomeWriter {
    /// Creates a control publisher for every agent of `remote` (node
    /// `cordon/RUN/gateway/2`). Nothing is announced until the other host relays it.
    pub fn new(spec: &BusSpec, remote: &AgentSet) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Gateway(2))?;
        let fleet = spec.shape.fleet;
        let up = match spec.strategy {
            WakeStrategy::Futex => Up::Futex(spec.open_tick_page()?),
            WakeStrategy::Events => Up::Events(services::notifier(&node, spec, Topic::WorldEvent, EVENT_CONTROL)?),
        };
        let n_cores = match &up {
            Up::Futex(p) => p.n_cores(),
            Up::Events(_) => 1,
        };
        let mut stands: Vec<Option<Stand>> = (0..fleet.len()).map(|_| None).collect();
        for &a in remote.agents() {
            let id = fleet.number(a);
            let control = services::control_publisher(&node, spec, id)?;
            let core = (n_cores > 1).then_some(id as u32 % n_cores);
            stands[id] = Some(Stand { control, core, state: None });
        }
        Ok(HomeWriter { stands, up, dropped: Dropped::default(), _node: node })
    }

    /// What this writer dropped (relayed samples that were not a remote agent's).
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// Publishes one relayed sample from the other host: controls (each through its
    /// agent's stand-in publisher, then counted on the futex page / `world.ev`) or
    /// lifecycle announcements. Anything else is dropped and counted.
    pub fn publish(&mut self, bytes: &[u8]) -> Result<(), BusError> {
        let d = match Decoded::new(bytes) {
            Ok(d) => d,
            Err(e) => {
                self.dropped.note(Topic::Control, Why::Malformed, &e);
                return Ok(());
            }
        };
        match d.tag {
            codec::TAG_CONTROLS => {
                let mut sent = false;
                for i in 0..d.count {
                    let Some(c) = d.item::<NoHeader, Control>(i) else { break };
                    let Some(s) = self.stands.get(c.id as usize).and_then(Option::as_ref) else {
                        self.dropped.note(
                            Topic::Control,
                            Why::Unregistered,
                            &format_args!("agent {} is not remote", c.id),
                        );
                        continue;
                    };
                    s.control.send_copy(c).map_err(|e| BusError::iox("gateway: send control", e))?;
                    if let Up::Futex(p) = &self.up {
                        p.mark_done(c.tick, s.core, 0);
                    }
                    sent = true;
                }
                if let (true, Up::Events(n)) = (sent, &self.up) {
                    n.notify().map_err(|e| BusError::iox("gateway: notify world", e))?;
                }
            }
            codec::TAG_LIFECYCLE => {
                for i in 0..d.count {
                    let Some(l) = d.item::<NoHeader, Lifecycle>(i) else { break };
                    let valid = matches!(l.state, STATE_READY | STATE_EXITING);
                    match self.stands.get_mut(l.id as usize).and_then(Option::as_mut) {
                        Some(s) if valid => {
                            // A change, or `ready` again in the other host's full table
                            // (every 500 ms): the control service keeps no history for a
                            // world that subscribed after the first one.
                            if s.state != Some(l.state) || l.state == STATE_READY {
                                s.state = Some(l.state);
                                let a = Control::announcement(l.id, std::process::id(), l.state, 0);
                                s.control.send_copy(a).map_err(|e| BusError::iox("gateway: send announcement", e))?;
                            }
                        }
                        _ => self.dropped.note(
                            Topic::Lifecycle,
                            Why::Unregistered,
                            &format_args!("agent {} state {} is not a remote agent's", l.id, l.state),
                        ),
                    }
                }
            }
            t => self.dropped.note(Topic::Control, Why::Malformed, &format_args!("tag {t} from the other host")),
        }
        Ok(())
    }

    /// Connects the stand-ins to late subscribers.
    pub fn housekeep(&self) {
        for s in self.stands.iter().flatten() {
            let _ = s.control.update_connections();
        }
    }
}
