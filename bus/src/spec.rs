//! [`BusSpec`]: what every process of a run must agree on.

use std::time::Duration;

use crate::error::BusError;
use crate::limits::Limits;
use crate::names::RunId;
use crate::wire::Shape;
use cordon_core::frame::Fleet;
use cordon_core::model::Model;

/// How receivers are woken up. Data always travels over iceoryx2 pub/sub; only the
/// wake-up differs. Every process of a run must use the same strategy.
///
/// Measured on this 2-core VM (1 world + 41 agents, ~1 µs of math per agent,
/// tick latency p50 from frame published to last control received; see the crate
/// docs): `Events` 325-350 µs, `Futex` 128-165 µs pinned (190-220 µs with
/// `pin_cores = false`). The world wakes everyone with one `FUTEX_WAKE` instead
/// of one Unix datagram per listener (its fan-out to 42 listeners alone costs
/// ~130 µs of CPU), only the last agent of a tick wakes the world instead of
/// every agent, and with pinning a tick needs one cross-core wake-up per core
/// instead of one per agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WakeStrategy {
    /// Naive baseline: iceoryx2 event services paired with each data service. The
    /// world notifies after each frame (one datagram per listener), the coordinator
    /// after globals, every agent notifies the world after its control.
    /// Receivers block in `Listener::timed_wait` with the remaining time: every
    /// wait has exactly one listener, so a `WaitSet` would only add an epoll
    /// layer (and its guards borrow the listener, which a port cannot hold).
    Events,
    /// Futex words in a small shared page (`/dev/shm/cordon.RUN.tick`): one
    /// `FUTEX_WAKE(all)` per frame, the last finisher of a tick wakes the world.
    #[default]
    Futex,
}

impl WakeStrategy {
    /// `"events"` / `"futex"`.
    pub fn as_str(self) -> &'static str {
        match self {
            WakeStrategy::Events => "events",
            WakeStrategy::Futex => "futex",
        }
    }
}

impl core::fmt::Display for WakeStrategy {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl core::str::FromStr for WakeStrategy {
    type Err = BusError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "events" => Ok(WakeStrategy::Events),
            "futex" => Ok(WakeStrategy::Futex),
            _ => Err(BusError::InvalidSize {
                what: "wake strategy",
                detail: format!("{s:?} is neither \"events\" nor \"futex\""),
            }),
        }
    }
}

/// Default length of one sleep inside a bounded wait. Every wait re-checks its
/// data, its deadline and does housekeeping (delivering lifecycle / goals history
/// to late subscribers, an agent's repeated `ready`) at least this often. Large fleets
/// sleep longer (100 us per agent, `slice_for`).
pub const DEFAULT_SLICE: Duration = Duration::from_millis(20);

/// The slice of a run of `n` agents: [`DEFAULT_SLICE`], or 100 us per agent when that
/// is longer. A tick of N processes on a few cores lasts about N times the per-process
/// cost of a tick (docs/benchmarks.md, "Scale"); a slice shorter than the tick wakes
/// every waiting process once more per slice for nothing (the data it waits for is
/// signalled on the futex page anyway), and those wake-ups made the tick longer still.
pub fn slice_for(n: u32) -> Duration {
    DEFAULT_SLICE.max(Duration::from_micros(100) * n)
}

/// Default time budget for creating ports while other processes create the same
/// services concurrently.
pub const DEFAULT_SETUP_TIMEOUT: Duration = Duration::from_secs(20);

/// Default bound of the world's spin ([`BusSpec::world_spin`]).
pub const DEFAULT_WORLD_SPIN: Duration = Duration::from_millis(2);

/// Everything every process of one run must agree on.
#[derive(Debug, Clone, PartialEq)]
pub struct BusSpec {
    /// The run id (prefix of every name).
    pub run: RunId,
    /// Limits derived from `(n_ugv, n_uav)`.
    pub limits: Limits,
    /// Wake-up strategy.
    pub strategy: WakeStrategy,
    /// Longest single sleep inside a bounded wait ([`DEFAULT_SLICE`]).
    pub slice: Duration,
    /// Budget for opening/creating services ([`DEFAULT_SETUP_TIMEOUT`]).
    pub setup_timeout: Duration,
    /// `Futex` only: pin agents round-robin to the allowed CPUs and fan wake-ups
    /// out per core (see `pinning.rs`). Decided by whoever creates the futex page;
    /// all processes follow the page. Default: on.
    pub pin_cores: bool,
    /// `Futex` with pinning only: how long the world may spin per tick once
    /// every agent of its own core has answered ([`DEFAULT_WORLD_SPIN`]).
    pub world_spin: Duration,
    /// What every sample must fit (fleet, columns).
    pub shape: Shape,
    /// The world relays the agents' neighbour messages (`Model::messages`).
    pub messages: bool,
}

impl BusSpec {
    /// Validates the run id and computes the limits, for a run of `n_ugv + n_uav`
    /// vehicles whose frames sweep `columns` columns.
    pub fn new(run_id: &str, n_ugv: u32, n_uav: u32, columns: u32, strategy: WakeStrategy) -> Result<Self, BusError> {
        Ok(BusSpec {
            run: RunId::new(run_id)?,
            limits: Limits::new(n_ugv, n_uav)?,
            strategy,
            slice: slice_for(n_ugv.saturating_add(n_uav)),
            setup_timeout: DEFAULT_SETUP_TIMEOUT,
            pin_cores: true,
            world_spin: DEFAULT_WORLD_SPIN,
            shape: Shape { fleet: Fleet { n_ugv: n_ugv as usize, n_uav: n_uav as usize }, columns },
            messages: false,
        })
    }

    /// The spec of a run of `model`.
    pub fn for_model(run_id: &str, model: &Model, strategy: WakeStrategy) -> Result<Self, BusError> {
        let s = Shape::of(model);
        let spec = Self::new(run_id, s.fleet.n_ugv as u32, s.fleet.n_uav as u32, s.columns, strategy)?;
        Ok(BusSpec { messages: model.messages(), ..spec })
    }

    /// `n_ugv + n_uav`.
    pub fn n_agents(&self) -> u32 {
        self.limits.n_agents()
    }

    /// Opens (or creates) the run's futex page; the creator records the CPUs to
    /// pin to if [`BusSpec::pin_cores`].
    pub(crate) fn open_tick_page(&self) -> Result<crate::futex::TickPage, BusError> {
        let cpus = if self.pin_cores { crate::pinning::allowed_cpus(crate::futex::MAX_CORES) } else { Vec::new() };
        crate::futex::TickPage::open_or_create(&self.run, self.n_agents(), &cpus, self.setup_timeout)
    }
}
