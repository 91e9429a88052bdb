//! Registration: which publisher may speak on which topic.
//!
//! * An agent registers its control publisher by announcing ready through it (the
//!   publisher of its `Control` with `state` ready, `crate::lifecycle`); the
//!   coordinator its globals and goals publishers, the world its frame publisher, in
//!   their ready announcement (`Lifecycle::publishers`). The world reads them there.
//! * Everyone else learns the world's and the coordinator's from the [`Roster`] the
//!   world publishes once before frame 0 on `roster`, a service only the world creates
//!   and that allows exactly one publisher: no other process can publish on it.
//! * Every receiver drops (and counts) samples from any other publisher.
//!
//! Receivers open the roster lazily (the world may start after them); the world keeps
//! delivering its history to late subscribers ([`RosterWriter::housekeep`]).

use iceoryx2::node::Node;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use crate::error::BusError;
use crate::services::{self, RosterPublisher, RosterSubscriber};
use crate::spec::BusSpec;
use crate::wire::{join_id, Roster};

/// The world's side: creates the service, publishes the roster once.
#[derive(Debug)]
pub(crate) struct RosterWriter {
    publisher: RosterPublisher,
    sent: bool,
}

impl RosterWriter {
    pub(crate) fn new(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<Self, BusError> {
        Ok(RosterWriter { publisher: services::roster_publisher(node, spec)?, sent: false })
    }

    pub(crate) fn publish(&mut self, r: &Roster) -> Result<(), BusError> {
        self.publisher.send_copy(*r).map_err(|e| BusError::iox("send roster", e))?;
        self.sent = true;
        Ok(())
    }

    /// Whether the roster went out.
    pub(crate) fn sent(&self) -> bool {
        self.sent
    }

    /// Delivers the roster to subscribers that appeared since it was sent.
    pub(crate) fn housekeep(&self) {
        if self.sent {
            // A failure only delays the delivery to the next call.
            let _ = self.publisher.update_connections();
        }
    }
}

/// A receiver's side: opens the service once it exists, keeps the roster.
#[derive(Debug, Default)]
pub(crate) struct RosterReader {
    sub: Option<RosterSubscriber>,
    roster: Option<Roster>,
}

/// The registered publishers, as u128 iceoryx2 ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Registered {
    pub(crate) frame: u128,
    pub(crate) globals: u128,
    pub(crate) goals: u128,
    pub(crate) messages: u128,
}

impl RosterReader {
    /// The roster if it has arrived (opens the service and reads it as needed).
    pub(crate) fn poll(&mut self, node: &Node<ipc::Service>, spec: &BusSpec) -> Result<Option<Registered>, BusError> {
        if self.roster.is_none() {
            if self.sub.is_none() {
                self.sub = services::roster_subscriber(node, spec)?;
            }
            if let Some(sub) = &self.sub {
                while let Some(s) = sub.receive().map_err(|e| BusError::iox("receive roster", e))? {
                    self.roster = Some(*s.payload());
                }
            }
        }
        Ok(self.roster.map(|r| Registered {
            frame: join_id(r.frame),
            globals: join_id(r.globals),
            goals: join_id(r.goals),
            messages: join_id(r.messages),
        }))
    }
}
