//! The process main loops of a multi-process run (DESIGN 3). Each is the whole life of
//! one OS process: open its iceoryx2 port, announce ready, then run the lockstep
//! calling exactly the role step the in-process runner calls.

pub mod agent;
pub mod auction;
pub mod coordinator;
pub mod world;

use std::time::Duration;

/// How long a process waits for its first frame (every process must come up first).
pub const STARTUP: Duration = Duration::from_secs(60);
/// Silence after which an agent or the coordinator decides the world is gone even though
/// its process still exists (a dead world is seen at once through its pid). Longer than
/// any tick the world may legitimately spend waiting for a hung agent.
pub const WORLD_SILENCE: Duration = Duration::from_secs(60);
/// How often a waiting agent or coordinator checks that the world process lives.
pub const WORLD_CHECK: Duration = Duration::from_millis(250);

/// Wait for the next frame in `WORLD_CHECK` slices, giving up after `total` or as soon
/// as the world's process (when its pid is known) is gone: every process of a run
/// exits by itself within ~0.25 s of a dead world.
pub fn wait_frame<P>(
    mut wait: impl FnMut(std::time::Instant) -> Result<P, cordon_bus::BusError>,
    world_pid: Option<u32>,
    total: Duration,
    me: &str,
) -> Result<Option<P>, String> {
    let end = std::time::Instant::now() + total;
    loop {
        let slice_end = (std::time::Instant::now() + WORLD_CHECK).min(end);
        match wait(slice_end) {
            Ok(v) => return Ok(Some(v)),
            Err(cordon_bus::BusError::Stopped) => return Ok(None),
            Err(e) if e.is_timeout() => {
                if let Some(pid) = world_pid {
                    if !crate::signals::alive(pid) {
                        return Err(format!("{me}: the world (pid {pid}) is gone"));
                    }
                }
                if std::time::Instant::now() >= end {
                    return Err(format!("{me}: no frame from the world for {} s", total.as_secs()));
                }
            }
            Err(e) => return Err(format!("{me}: {e}")),
        }
    }
}
