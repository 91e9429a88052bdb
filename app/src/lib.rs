//! # cordon (the app)
//!
//! The ways to fly a mission, around the role steps of `cordon-world`,
//! `cordon-coordinator` and `cordon-agent`: [`inproc`] runs every role in this one
//! process in the order of the lockstep; [`launch`] starts them as separate processes
//! and makes sure nothing is left; [`sweep`] runs many seeds in process on every core,
//! [`shard`] a slice of them on one machine of a cluster and merges the slices.
//! The `cordon` binary (`main.rs`) is the command line over these.

pub mod error;
mod foreign;
pub mod inproc;
pub mod join;
pub mod launch;
pub mod malloc;
pub mod replay;
pub mod shard;
pub mod sweep;
