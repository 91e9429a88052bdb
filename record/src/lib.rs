//! # cordon-record
//!
//! What a run leaves behind beyond the CSVs (DESIGN 5):
//!
//! - [`output`]: `resolved.toml`, `summary.json` and the CSV log, written as the run goes;
//! - [`runbin`]: `run.bin`, every tick's full state, written as the run goes by
//!   [`RunBinWriter`] (a [`output::Recorder`]) and read back by [`read_run`],
//!   also from a run killed mid-way;
//! - [`export_csv`]: `mission.csv` and `agents.csv` rebuilt from run.bin, byte-for-byte
//!   those of the run at its `log_every`;
//! - [`export_mcap`]: an MCAP file for Foxglove, in simulated time;
//! - [`plot_run`]: the paper's figures as SVG in `RUN_DIR/figures/`.
//!
//! Units: metres, seconds, m/s; phi_g, gamma and B in the navigation functions' scaled
//! frame (DESIGN 2).

// `!(x > 0.0)` is deliberate: it rejects NaN along with the out-of-range.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod codec;
pub mod csv_export;
pub mod detection;
pub mod error;
pub mod figures;
pub mod hash;
pub mod latency;
pub mod live;
pub mod mcap_export;
pub mod output;
pub mod progress;
pub mod realtime;
pub mod run_dir;
pub mod runbin;
pub mod verify;

pub use csv_export::Exported;
pub use error::RecordError;
pub use figures::FigureRecorder;
pub use mcap_export::McapRecorder;
pub use progress::Progress;
pub use run_dir::RunDir;
pub use runbin::{Event, Header, KeyTick, RunBinWriter, RunReader, FORMAT_VERSION, MAGIC, RUN_BIN};
pub use verify::Verifier;
