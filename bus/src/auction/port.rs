//! The UGV agents' auction (`ugv.assignment = "auction"`; the algorithm is
//! `cordon_core::auction`): a synchronous round protocol over the `auction` service.
//!
//! ```text
//! UGV agent i, round r:  publish_bid(r: bid or "no bid") ─► collect(r) = the messages of
//!                        round r of every expected agent ─► resolve (every agent the same)
//! after the last round:  publish_result ─► coordinator: collect_results ─► goals gen 1
//! ```
//!
//! * Every expected UGV agent publishes exactly one [`AuctionMsg`] per round — a bid,
//!   or an explicit [`AUCTION_NO_BID`] when it holds an object — so a round is
//!   complete when one message of that round from every expected agent is in, and
//!   nobody has to guess whether a bid is late or was never sent.
//! * Wake-up, under either [`crate::WakeStrategy`]: the agent whose *own* publication
//!   completes a round (its first check after publishing finds every message in)
//!   notifies the `auction.ev` listeners once; the others sleep on their listener in
//!   slices of at most [`BusSpec::slice`]. The last publisher of a round always sees
//!   every other message (they were sent before its own), so one notification per
//!   round reaches everyone (a few when two finish at once); iceoryx2 events are
//!   queued, so a notification between a check and the sleep is not lost.
//! * A connection never overflows: an agent publishes round r + 1 only after it held
//!   every message of round r, so no publisher is more than one round ahead of any
//!   reader (see [`crate::Limits::auction`]).
//! * Every wait has a deadline and returns what it has: [`AuctionRound::missing`]
//!   names who did not answer. Messages from ids outside `0..n_ugv` or of an unknown
//!   kind are dropped; two different messages from one agent for one round are
//!   reported in [`AuctionRound::conflicting`] (a second process claiming the id).
//! * The coordinator opens an [`AuctionPort::observer`]: no publisher, no listener;
//!   it polls every millisecond for the results (it only waits at start-up), and
//!   drops the bids it sees.
//!
//! Each port has its own iceoryx2 node (`cordon/RUN/auction/ID`, observers
//! `cordon/RUN/observer/PID`), so the lockstep ports stay untouched. Create the
//! port before `announce_ready`: the world publishes frame 0 only after everyone is
//! ready, so every subscriber exists before the first bid is sent.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::error::BusError;
use crate::limits::EVENT_AUCTION;
use crate::names::{Role, Topic};
use crate::services::{self, AuctionPublisher, AuctionSubscriber};
use crate::spec::BusSpec;
use crate::wire::{AuctionMsg, AUCTION_BID, AUCTION_NO_BID, AUCTION_RESULT};

/// How often an observer polls for results.
const OBSERVER_POLL: Duration = Duration::from_millis(1);

/// What one wait gathered: the messages of one round (or the results).
#[derive(Debug, Clone, PartialEq)]
pub struct AuctionRound {
    /// The auction's goal generation.
    pub generation: u32,
    /// The round (0 for results).
    pub round: u32,
    /// One message per expected agent that answered, ascending agent id.
    pub messages: Vec<AuctionMsg>,
    /// Expected agents that did not answer before the deadline, ascending.
    pub missing: Vec<u32>,
    /// Agents that sent two different messages for this round (or result), ascending.
    pub conflicting: Vec<u32>,
    /// Time spent waiting.
    pub waited: Duration,
}

impl AuctionRound {
    /// Every expected agent answered once.
    pub fn complete(&self) -> bool {
        self.missing.is_empty() && self.conflicting.is_empty()
    }
}

/// Received messages, keyed by (generation, round, agent); results use round 0.
type Inbox = BTreeMap<(u32, u32, u32), AuctionMsg>;

/// A UGV agent's (or the coordinator's) port on the auction service.
#[derive(Debug)]
pub struct AuctionPort {
    spec: BusSpec,
    /// The agent id, None for an observer.
    id: Option<u32>,
    publisher: Option<AuctionPublisher>,
    subscriber: AuctionSubscriber,
    notifier: Option<Notifier<ipc::Service>>,
    listener: Option<Listener<ipc::Service>>,
    inbox: Inbox,
    /// (generation, round, agent) that sent two different messages.
    conflicts: Vec<(u32, u32, u32)>,
    /// Everything up to this (generation, round) was collected: older messages are dropped.
    floor: (u32, u32),
    /// The round of our own last publication, until the first check after it.
    fresh: Option<(u32, u32)>,
    _node: Node<ipc::Service>,
}

impl AuctionPort {
    /// The port of UGV agent `id` (`0..n_ugv`): publishes and reads the bids.
    pub fn agent(spec: &BusSpec, id: u32) -> Result<Self, BusError> {
        if id >= spec.limits.n_ugv {
            return Err(BusError::InvalidSize {
                what: "auction agent id",
                detail: format!("{id} is not a UGV (0..{})", spec.limits.n_ugv),
            });
        }
        let node = create_node(&spec.run, Role::Auction(id))?;
        Ok(AuctionPort {
            publisher: Some(services::auction_publisher(&node, spec)?),
            subscriber: services::auction_subscriber(&node, spec)?,
            notifier: Some(services::notifier(&node, spec, Topic::AuctionEvent, EVENT_AUCTION)?),
            listener: Some(services::listener(&node, spec, Topic::AuctionEvent)?),
            ..Self::empty(spec, Some(id), node)?
        })
    }

    /// A read-only port (the coordinator): collects the results.
    pub fn observer(spec: &BusSpec) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Observer)?;
        Self::empty(spec, None, node)
    }

    fn empty(spec: &BusSpec, id: Option<u32>, node: Node<ipc::Service>) -> Result<Self, BusError> {
        Ok(AuctionPort {
            spec: spec.clone(),
            id,
            publisher: None,
            subscriber: services::auction_subscriber(&node, spec)?,
            notifier: None,
            listener: None,
            inbox: Inbox::new(),
            conflicts: Vec::new(),
            floor: (0, 0),
            fresh: None,
            _node: node,
        })
    }

    /// The agent id (None for an observer).
    pub fn id(&self) -> Option<u32> {
        self.id
    }

    fn send(&mut self, m: &AuctionMsg, kinds: &[u32], what: &'static str) -> Result<(), BusError> {
        let Some(publisher) = self.publisher.as_ref() else {
            return Err(BusError::InvalidSize { what, detail: "an observer port cannot publish".into() });
        };
        if Some(m.agent) != self.id || !kinds.contains(&m.kind) {
            return Err(BusError::InvalidSize {
                what,
                detail: format!("agent {:?} cannot publish kind {} for agent {}", self.id, m.kind, m.agent),
            });
        }
        publisher.send_copy(*m).map(|_| ()).map_err(|e| BusError::iox(format!("send {what}"), e))
    }

    /// Publishes this agent's message of round `m.round` ([`AUCTION_BID`] or
    /// [`AUCTION_NO_BID`]; `m.agent` must be this agent). Our own message counts
    /// for [`AuctionPort::collect`] at once.
    pub fn publish_bid(&mut self, m: &AuctionMsg) -> Result<(), BusError> {
        self.send(m, &[AUCTION_BID, AUCTION_NO_BID], "auction bid")?;
        self.store(*m);
        self.fresh = Some((m.generation, m.round));
        Ok(())
    }

    /// Publishes this agent's final result ([`AUCTION_RESULT`]) for the coordinator.
    pub fn publish_result(&mut self, m: &AuctionMsg) -> Result<(), BusError> {
        self.send(m, &[AUCTION_RESULT], "auction result")
    }

    /// Files one message: agent ports keep the bids of current and later rounds,
    /// observers only the results.
    fn store(&mut self, m: AuctionMsg) {
        if m.agent >= self.spec.limits.n_ugv {
            return;
        }
        let key = match (m.kind, self.id.is_some()) {
            (AUCTION_BID | AUCTION_NO_BID, true) if (m.generation, m.round) > self.floor => {
                (m.generation, m.round, m.agent)
            }
            (AUCTION_RESULT, false) => (m.generation, 0, m.agent),
            _ => return,
        };
        match self.inbox.get(&key) {
            Some(old) if *old != m => {
                if !self.conflicts.contains(&key) {
                    self.conflicts.push(key);
                }
            }
            Some(_) => {}
            None => {
                self.inbox.insert(key, m);
            }
        }
    }

    fn drain(&mut self) -> Result<(), BusError> {
        while let Some(s) = self.subscriber.receive().map_err(|e| BusError::iox("receive auction", e))? {
            let m = *s.payload();
            drop(s);
            self.store(m);
        }
        Ok(())
    }

    fn check_expected(&self, expected: &[bool]) -> Result<(), BusError> {
        let n = self.spec.limits.n_ugv as usize;
        if expected.len() == n {
            Ok(())
        } else {
            Err(BusError::InvalidSize {
                what: "expected UGV agents",
                detail: format!("{} entries, the run has {n} UGVs", expected.len()),
            })
        }
    }

    fn count(&self, generation: u32, round: u32, expected: &[bool]) -> usize {
        expected
            .iter()
            .enumerate()
            .filter(|(i, e)| **e && self.inbox.contains_key(&(generation, round, *i as u32)))
            .count()
    }

    /// The messages of (generation, round); a complete round leaves the inbox, an
    /// incomplete one stays for the next call.
    fn take(&mut self, generation: u32, round: u32, expected: &[bool], waited: Duration) -> AuctionRound {
        let (mut messages, mut missing) = (Vec::new(), Vec::new());
        for (i, _) in expected.iter().enumerate().filter(|(_, e)| **e) {
            match self.inbox.get(&(generation, round, i as u32)) {
                Some(m) => messages.push(*m),
                None => missing.push(i as u32),
            }
        }
        let mut conflicting: Vec<u32> =
            self.conflicts.iter().filter(|c| (c.0, c.1) == (generation, round)).map(|c| c.2).collect();
        conflicting.sort_unstable();
        let r = AuctionRound { generation, round, messages, missing, conflicting, waited };
        if r.complete() {
            self.inbox.retain(|k, _| (k.0, k.1) != (generation, round));
            self.conflicts.retain(|c| (c.0, c.1) != (generation, round));
        }
        r
    }

    /// Agents: waits until the message of round `round` of auction `generation` from
    /// every agent with `expected[id]` is in (our own included) or `deadline` passes,
    /// and returns them. Messages of earlier rounds are dropped from then on, messages
    /// of later rounds are kept; an incomplete round is kept too, so the caller may
    /// wait in slices (calling again for the same round).
    pub fn collect(
        &mut self,
        generation: u32,
        round: u32,
        expected: &[bool],
        deadline: Instant,
    ) -> Result<AuctionRound, BusError> {
        self.check_expected(expected)?;
        if self.id.is_none() {
            return Err(BusError::InvalidSize { what: "auction collect", detail: "observers collect results".into() });
        }
        let start = Instant::now();
        self.floor = self.floor.max((generation, round.saturating_sub(1)));
        self.inbox.retain(|k, _| (k.0, k.1) > (generation, round.saturating_sub(1)));
        let want = expected.iter().filter(|e| **e).count();
        loop {
            self.drain()?;
            let fresh = self.fresh.take() == Some((generation, round));
            if self.count(generation, round, expected) == want {
                if fresh {
                    // Our own message completed the round: wake everyone once.
                    if let Some(n) = &self.notifier {
                        n.notify().map_err(|e| BusError::iox("notify auction.ev", e))?;
                    }
                }
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            let slice = self.spec.slice.min(deadline - now);
            if let Some(l) = &self.listener {
                l.timed_wait(|_| {}, slice).map_err(|e| BusError::iox("wait on auction.ev", e))?;
            }
        }
        let r = self.take(generation, round, expected, start.elapsed());
        if r.complete() {
            self.floor = self.floor.max((generation, round));
        }
        Ok(r)
    }

    /// Observer: polls every millisecond until the result of auction `generation` of
    /// every agent with `expected[id]` is in or `deadline` passes, and returns them
    /// (an incomplete set stays for the next call).
    pub fn collect_results(
        &mut self,
        generation: u32,
        expected: &[bool],
        deadline: Instant,
    ) -> Result<AuctionRound, BusError> {
        self.check_expected(expected)?;
        if self.id.is_some() {
            return Err(BusError::InvalidSize {
                what: "auction collect_results",
                detail: "results go to an observer port".into(),
            });
        }
        let start = Instant::now();
        let want = expected.iter().filter(|e| **e).count();
        loop {
            self.drain()?;
            let now = Instant::now();
            if self.count(generation, 0, expected) == want || now >= deadline {
                break;
            }
            std::thread::sleep(OBSERVER_POLL.min(deadline - now));
        }
        Ok(self.take(generation, 0, expected, start.elapsed()))
    }
}
