//! # cordon-runner
//!
//! Scenario loading from disk ([`load`]) and the in-process mission runner ([`inproc`]).

pub mod inproc;
pub mod load;
