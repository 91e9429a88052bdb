//! The bounded wait loop shared by every receiver.

use std::time::{Duration, Instant};

use crate::error::BusError;

/// Repeats `token → poll → sleep(token, slice)` until `poll` yields a value or
/// the deadline passes ([`BusError::Timeout`]).
///
/// `token` is read *before* `poll` drains pub/sub, and `sleep` only sleeps while
/// the wake-up word still equals it: a publication between `poll` and `sleep`
/// cannot be missed. Each sleep lasts at most `slice`.
pub(crate) fn bounded<T>(
    what: &'static str,
    deadline: Instant,
    slice: Duration,
    mut token: impl FnMut() -> u32,
    mut poll: impl FnMut() -> Result<Option<T>, BusError>,
    mut sleep: impl FnMut(u32, Duration) -> Result<(), BusError>,
) -> Result<T, BusError> {
    let start = Instant::now();
    loop {
        let seen = token();
        if let Some(v) = poll()? {
            return Ok(v);
        }
        let now = Instant::now();
        if now >= deadline {
            return Err(BusError::Timeout { what, waited: now - start });
        }
        sleep(seen, slice.min(deadline - now))?;
    }
}
