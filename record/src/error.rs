//! The one error type of the record crate: what went wrong writing or reading a run
//! directory, with the file it concerns.

use std::path::Path;

/// Why a run directory's file could not be written or read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// A filesystem operation failed.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    /// A run.bin that cannot be read (not one, another version, cut inside its header).
    #[error("{file}: {why}")]
    RunBin { file: String, why: String },
    /// A value could not be encoded (run.bin, summary.json).
    #[error("{what}: {why}")]
    Encode { what: String, why: String },
    /// A figure could not be drawn.
    #[error("{file}: {why}")]
    Figure { file: String, why: String },
    /// The caller asked for something that cannot be done (no tick to plot, every = 0,
    /// a tick after the end record, an existing run directory).
    #[error("{0}")]
    Invalid(String),
    /// The scenario stored in a run.bin does not resolve.
    #[error("{0}")]
    Scenario(String),
}

impl RecordError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, e: std::io::Error) -> Self {
        RecordError::Io { path: path.display().to_string(), message: e.to_string() }
    }
}
