//! Lifecycle: every process announces `ready` (and `assigning`, `exiting`) with the
//! publishers it speaks through (its registration, see `roster.rs`); the world or a
//! launcher waits for everyone with a deadline and can say exactly who is missing.
//!
//! A watch drops (and counts) announcements that cannot be of this run (unknown kind
//! or state, an id outside the fleet, pid 0) and a second process claiming a role
//! that a live process already holds.
//!
//! Announcements go over the `lifecycle` pub/sub service with a history of 2 per
//! publisher, so an announcement made before the world subscribed is not lost.
//! iceoryx2 delivers history only when the *publisher* updates its connections,
//! so every port calls [`Announcer::housekeep`] in each slice of its waits (an
//! agent announcing ready and then blocking in `wait_frame` reaches a world that
//! starts later within one slice).

use std::time::{Duration, Instant};

use iceoryx2::node::Node;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::ipc;

use crate::domain::create_node;
use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::names::{Role, Topic};
use crate::services::{lifecycle_publisher, lifecycle_subscriber, LifecyclePublisher, LifecycleSubscriber};
use crate::spec::BusSpec;
use cordon_core::frame::Fleet;

use crate::wire::{
    lifecycle_kind, split_id, Lifecycle, KIND_COORDINATOR, KIND_UAV, KIND_UGV, KIND_WORLD, STATE_ASSIGNING,
    STATE_EXITING, STATE_READY,
};

/// Publishes this process's lifecycle announcements.
#[derive(Debug)]
pub(crate) struct Announcer {
    publisher: LifecyclePublisher,
    me: Lifecycle,
    exiting_sent: bool,
}

impl Announcer {
    pub(crate) fn new(node: &Node<ipc::Service>, spec: &BusSpec, id: u32, kind: u32) -> Result<Self, BusError> {
        Ok(Announcer {
            publisher: lifecycle_publisher(node, spec)?,
            me: Lifecycle { id, kind, pid: std::process::id(), state: 0, publishers: [[0, 0]; 2] },
            exiting_sent: false,
        })
    }

    /// Register the publishers this process speaks through (see [`Lifecycle::publishers`]).
    pub(crate) fn register(&mut self, publishers: [u128; 2]) {
        self.me.publishers = [split_id(publishers[0]), split_id(publishers[1])];
    }

    pub(crate) fn announce(&mut self, state: u32) -> Result<(), BusError> {
        self.me.state = state;
        self.exiting_sent |= state == STATE_EXITING;
        self.publisher.send_copy(self.me).map(|_| ()).map_err(|e| BusError::iox("send lifecycle", e))
    }

    /// Delivers the history to subscribers that appeared since the last call.
    pub(crate) fn housekeep(&self) {
        // A failure here only delays the delivery to the next call.
        let _ = self.publisher.update_connections();
    }
}

impl Drop for Announcer {
    fn drop(&mut self) {
        if !self.exiting_sent && matches!(self.me.state, STATE_READY | STATE_ASSIGNING) {
            let _ = self.announce(STATE_EXITING);
        }
    }
}

/// Who announced what, as seen by a [`LifecycleWatch`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadyReport {
    /// Latest announcement of each agent (index = agent id).
    pub agents: Vec<Option<Lifecycle>>,
    /// Latest announcement of the coordinator.
    pub coordinator: Option<Lifecycle>,
    /// Latest announcement of the world.
    pub world: Option<Lifecycle>,
    /// Agents whose latest state is not `ready` (never came up, or exiting).
    pub missing_agents: Vec<u32>,
    /// The coordinator was expected and is not `ready`.
    pub coordinator_missing: bool,
}

impl ReadyReport {
    /// Every expected process is ready.
    pub fn all_ready(&self) -> bool {
        self.missing_agents.is_empty() && !self.coordinator_missing
    }
}

impl core::fmt::Display for ReadyReport {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let ready = self.agents.len() - self.missing_agents.len();
        write!(f, "{ready}/{} agents ready", self.agents.len())?;
        if !self.missing_agents.is_empty() {
            write!(f, ", missing agents {:?}", self.missing_agents)?;
        }
        if self.coordinator_missing {
            write!(f, ", coordinator missing")?;
        }
        Ok(())
    }
}

/// Watches the lifecycle announcements of a run (world, launcher, tests).
#[derive(Debug)]
pub struct LifecycleWatch {
    sub: LifecycleSubscriber,
    agents: Vec<Option<Lifecycle>>,
    coordinator: Option<Lifecycle>,
    world: Option<Lifecycle>,
    fleet: Fleet,
    dropped: Dropped,
    _node: Option<Node<ipc::Service>>,
}

impl LifecycleWatch {
    /// A standalone watch with its own iceoryx2 node (for a launcher).
    pub fn new(spec: &BusSpec) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Observer)?;
        let mut w = Self::with_node(&node, spec)?;
        w._node = Some(node);
        Ok(w)
    }

    pub(crate) fn with_node(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<Self, BusError> {
        Ok(LifecycleWatch {
            sub: lifecycle_subscriber(node, spec)?,
            agents: vec![None; spec.n_agents() as usize],
            coordinator: None,
            world: None,
            fleet: spec.shape.fleet,
            dropped: Dropped::default(),
            _node: None,
        })
    }

    /// The coordinator's latest accepted announcement.
    pub fn coordinator(&self) -> Option<&Lifecycle> {
        self.coordinator.as_ref()
    }

    /// What the watch dropped so far.
    pub fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// The slot an announcement is for, or why it cannot be one of this run.
    fn slot(&mut self, l: &Lifecycle) -> Result<&mut Option<Lifecycle>, String> {
        if !matches!(l.state, STATE_READY | STATE_ASSIGNING | STATE_EXITING) {
            return Err(format!("unknown state {}", l.state));
        }
        if l.pid == 0 {
            return Err("pid 0".into());
        }
        match l.kind {
            KIND_UGV | KIND_UAV => {
                let f = self.fleet;
                if f.agent(l.id as usize).is_none_or(|a| lifecycle_kind(a.kind) != l.kind) {
                    return Err(format!(
                        "kind {} with id {} (the run has {} UGVs, {} UAVs)",
                        l.kind, l.id, f.n_ugv, f.n_uav
                    ));
                }
                Ok(&mut self.agents[l.id as usize])
            }
            KIND_COORDINATOR | KIND_WORLD if l.id != 0 => Err(format!("kind {} with id {}", l.kind, l.id)),
            KIND_COORDINATOR => Ok(&mut self.coordinator),
            KIND_WORLD => Ok(&mut self.world),
            k => Err(format!("unknown kind {k}")),
        }
    }

    /// Receives pending announcements, updates the table and returns the accepted ones.
    /// A second process claiming a role another live process holds is dropped.
    pub fn poll(&mut self) -> Result<Vec<Lifecycle>, BusError> {
        let mut new = Vec::new();
        while let Some(s) = self.sub.receive().map_err(|e| BusError::iox("receive lifecycle", e))? {
            let l = *s.payload();
            drop(s);
            let slot = match self.slot(&l) {
                Ok(slot) => slot,
                Err(why) => {
                    self.dropped.note(Topic::Lifecycle, Why::Malformed, &why);
                    continue;
                }
            };
            match slot {
                Some(held) if held.pid != l.pid && crate::process::alive(held.pid) => {
                    let why =
                        format!("pid {} claims kind {} id {}, held by live pid {}", l.pid, l.kind, l.id, held.pid);
                    self.dropped.note(Topic::Lifecycle, Why::Unregistered, &why);
                    continue;
                }
                _ => *slot = Some(l),
            }
            new.push(l);
        }
        Ok(new)
    }

    /// The current table.
    pub fn report(&self, expect_coordinator: bool) -> ReadyReport {
        let ready = |l: &Option<Lifecycle>| matches!(l, Some(l) if matches!(l.state, STATE_READY | STATE_ASSIGNING));
        ReadyReport {
            agents: self.agents.clone(),
            coordinator: self.coordinator,
            world: self.world,
            missing_agents: (0..self.agents.len() as u32).filter(|&i| !ready(&self.agents[i as usize])).collect(),
            coordinator_missing: expect_coordinator && !ready(&self.coordinator),
        }
    }

    /// Polls until every agent (and the coordinator if expected) is ready, the deadline
    /// passes or SIGINT / SIGTERM asks this process to stop
    /// ([`crate::process::stop_requested`]); returns the report either way — check
    /// [`ReadyReport::all_ready`].
    pub fn wait_ready(&mut self, expect_coordinator: bool, deadline: Instant) -> Result<ReadyReport, BusError> {
        self.wait_ready_with(expect_coordinator, deadline, || {})
    }

    pub(crate) fn wait_ready_with(
        &mut self,
        expect_coordinator: bool,
        deadline: Instant,
        mut housekeep: impl FnMut(),
    ) -> Result<ReadyReport, BusError> {
        loop {
            self.poll()?;
            let r = self.report(expect_coordinator);
            if r.all_ready() || Instant::now() >= deadline || crate::process::stop_requested() {
                return Ok(r);
            }
            housekeep();
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}
