//! # cordon-core
//!
//! The pure model of the switched UGV–UAV cooperative search (the paper in
//! `shared/seeds/`, written out numerically safely in `DESIGN.md` section 2).
//!
//! No I/O, no IPC and no wall clock live here: every function is a plain function of
//! plain data, so the in-process runner and the agent processes call the very same
//! code and produce the same bits.
//!
//! Units: metres, seconds, m/s, m/s^2, unless a doc comment says "scaled" — the
//! navigation functions work in the scaled frame `x^ = x / L` (DESIGN 2).

// `!(x > 0.0)` is deliberate throughout: it rejects NaN along with the out-of-range.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod agreement;
pub mod assignment;
pub mod auction;
pub mod collision;
pub mod coverage;
pub mod flocking;
pub mod frame;
pub mod geometry;
pub mod grid;
pub mod index;
pub mod init;
pub mod metrics;
pub mod model;
pub mod navigation;
pub mod par;
pub mod partition;
pub mod rng;
pub mod scenario;
pub mod sensing;
pub mod switching;
pub mod target;
pub mod testing;

pub use geometry::V2;
