//! The one error type of the benchmarks.

use cordon_bus::BusError;

/// What can stop a benchmark. [`BenchError::is_input`] tells bad input (exit code 2)
/// from a failed measurement (exit code 1).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BenchError {
    /// A bad command-line value (`--seeds`, `--agents`, a run prefix that makes no run id).
    #[error("{arg} {value:?}: {detail}")]
    Arg {
        /// The option.
        arg: &'static str,
        /// What was given.
        value: String,
        /// What is allowed.
        detail: String,
    },
    /// The scenario file (or a `--set`) is not valid; the message names file and key.
    #[error("{0}")]
    Scenario(String),
    /// A mission of the scenario failed in process.
    #[error("seed {seed}: {detail}")]
    Mission {
        /// The seed of the mission.
        seed: u64,
        /// Why.
        detail: String,
    },
    /// A multi-process run of the scenario failed.
    #[error("{strategy} run: {detail}")]
    Launch {
        /// The wake-up strategy of the run.
        strategy: &'static str,
        /// Why (the launcher names the process).
        detail: String,
    },
    /// The bus failed (run id, ports, cleanup).
    #[error(transparent)]
    Bus(#[from] BusError),
    /// An iceoryx2 call of a ping-pong failed.
    #[error("iceoryx2: {op}: {detail}")]
    Iceoryx {
        /// What was tried.
        op: &'static str,
        /// The iceoryx2 error, `Debug`-formatted.
        detail: String,
    },
    /// A file, a shared-memory object or a child process.
    #[error("{op}: {detail}")]
    Io {
        /// The operation and its path.
        op: String,
        /// The `std::io::Error`, formatted.
        detail: String,
    },
    /// The world gave up waiting for the other processes of its lockstep.
    #[error("not every process came up: {0}")]
    NotReady(String),
    /// A ping-pong peer did not answer in time.
    #[error("{0}")]
    Timeout(&'static str),
}

impl BenchError {
    /// True for bad input (exit code 2).
    pub fn is_input(&self) -> bool {
        matches!(self, BenchError::Arg { .. } | BenchError::Scenario(_))
    }

    pub(crate) fn io(op: impl Into<String>, e: &std::io::Error) -> Self {
        BenchError::Io { op: op.into(), detail: e.to_string() }
    }

    pub(crate) fn iox(op: &'static str, e: impl std::fmt::Debug) -> Self {
        BenchError::Iceoryx { op, detail: format!("{e:?}") }
    }
}
