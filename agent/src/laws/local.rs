//! `local`: the paper's laws on the agent's own data only, whatever `comm.nav` says —
//! exactly `paper` with `comm.nav = "local"` (DESIGN 2.2 "Decentralised variant"):
//! gamma_i = |x^_i - x^_di|^2 and B_i = 2 sum_{j in N_i} ln beta~_ij in place of the
//! global (gamma, B); UAVs follow frame(t)'s phase. It reaches the go in few seeds
//! (docs/experiments.md); `dnf` is the decentralised law that works.

use super::paper::{local_ugv, local_uav};
use super::{Law, Spec};

pub const LAWS: &[Law] = &[
    Law::Ugv(Spec { name: "local", keys: &[], messages: false, make: local_ugv }),
    Law::Uav(Spec { name: "local", keys: &[], messages: false, make: local_uav }),
];
