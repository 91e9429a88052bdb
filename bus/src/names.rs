//! Names of everything a run creates, all derived from the run id.
//!
//! * iceoryx2 service names: `cordon/RUN/<topic>` ([`service_name`]),
//! * iceoryx2 node names: `cordon/RUN/<role>` ([`node_name`]),
//! * the iceoryx2 *domain* (config `global.prefix`, the first characters of every
//!   file iceoryx2 creates in `/dev/shm`, its iceoryx2 root included): `cordon.RUN.`
//!   ([`RunId::domain_prefix`]),
//! * the futex page: `/cordon.RUN.tick` → `/dev/shm/cordon.RUN.tick`
//!   ([`RunId::tick_page_name`]).
//!
//! The domain prefix uses `.` as separator, a character a run id cannot contain,
//! so the prefix of run `a` (`cordon.a.`) is never a prefix of the files of run
//! `a_b` (`cordon.a_b.`): a glob over one run's files never touches another run.

use crate::error::BusError;

/// Maximum length of a run id.
pub const MAX_RUN_ID_LEN: usize = 40;

/// A validated run id: `[A-Za-z0-9_-]{1,40}`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunId(String);

impl RunId {
    /// Validates `s`.
    pub fn new(s: &str) -> Result<Self, BusError> {
        let reject = |reason| Err(BusError::InvalidRunId { run_id: s.chars().take(64).collect(), reason });
        if s.is_empty() {
            return reject("it is empty");
        }
        if s.len() > MAX_RUN_ID_LEN {
            return reject("it is longer than 40 characters");
        }
        if !s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-') {
            return reject("it contains a character other than A-Z a-z 0-9 _ -");
        }
        Ok(RunId(s.to_owned()))
    }

    /// The run id as given.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Prefix of every iceoryx2 file of this run (iceoryx2 config `global.prefix`).
    pub fn domain_prefix(&self) -> String {
        format!("cordon.{}.", self.0)
    }

    /// POSIX shm name of the futex page (`shm_open` argument, leading `/`).
    pub fn tick_page_name(&self) -> String {
        format!("/cordon.{}.tick", self.0)
    }
}

impl core::fmt::Display for RunId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl core::str::FromStr for RunId {
    type Err = BusError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RunId::new(s)
    }
}

/// The services of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// pub/sub world → everyone: `[VehicleState]` + `FrameHeader`.
    Frame,
    /// pub/sub coordinator → agents (and world): `Globals`.
    Globals,
    /// pub/sub agents → world: `Control`.
    Control,
    /// pub/sub coordinator → agents: `[[f64; 2]]` + `GoalsHeader`.
    Goals,
    /// pub/sub everyone → world/launcher: `Lifecycle`.
    Lifecycle,
    /// pub/sub world → everyone, once: `Roster` (who may publish frames, globals, goals).
    Roster,
    /// event: world → coordinator + agents, "a frame was published" (Events strategy).
    FrameEvent,
    /// event: coordinator → agents, "globals were published" (Events strategy).
    GlobalsEvent,
    /// event: agents + coordinator → world, "my control / globals are published"
    /// (Events strategy; also carries the dead-notifier event).
    WorldEvent,
    /// pub/sub UGV agents → UGV agents + coordinator: `AuctionMsg` (auction assignment).
    Auction,
    /// event: UGV agent → UGV agents, "a round of the auction is complete" (either strategy).
    AuctionEvent,
    /// pub/sub world → agents: `[[f64; 8]]` + `MessagesHeader`, the agents' neighbour
    /// messages relayed with each frame (only in a run with `comm.messages`).
    Messages,
}

impl Topic {
    /// Every topic, in creation order.
    pub const ALL: [Topic; 12] = [
        Topic::Frame,
        Topic::Globals,
        Topic::Control,
        Topic::Goals,
        Topic::Lifecycle,
        Topic::Roster,
        Topic::FrameEvent,
        Topic::GlobalsEvent,
        Topic::WorldEvent,
        Topic::Auction,
        Topic::AuctionEvent,
        Topic::Messages,
    ];

    /// Last component of the service name.
    pub fn suffix(self) -> &'static str {
        match self {
            Topic::Frame => "frame",
            Topic::Globals => "globals",
            Topic::Control => "control",
            Topic::Goals => "goals",
            Topic::Lifecycle => "lifecycle",
            Topic::Roster => "roster",
            Topic::FrameEvent => "frame.ev",
            Topic::GlobalsEvent => "globals.ev",
            Topic::WorldEvent => "world.ev",
            Topic::Auction => "auction",
            Topic::AuctionEvent => "auction.ev",
            Topic::Messages => "messages",
        }
    }
}

/// `cordon/RUN/<topic>`.
pub fn service_name(run: &RunId, topic: Topic) -> String {
    format!("cordon/{}/{}", run.0, topic.suffix())
}

/// Agents per `control` service. iceoryx2 0.10's `Subscriber::receive` scans its
/// publisher connections from the first on every call, so one service of N
/// publishers costs the world O(N) per control and O(N^2) per tick (13 % of all CPU
/// of a 1,018-process run, docs/benchmarks.md "Scale"); shards of 64 publishers
/// make it O(64 N).
pub const CONTROL_SHARD: usize = 64;

/// The control shard of agent number `id`.
pub fn control_shard(id: usize) -> usize {
    id / CONTROL_SHARD
}

/// Number of control shards of `n` agents.
pub fn control_shards(n: usize) -> usize {
    n.div_ceil(CONTROL_SHARD).max(1)
}

/// The service of control shard `k`: `cordon/RUN/control.K`.
pub fn control_service_name(run: &RunId, k: usize) -> String {
    format!("{}.{k}", service_name(run, Topic::Control))
}

/// The role of a process, used for node names and lifecycle kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The world (one per run).
    World,
    /// The coordinator (one per run).
    Coordinator,
    /// Agent `id`.
    Agent(u32),
    /// The auction port of UGV agent `id` (its own node, see `auction.rs`).
    Auction(u32),
    /// A passive observer (launcher waiting for ready, recorder, ...).
    Observer,
    /// The short-lived node `remove_run` uses.
    Cleaner,
    /// Node `k` of a host's gateway (`crate::relay`: 0 frames, 1 globals, 2 controls).
    Gateway(u32),
}

/// `cordon/RUN/world`, `cordon/RUN/agent/7`, ...
pub fn node_name(run: &RunId, role: Role) -> String {
    match role {
        Role::World => format!("cordon/{}/world", run.0),
        Role::Coordinator => format!("cordon/{}/coordinator", run.0),
        Role::Agent(id) => format!("cordon/{}/agent/{id}", run.0),
        Role::Auction(id) => format!("cordon/{}/auction/{id}", run.0),
        Role::Observer => format!("cordon/{}/observer/{}", run.0, std::process::id()),
        Role::Cleaner => format!("cordon/{}/cleaner/{}", run.0, std::process::id()),
        Role::Gateway(k) => format!("cordon/{}/gateway/{k}", run.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_run_ids() {
        for s in ["a", "run-1", "A_b-C_9", &"x".repeat(40)] {
            assert_eq!(RunId::new(s).unwrap().as_str(), s);
        }
    }

    #[test]
    fn invalid_run_ids() {
        for s in ["", "a/b", "a.b", "a b", "ü", "a\0", &"x".repeat(41)] {
            let e = RunId::new(s).unwrap_err();
            assert!(matches!(e, BusError::InvalidRunId { .. }), "{s:?}");
            assert!(e.to_string().contains("invalid run id"), "{e}");
        }
    }

    #[test]
    fn names() {
        let r = RunId::new("r1").unwrap();
        assert_eq!(service_name(&r, Topic::Frame), "cordon/r1/frame");
        assert_eq!(service_name(&r, Topic::WorldEvent), "cordon/r1/world.ev");
        assert_eq!(node_name(&r, Role::Agent(7)), "cordon/r1/agent/7");
        assert_eq!(node_name(&r, Role::Auction(7)), "cordon/r1/auction/7");
        assert_eq!(service_name(&r, Topic::Auction), "cordon/r1/auction");
        assert_eq!(r.domain_prefix(), "cordon.r1.");
        assert_eq!(control_service_name(&r, 3), "cordon/r1/control.3");
        assert_eq!((control_shard(63), control_shard(64), control_shards(64), control_shards(65)), (0, 1, 1, 2));
        assert_eq!(r.tick_page_name(), "/cordon.r1.tick");
        for t in Topic::ALL {
            assert!(service_name(&r, t).starts_with("cordon/r1/"));
        }
    }

    #[test]
    fn prefixes_of_different_runs_do_not_nest() {
        let a = RunId::new("a").unwrap();
        let ab = RunId::new("a_b").unwrap();
        assert!(!ab.domain_prefix().starts_with(&a.domain_prefix()));
        assert!(!ab.tick_page_name().starts_with(&a.domain_prefix()));
    }
}
