//! # cordon-bench
//!
//! cordon's benchmarks, apart from the production crates (which carry no bench
//! children and no bench argument parser). One binary, `cordon-bench` (also reached as
//! `cordon bench ...`):
//!
//! | command | module |
//! | --- | --- |
//! | `cordon-bench mission [SCENARIO] [--seeds A..B] [--set k=v]...` | [`mission`]: whole missions in process, one after another |
//! | `cordon-bench paper [SCENARIO] [--seed N] [--set k=v]...` | [`paper`]: the mission as real processes (`cordon::launch`), futex vs events, beside the in-process cost and the ping-pong floor |
//! | `cordon-bench latency [--agents 8,41,128,512] [--ticks N] [--out FILE]` | [`latency`]: the synthetic lockstep, broken into hops (markdown + CSV) |
//! | `cordon-bench scale [--sizes 250,1000,4000,10000] [--procs 226,1016] [--ticks 200] [--threads 1] [--json]` | [`scale`]: the tick cost against the fleet size, in process (a child process per size) and as real processes |
//! | `cordon-bench hosts [SCENARIO] [--seed N] [--rounds 3] [--remote SET] [--tls] [--auth] [--set k=v]...` | [`hosts`]: the mission with part of the agents on a second host behind the gateway against all local, alternating |
//! | `cordon-bench live [SCENARIO] [--seed N] [--rounds 3]` | [`live`]: the tick with `cordon run --live` and a Foxglove client reading every channel, against without, alternating |
//! | `cordon-bench realtime [SCENARIO] [--speeds 1,4,16,32,64,128] [--all] [--set k=v]...` | [`realtime`]: the mission on the wall clock at rising speed-ups beside the lockstep: outcome and command ages |
//! | `cordon-bench scale-child ...` (hidden) | [`scale::child`]: one in-process size of `scale` |
//! | `cordon-bench child ROLE ...` (hidden) | [`latency::child`]: the synthetic lockstep's processes and the ping-pong sides |
//!
//! The tests in `tests/` run the binary's children across real processes: both wake-up
//! strategies, with a coordinator, two runs at once, a missing and a killed agent.

#![warn(missing_docs)]

mod error;
pub mod hops;
pub mod hosts;
pub mod latency;
pub mod live;
pub mod mission;
pub mod paper;
pub mod realtime;
pub mod scale;
mod sys;

pub use error::BenchError;

/// Loads a scenario with `--seed` as an override; a bad scenario is [`BenchError::Scenario`].
pub(crate) fn load(path: &std::path::Path, seed: u64, set: &[String]) -> Result<cordon_core::model::Model, BenchError> {
    let mut set = set.to_vec();
    set.push(format!("run.seed={seed}"));
    cordon_bus::args::load_model(path, &set).map_err(|e| BenchError::Scenario(e.to_string()))
}
