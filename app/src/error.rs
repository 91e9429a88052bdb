//! The errors of the app's library: running a mission in process, launching its
//! processes, sweeping seeds.

use cordon_bus::BusError;
use cordon_core::assignment::AssignError;
use cordon_core::init::InitError;
use cordon_core::partition::PartitionError;
use cordon_record::RecordError;

/// Why an in-process mission could not be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Init(#[from] InitError),
    #[error("the assignment: {0}")]
    Assign(#[from] AssignError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Model(#[from] PartitionError),
    /// The scenario names a law the registry does not hold, or a bad key of one.
    #[error(transparent)]
    Law(#[from] cordon_core::scenario::ScenarioError),
    /// The thread pool of `--threads` could not be built.
    #[error("threads: {0}")]
    Threads(String),
}

impl RunError {
    pub(crate) fn threads(e: rayon::ThreadPoolBuildError) -> Self {
        RunError::Threads(e.to_string())
    }
}

/// Why a multi-process run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaunchError {
    /// A process could not be started.
    #[error("spawning {what}: {message}")]
    Spawn { what: String, message: String },
    /// The run directory could not be prepared.
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Bus(#[from] BusError),
    /// SIGINT / SIGTERM stopped the run (the world ended it cleanly).
    #[error("interrupted")]
    Interrupted,
    /// A system limit is too low for the run (open files); the message says how to raise it.
    #[error("{0}")]
    Limit(String),
    /// The world process failed; the message says how and who died before it.
    #[error("{0}")]
    World(String),
}
