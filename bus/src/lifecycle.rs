//! Lifecycle: every process announces `ready` (and `assigning`, `exiting`) with the
//! publishers it speaks through (its registration, see `roster.rs`); the world or a
//! launcher waits for everyone with a deadline and can say exactly who is missing.
//!
//! The world and the coordinator announce on the `lifecycle` pub/sub service (history 2
//! per publisher, so an announcement made before the world subscribed is not lost;
//! iceoryx2 delivers history only when the *publisher* updates its connections, so
//! every port calls [`Announcer::housekeep`] in each slice of its waits).
//!
//! An agent announces on its own control service instead ([`Control::announcement`]):
//! the publisher of its ready sample is its registration, and the world, which
//! subscribes to the controls anyway, holds no lifecycle connection per agent (two open
//! files fewer a vehicle: what lets one world serve 4,096 agents under a limit of 20,000
//! open files, docs/benchmarks.md "4,096 agents"). Controls keep no history, so an agent
//! repeats its `ready` every slice until the roster shows the world took it
//! ([`AgentAnnouncer`]).
//!
//! A table drops (and counts) announcements that cannot be of this run (unknown kind
//! or state, an id outside the fleet, pid 0, an agent's on the lifecycle service) and a
//! second process claiming a role that a live process already holds.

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
    lifecycle_kind, split_id, Control, Lifecycle, KIND_COORDINATOR, KIND_UAV, KIND_UGV, KIND_WORLD, STATE_ASSIGNING,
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

/// The table of who announced what, with the rules every reader applies: the
/// validity checks and the one-live-holder-per-role rule. Fed by a [`LifecycleWatch`]
/// (world, coordinator) and by the control readers (agents, [`Announcements::agent`]).
#[derive(Debug)]
pub(crate) struct Announcements {
    agents: Vec<Option<Lifecycle>>,
    coordinator: Option<Lifecycle>,
    world: Option<Lifecycle>,
    fleet: Fleet,
    dropped: Dropped,
}

impl Announcements {
    pub(crate) fn new(fleet: Fleet) -> Self {
        Announcements {
            agents: vec![None; fleet.len()],
            coordinator: None,
            world: None,
            fleet,
            dropped: Dropped::default(),
        }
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

    /// Takes one announcement that came on `topic`; false if it was dropped (and
    /// counted). A second process claiming a role another live process holds is dropped.
    pub(crate) fn accept(&mut self, topic: Topic, l: Lifecycle) -> bool {
        let slot = match self.slot(&l) {
            Ok(slot) => slot,
            Err(why) => {
                self.dropped.note(topic, Why::Malformed, &why);
                return false;
            }
        };
        match slot {
            Some(held) if held.pid != l.pid && crate::process::alive(held.pid) => {
                let why = format!("pid {} claims kind {} id {}, held by live pid {}", l.pid, l.kind, l.id, held.pid);
                self.dropped.note(topic, Why::Unregistered, &why);
                false
            }
            _ => {
                *slot = Some(l);
                true
            }
        }
    }

    /// Takes an agent's announcement, sample `c` of publisher `from` on its control
    /// service (the registration is `from`); the accepted announcement, as the
    /// lifecycle record it stands for, or None if dropped.
    pub(crate) fn agent(&mut self, c: &Control, from: u128) -> Option<Lifecycle> {
        let Some(a) = self.fleet.agent(c.id as usize) else {
            let why = format!("announcement of agent {} (the run has {})", c.id, self.fleet.len());
            self.dropped.note(Topic::Control, Why::Malformed, &why);
            return None;
        };
        let l = Lifecycle {
            id: c.id,
            kind: lifecycle_kind(a.kind),
            pid: c.pid,
            state: c.state,
            publishers: [split_id(from), [0, 0]],
        };
        if l.state == STATE_ASSIGNING {
            self.dropped.note(Topic::Control, Why::Malformed, &"an agent announced `assigning`");
            return None;
        }
        self.accept(Topic::Control, l).then_some(l)
    }

    /// What was dropped so far.
    pub(crate) fn dropped(&self) -> &Dropped {
        &self.dropped
    }

    /// The current table.
    pub(crate) fn report(&self, expect_coordinator: bool) -> ReadyReport {
        let ready = |l: &Option<Lifecycle>| matches!(l, Some(l) if matches!(l.state, STATE_READY | STATE_ASSIGNING));
        ReadyReport {
            agents: self.agents.clone(),
            coordinator: self.coordinator,
            world: self.world,
            missing_agents: (0..self.agents.len() as u32).filter(|&i| !ready(&self.agents[i as usize])).collect(),
            coordinator_missing: expect_coordinator && !ready(&self.coordinator),
        }
    }
}

/// Watches the announcements on the `lifecycle` service: the world's and the
/// coordinator's (agents announce on their control service, see the module doc).
#[derive(Debug)]
pub struct LifecycleWatch {
    sub: LifecycleSubscriber,
    table: Announcements,
    _node: Option<Node<ipc::Service>>,
}

impl LifecycleWatch {
    /// A standalone watch with its own iceoryx2 node (for a launcher): it sees the world
    /// and the coordinator; the agents' readiness only the world sees
    /// ([`crate::WorldPort::wait_ready`]), on their control services.
    pub fn new(spec: &BusSpec) -> Result<Self, BusError> {
        let node = create_node(&spec.run, Role::Observer)?;
        let mut w = Self::with_node(&node, spec)?;
        w._node = Some(node);
        Ok(w)
    }

    pub(crate) fn with_node(node: &Node<ipc::Service>, spec: &BusSpec) -> Result<Self, BusError> {
        Ok(LifecycleWatch {
            sub: lifecycle_subscriber(node, spec)?,
            table: Announcements::new(spec.shape.fleet),
            _node: None,
        })
    }

    /// The coordinator's latest accepted announcement.
    pub fn coordinator(&self) -> Option<&Lifecycle> {
        self.table.coordinator.as_ref()
    }

    /// What the watch dropped so far (agents' announcements it was fed included).
    pub fn dropped(&self) -> &Dropped {
        self.table.dropped()
    }

    /// The table, to feed the agents' announcements from their control services.
    pub(crate) fn table(&mut self) -> &mut Announcements {
        &mut self.table
    }

    /// Receives pending announcements, updates the table and returns the accepted ones.
    /// An agent's announcement on this service is dropped: agents announce on their
    /// control service.
    pub fn poll(&mut self) -> Result<Vec<Lifecycle>, BusError> {
        let mut new = Vec::new();
        while let Some(s) = self.sub.receive().map_err(|e| BusError::iox("receive lifecycle", e))? {
            let l = *s.payload();
            drop(s);
            if matches!(l.kind, KIND_UGV | KIND_UAV) {
                let why = format!("agent {} announced on `lifecycle` (agents announce on their control service)", l.id);
                self.table.dropped.note(Topic::Lifecycle, Why::Malformed, &why);
                continue;
            }
            if self.table.accept(Topic::Lifecycle, l) {
                new.push(l);
            }
        }
        Ok(new)
    }

    /// The current table.
    pub fn report(&self, expect_coordinator: bool) -> ReadyReport {
        self.table.report(expect_coordinator)
    }
}

/// An agent's announcements, sent on its control publisher (see the module doc).
#[derive(Debug)]
pub(crate) struct AgentAnnouncer {
    id: u32,
    state: u32,
}

impl AgentAnnouncer {
    pub(crate) fn new(id: u32) -> Self {
        AgentAnnouncer { id, state: 0 }
    }

    /// Sends `state` through `control` (with the agent's count of dropped samples).
    pub(crate) fn announce(
        &mut self,
        control: &crate::services::ControlPublisher,
        state: u32,
        dropped: u32,
    ) -> Result<(), BusError> {
        self.state = state;
        let c = Control::announcement(self.id, std::process::id(), state, dropped);
        control.send_copy(c).map(|_| ()).map_err(|e| BusError::iox("send announcement", e))
    }

    /// Repeats `ready` until the world has taken it (`taken`: the roster arrived; the
    /// control service keeps no history for a world that subscribes late).
    pub(crate) fn housekeep(&self, control: &crate::services::ControlPublisher, taken: bool) {
        if self.state == STATE_READY && !taken {
            // A failure here only delays the announcement to the next slice.
            let _ = control.send_copy(Control::announcement(self.id, std::process::id(), STATE_READY, 0));
        }
    }

    /// Announces `exiting` once, if `ready` went out (on drop of the agent's port).
    pub(crate) fn leave(&mut self, control: &crate::services::ControlPublisher, dropped: u32) {
        if self.state == STATE_READY {
            let _ = self.announce(control, STATE_EXITING, dropped);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Announcements {
        Announcements::new(Fleet { n_ugv: 2, n_uav: 1 })
    }

    #[test]
    fn an_agents_ready_on_its_control_service_registers_the_publisher() {
        let mut t = table();
        let l = t.agent(&Control::announcement(2, 77, STATE_READY, 0), 0xABC).expect("accepted");
        assert_eq!((l.kind, l.pid, l.state), (KIND_UAV, 77, STATE_READY));
        assert_eq!(crate::wire::join_id(l.publishers[0]), 0xABC);
        let r = t.report(false);
        assert_eq!(r.missing_agents, vec![0, 1]);
        assert_eq!(r.agents[2], Some(l));
    }

    #[test]
    fn a_second_live_process_claiming_an_agent_is_dropped_and_counted() {
        let mut t = table();
        let me = std::process::id();
        assert!(t.agent(&Control::announcement(0, me, STATE_READY, 0), 1).is_some());
        // pid 1 (init) is alive: it cannot take agent 0 from this live process
        assert!(t.agent(&Control::announcement(0, 1, STATE_READY, 0), 2).is_none());
        assert_eq!(t.dropped().of(Topic::Control), 1);
        assert_eq!(t.report(false).agents[0].map(|l| crate::wire::join_id(l.publishers[0])), Some(1));
        // the holder's own exiting is taken
        assert!(t.agent(&Control::announcement(0, me, STATE_EXITING, 0), 1).is_some());
        assert_eq!(t.report(false).missing_agents, vec![0, 1, 2]);
    }

    #[test]
    fn impossible_agent_announcements_are_dropped() {
        let mut t = table();
        assert!(t.agent(&Control::announcement(3, 5, STATE_READY, 0), 1).is_none(), "id outside the fleet");
        assert!(t.agent(&Control::announcement(0, 0, STATE_READY, 0), 1).is_none(), "pid 0");
        assert!(t.agent(&Control::announcement(0, 5, 77, 0), 1).is_none(), "unknown state");
        assert!(t.agent(&Control::announcement(0, 5, STATE_ASSIGNING, 0), 1).is_none(), "only the coordinator assigns");
        assert_eq!(t.dropped().of(Topic::Control), 4);
        assert_eq!(t.report(false).missing_agents, vec![0, 1, 2]);
    }
}
