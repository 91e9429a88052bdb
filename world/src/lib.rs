//! # cordon-world
//!
//! The world's per-tick step (DESIGN 3): integrate `xdot = u` (UGVs) and `yddot = w`
//! (UAVs, only from the go on), move the target, run the sensors, keep the metrics.
//! The `cordon-world` process ([`node`]) and the in-process runner both call
//! [`World::step`].

pub mod node;
mod realtime;
pub mod world;

pub use cordon_core::metrics::{Detection, Fault, Metrics};
pub use world::{Controls, World};
