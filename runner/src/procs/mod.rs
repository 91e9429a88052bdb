//! The process main loops of a multi-process run (DESIGN 3). Each is the whole life of
//! one OS process: open its iceoryx2 port, announce ready, then run the lockstep
//! calling exactly the role step the in-process runner calls.

pub mod agent;
pub mod coordinator;
pub mod world;

use std::time::Duration;

/// How long a process waits for its first frame (every process must come up first).
pub const STARTUP: Duration = Duration::from_secs(60);
/// Silence after which an agent or the coordinator decides the world is gone.
pub const WORLD_SILENCE: Duration = Duration::from_secs(10);
