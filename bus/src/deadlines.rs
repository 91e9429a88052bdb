//! Every deadline of a run, in one place, with the same defaults whether a process is
//! started by `cordon run` or by hand (scripts/launch.sh). Waits are always bounded;
//! what a deadline means when it passes is written beside it.

use std::time::Duration;

/// The deadlines of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deadlines {
    /// A live agent that sends no control for this long in one tick is lost as hung
    /// (a dead one is lost as soon as its pid is gone). Tick 0 counts from the moment
    /// the coordinator's globals arrive: the assignment before it may take as long as
    /// it needs while the coordinator lives and says so (`STATE_ASSIGNING`).
    pub tick: Duration,
    /// Every process must announce ready within this after the world started waiting;
    /// the error names who did not.
    pub ready: Duration,
    /// An agent or the coordinator gives up on a world that is alive (by pid) but sends
    /// nothing for this long; longer than any tick the world may spend on a hung agent.
    pub world_silence: Duration,
    /// How often a waiting process checks the pids of the peers it waits for.
    pub liveness: Duration,
    /// How long the world waits in one slice for missing controls before it checks the
    /// missing agents' pids.
    pub world_slice: Duration,
    /// A UGV agent gives up an auction round that gets no answer from some agent for
    /// this long (that agent is gone).
    pub auction_round: Duration,
    /// How long the launcher lets the processes leave after the world's exit before it
    /// sends SIGTERM (then SIGKILL after a second more), for a run of up to 200
    /// processes; [`grace_for`] adds to it with the fleet.
    pub grace: Duration,
}

/// The grace after the world's exit for a run of `processes` processes, from the base
/// grace of up to 200: each leaving process removes its iceoryx2 files, and iceoryx2 lists
/// /dev/shm for every removal, so leaving takes longer the more processes there are; a
/// process killed in the middle of it leaves its files for the launcher's cleanup, which
/// costs the same again per file (docs/benchmarks.md section 5, 2,970 processes).
pub fn grace_for(base: Duration, processes: usize) -> Duration {
    base + Duration::from_millis(5) * processes.saturating_sub(200) as u32
}

impl Default for Deadlines {
    fn default() -> Self {
        Deadlines {
            tick: Duration::from_millis(2000),
            ready: Duration::from_secs(60),
            world_silence: Duration::from_secs(60),
            liveness: Duration::from_millis(250),
            world_slice: Duration::from_millis(100),
            auction_round: Duration::from_secs(60),
            grace: Duration::from_secs(2),
        }
    }
}

/// The deadlines a user may set on the command line (`cordon run`, `cordon-world`).
#[derive(Debug, Clone, clap::Args)]
pub struct DeadlineArgs {
    /// How long the world waits for a live but silent agent before it is lost as hung, ms.
    #[arg(long, default_value_t = Deadlines::default().tick.as_millis() as u64)]
    pub tick_deadline_ms: u64,
    /// How long the world waits for every process to come up, s.
    #[arg(long, default_value_t = Deadlines::default().ready.as_secs())]
    pub ready_timeout_s: u64,
}

impl DeadlineArgs {
    /// The deadlines with these overrides.
    pub fn deadlines(&self) -> Deadlines {
        Deadlines {
            tick: Duration::from_millis(self.tick_deadline_ms),
            ready: Duration::from_secs(self.ready_timeout_s),
            ..Deadlines::default()
        }
    }

    /// The same flags, to pass on to a `cordon-world` child.
    pub fn to_args(&self) -> Vec<String> {
        vec![
            "--tick-deadline-ms".into(),
            self.tick_deadline_ms.to_string(),
            "--ready-timeout-s".into(),
            self.ready_timeout_s.to_string(),
        ]
    }
}
