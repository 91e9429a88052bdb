//! `cordon-bus`: the one crate that owns cordon's iceoryx2 transport.
//!
//! * [`wire`]: the `#[repr(C)]` payloads; [`names`]: run id, service / node /
//!   file names; [`limits`]: every iceoryx2 limit derived from `(n_ugv, n_uav)`.
//! * Role ports for the lockstep tick protocol: [`WorldPort`],
//!   [`CoordinatorPort`], [`AgentPort`], plus [`LifecycleWatch`] (the world's and the
//!   coordinator's announcements) for a launcher;
//!   [`AuctionPort`] for the UGV agents' auction assignment (`auction.rs`).
//! * Two wake-up strategies behind [`WakeStrategy`] (`Events`, `Futex`).
//! * Dead nodes and cleanup: [`cleanup_dead_nodes`], [`remove_run`],
//!   [`run_leftovers`].
//!
//! # The lockstep
//!
//! ```text
//! world:        publish_frame(t) ─────────────────────────────► collect(t, alive, need_globals, deadline)
//! coordinator:     wait_frame ─► publish_globals(t) ─┐
//! agent i:         wait_frame ─► [wait_globals(t)] ─► compute ─► publish_control(t)
//! ```
//! Every process builds the same [`BusSpec`] (run id, `n_ugv`, `n_uav`, strategy)
//! and may start in any order: services are `open_or_create`d with identical
//! limits. Each process creates its port, calls `announce_ready`, and the world
//! waits with [`WorldPort::wait_ready`] (which names the missing ones) before
//! frame 0. Every wait takes a deadline and returns [`BusError::Timeout`] rather
//! than blocking forever; `collect` returns the ids that did not answer. The stop
//! frame ([`WorldPort::publish_stop`]) ends every receiver.
//!
//! Isolation: service names are `cordon/RUN/...` *and* each run is its own
//! iceoryx2 domain (config prefix `cordon.RUN.`, see [`bus_config`]), so two runs
//! never see each other's services or nodes, and dead-node scans only look at
//! the run's own nodes.
//!
//! # Measured tick latency
//!
//! `cordon bench latency --agents 41 --local` (the benchmarks live in `bench/`,
//! crate `cordon-bench`) — 1 world + 41 agent processes, 5000 ticks after 200
//! warm-up ticks, ~1 µs of math per agent, no coordinator; latency measured by the
//! world from just before `publish_frame` to the end of `collect`. This 2-core VM's steal time
//! varies from run to run, and other builds share it: compare rows of one run
//! only. Ranges over six runs (the upper ends with a concurrent build):
//!
//! | strategy                        | p50 µs  | p99 µs  | max µs      |
//! |---------------------------------|---------|---------|-------------|
//! | `Events`                        | 326-473 | 520-750 | 5000-8100   |
//! | `Futex`, `pin_cores = false`    | 191-222 | 350-515 | 3900-7000   |
//! | `Futex` (default: pinned)       | 128-165 | 248-455 | 1000-5100   |
//!
//! Without `--local` (a coordinator publishes globals, agents wait for them;
//! measured on a loaded host): `Events` ~460 µs, `Futex` ~225 µs p50. 1024 agents (`--agents 1024`, 2
//! cores): all ready after ~8-10 s, `Events` ~33 ms, `Futex` ~20 ms per tick.
//! The floor, a ping-pong between two processes: iceoryx2 event ~6.5 µs round
//! trip on one core, futex ~2.4 µs; across cores both ~65-80 µs (an idle vCPU
//! must be woken by the host — hence the per-core fan-out, see
//! [`BusSpec::pin_cores`]).
//!
//! # iceoryx2 0.10 facts this crate relies on
//! * pub/sub has no wake-up; history is pushed by the *publisher* (on `send` /
//!   `update_connections`), never pulled by a late subscriber.
//! * `open_or_create` fails transiently while another process creates the same
//!   service; we retry (see `services.rs`).
//! * Default limits are tiny; a publisher's segment is
//!   `max_subscribers * (buffer + borrowed) + history + loaned` samples.
//! * Automatic dead-node scans (three config flags) make start-up quadratic;
//!   they are off, [`cleanup_dead_nodes`] is explicit.

#![warn(missing_docs)]

#[cfg(test)]
#[macro_use]
mod protocol_doc;

mod agent;
pub mod args;
pub mod auction;
mod cleanup;
pub mod clock;
mod coordinator;
pub mod deadlines;
mod domain;
mod dropped;
mod error;
mod frame;
mod futex;
mod goals;
mod lifecycle;
pub mod limits;
mod messages;
pub mod names;
mod pinning;
pub mod process;
pub mod relay;
#[cfg(feature = "rogue")]
#[allow(missing_docs)]
pub mod rogue;
mod roster;
mod services;
mod spec;
mod wait;
pub mod wire;
mod world;

pub use agent::AgentPort;
pub use auction::{AuctionPort, AuctionRound};
pub use cleanup::{
    cleanup_dead_nodes, list_nodes, remove_run, run_leftovers, DeadNode, NodeInfo, RemoveReport, SHM_DIR,
};
pub use coordinator::CoordinatorPort;
pub use deadlines::Deadlines;
pub use domain::{bus_config, IOX_ROOT};
pub use dropped::{Dropped, Why};
pub use error::{BusError, BusResult};
pub use frame::{FrameMsg, FrameView};
pub use futex::remove_tick_page;
pub use lifecycle::{LifecycleWatch, ReadyReport};
pub use limits::{Limits, MAX_AGENTS};
pub use names::{RunId, Topic};
pub use spec::{BusSpec, WakeStrategy, DEFAULT_SETUP_TIMEOUT, DEFAULT_SLICE, DEFAULT_WORLD_SPIN};
pub use wire::{AuctionMsg, Shape, WireError};
pub use world::{Collected, WorldPort};
