//! The agents' neighbour messages as an agent reads them (`comm.messages`): the world
//! relays every agent's message of tick t - 1 with frame(t), one sample in fleet order
//! ([`crate::wire::MessagesHeader`]). The agent holds the tick's sample while it steps
//! and reads only its neighbours' entries (zero-copy).

use cordon_core::frame::MSG_WORDS;
use iceoryx2::prelude::ipc;
use iceoryx2::sample::Sample;

use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::names::Topic;
use crate::services::MessagesSubscriber;
use crate::wire::{MessagesHeader, Shape, WireError};

type MessagesSample = Sample<ipc::Service, [[f64; MSG_WORDS]], MessagesHeader>;

/// The newest well-formed messages sample.
#[derive(Debug)]
pub(crate) struct MessagesReader {
    sub: MessagesSubscriber,
    held: Option<MessagesSample>,
}

impl MessagesReader {
    pub(crate) fn new(sub: MessagesSubscriber) -> Self {
        MessagesReader { sub, held: None }
    }

    /// Receives everything waiting and keeps the newest sample of the run's shape from
    /// the registered publisher `world` (the roster's; None: the roster has not come, read
    /// nothing yet); a sample of another length or from another publisher is dropped and
    /// counted.
    pub(crate) fn drain(&mut self, world: Option<u128>, shape: &Shape, dropped: &mut Dropped) -> Result<(), BusError> {
        let Some(world) = world else { return Ok(()) };
        while let Some(s) = self.sub.receive().map_err(|e| BusError::iox("receive messages", e))? {
            let from = s.header().publisher_id().value();
            if from != world {
                dropped.note(Topic::Messages, Why::Unregistered, &format_args!("publisher {from:#x}"));
                continue;
            }
            let h = *s.user_header();
            let n = shape.fleet.len();
            if h.n as usize != n || s.payload().len() != n {
                let e = WireError::Length { what: "messages", len: s.payload().len().min(h.n as usize), expected: n };
                dropped.note(Topic::Messages, Why::Malformed, &e);
                continue;
            }
            if self.held.as_ref().is_none_or(|held| held.user_header().tick <= h.tick) {
                self.held = None;
                self.held = Some(s);
            }
        }
        Ok(())
    }

    /// The messages relayed with frame(`tick`), in fleet order, if that sample came.
    pub(crate) fn of_tick(&self, tick: u64) -> Option<&[[f64; MSG_WORDS]]> {
        self.held.as_ref().filter(|s| s.user_header().tick == tick).map(|s| s.payload())
    }
}
