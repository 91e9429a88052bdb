//! The relay between two hosts of one run (`cordon-gateway`, docs/hosts.md).
//!
//! The world, the coordinator and the agents stay plain processes of their host's
//! iceoryx2 domain; a gateway per host moves samples between the domains as bytes
//! ([`codec`]) over a transport this crate does not know (the gateway's Zenoh
//! session). The lockstep protocol is unchanged.
//!
//! ```text
//! host 1 (world, coordinator, local agents)        host 2 (remote agents only)
//!   HomeReader(Frames):  messages, frame  ──────►  AwayWriter: re-published, futex/events
//!   HomeReader(Globals): goals, globals   ──────►            wake-ups of a world
//!   HomeWriter: controls, lifecycle       ◄──────  AwayReader: one batch of controls per
//!               (stand-in publishers, the                   tick, lifecycle changes
//!                gateway's pid)
//! ```
//!
//! Registration across hosts (`roster.rs`), the rule made explicit:
//! * host 1: the home gateway *is*, for the world, the process of every remote agent: it
//!   announces their `ready` / `exiting` with its own pid through its own control
//!   publisher per agent (which that registers).
//!   The world accepts a remote agent's control only from that publisher and loses the
//!   agent when that pid dies. The home gateway relays only samples of the publishers
//!   the world's roster names.
//! * host 2: the away gateway holds the world's place: it creates the roster there and
//!   names its own publishers; it accepts a local agent's control only from the
//!   publisher that agent registered in its ready announcement.
//!
//! The auction assignment (`ugv.assignment = "auction"`) is not relayed: its UGV agents
//! talk to each other directly; a run that splits them across hosts is refused.

pub mod away;
pub mod codec;
pub mod endpoint;
pub mod foreign;
pub mod home;
pub mod hops;
pub mod security;
pub mod split;

pub use away::{AwayReader, AwayWriter, Relayed};
pub use codec::{fingerprint, CodecError};
pub use endpoint::{parse_endpoint, Transport};
pub use home::{HomeReader, HomeWriter, Stream};
pub use security::{JoinSecurity, ListenSecurity};
pub use split::AgentSet;
