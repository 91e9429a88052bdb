//! # cordon-runner
//!
//! The ways to fly a mission: [`load`] reads a scenario file; [`inproc`] runs every
//! role in one process; [`procs`] holds the main loops of the world, coordinator and
//! agent processes; [`wire`] converts core data to and from the iceoryx2 payloads.

pub mod inproc;
pub mod launch;
pub mod load;
pub mod procs;
pub mod signals;
pub mod sweep;
pub mod wire;
