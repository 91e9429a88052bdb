//! `ugv.assignment = "auction"` across processes: the UGV agents assign the guard
//! points among themselves ([`protocol`]) over the `auction` service ([`port`]); the
//! algorithm and its bound are `cordon_core::auction`.

pub mod port;
pub mod protocol;

pub use port::{AuctionPort, AuctionRound};
pub use protocol::{agent_port, agree_on_goals, observer_port, relay, AuctionError, AuctionStats, GENERATION};
