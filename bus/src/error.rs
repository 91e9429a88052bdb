//! The one error type of the bus.
//!
//! Nothing that comes from another process is `unwrap()`ed: every failure of
//! iceoryx2, of the futex page or of a peer (timeout, stale data) becomes a
//! [`BusError`]. A wait that runs into its deadline is [`BusError::Timeout`] — a
//! typed result the caller is expected to handle, never a panic. Samples that fail
//! validation are not errors: the receiver drops and counts them ([`crate::Dropped`]).

use std::time::Duration;

/// Everything that can go wrong on the bus.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BusError {
    /// The run id does not match `[A-Za-z0-9_-]{1,40}`.
    #[error("invalid run id {run_id:?}: {reason} (expected [A-Za-z0-9_-]{{1,40}})")]
    InvalidRunId {
        /// The rejected run id (possibly truncated for display).
        run_id: String,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// A size or count is out of the supported range (vehicle count, slice length, id).
    #[error("invalid {what}: {detail}")]
    InvalidSize {
        /// What was checked.
        what: &'static str,
        /// Human readable detail.
        detail: String,
    },
    /// An iceoryx2 call failed (the decision to retry is taken on the typed error
    /// before it becomes this; `detail` is for people).
    #[error("iceoryx2: {op} failed: {detail}")]
    Iceoryx {
        /// What the bus tried to do (contains the service or node name when known).
        op: String,
        /// The iceoryx2 error, `Debug`-formatted.
        detail: String,
    },
    /// A run's iceoryx2 files belong to another user: fatal at once.
    #[error(
        "permission denied on the iceoryx2 service {service} (files under {dir}): run every process of a run \
         as the same user, or remove the stale files with `cordon clean` as their owner"
    )]
    Permission {
        /// The service name.
        service: String,
        /// The directory of iceoryx2's service files.
        dir: String,
    },
    /// A libc call on the futex page failed.
    #[error("tick page: {op} failed: {}", std::io::Error::from_raw_os_error(*.errno))]
    TickPage {
        /// The failing operation.
        op: &'static str,
        /// `errno` of the failure.
        errno: i32,
    },
    /// A bounded wait reached its deadline.
    #[error("timed out after {waited:?} waiting for {what}")]
    Timeout {
        /// What was awaited (`"frame"`, `"globals"`, `"goals"`, ...).
        what: &'static str,
        /// How long the call waited.
        waited: Duration,
    },
    /// While waiting for data of tick `wanted`, data of a newer tick arrived: the
    /// caller fell behind and should go back to `wait_frame`.
    #[error("waiting for {what} of tick {wanted}, but tick {newest} already arrived")]
    Superseded {
        /// What was awaited.
        what: &'static str,
        /// The tick the caller asked for.
        wanted: u64,
        /// The newest tick seen.
        newest: u64,
    },
    /// The world published the stop frame while the caller waited for something else.
    #[error("the run was stopped by the world")]
    Stopped,
    /// `remove_run` refused to remove resources because processes of the run are alive.
    #[error("run {run_id:?} still has {} alive process(es): {pids:?}", .pids.len())]
    RunStillAlive {
        /// The run id.
        run_id: String,
        /// Process ids of the alive iceoryx2 nodes of the run.
        pids: Vec<u32>,
    },
    /// A filesystem operation of the cleanup failed.
    #[error("{op}: {detail}")]
    Io {
        /// The failing operation and path.
        op: String,
        /// The `std::io::Error`, formatted.
        detail: String,
    },
}

impl BusError {
    /// Wraps any iceoryx2 error (they are all `Debug`).
    pub(crate) fn iox(op: impl Into<String>, e: impl std::fmt::Debug) -> Self {
        BusError::Iceoryx { op: op.into(), detail: format!("{e:?}") }
    }

    /// Wraps the current `errno` of a failed libc call.
    pub(crate) fn errno(op: &'static str) -> Self {
        BusError::TickPage { op, errno: std::io::Error::last_os_error().raw_os_error().unwrap_or(0) }
    }

    /// Wraps an `std::io::Error`.
    pub(crate) fn io(op: impl Into<String>, e: &std::io::Error) -> Self {
        BusError::Io { op: op.into(), detail: e.to_string() }
    }

    /// True for [`BusError::Timeout`].
    pub fn is_timeout(&self) -> bool {
        matches!(self, BusError::Timeout { .. })
    }
}

/// Result alias of the crate.
pub type BusResult<T> = Result<T, BusError>;
