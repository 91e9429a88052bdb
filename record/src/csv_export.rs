//! `agents.csv` and `mission.csv` rebuilt from run.bin through the very writer the run
//! used ([`crate::output::CsvLog`]), fed with the core `Frame` / `Globals` /
//! `Goals` reconstructed bit for bit: with `every` equal to the run's `log_every`
//! (the default) the files are byte-for-byte those the run wrote.

use crate::error::RecordError;
use crate::output::CsvLog;
use crate::runbin::{read_run, Run, RUN_BIN};
use std::path::{Path, PathBuf};

/// What an export wrote, and whether run.bin was cut short (then the files hold every
/// whole tick it had).
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    pub files: Vec<PathBuf>,
    /// [`Run::truncated`] of the run.bin read.
    pub truncated: Option<String>,
}

/// Read `run_dir/run.bin` and write `out_dir/mission.csv` and `out_dir/agents.csv`,
/// one row set every `every` ticks (default: the run's `run.log_every`).
/// `out_dir` is created if needed; existing CSVs there are replaced.
pub fn export_csv(run_dir: &Path, every: Option<u64>, out_dir: &Path) -> Result<Exported, RecordError> {
    let run = read_run(&run_dir.join(RUN_BIN))?;
    let every = every.unwrap_or(run.header.log_every);
    let files = export_csv_run(&run, every, out_dir)?;
    Ok(Exported { files, truncated: run.truncated })
}

/// [`export_csv`] of a run already read.
pub fn export_csv_run(run: &Run, every: u64, out_dir: &Path) -> Result<Vec<PathBuf>, RecordError> {
    if every == 0 {
        return Err(RecordError::Invalid("--every must be at least 1 tick".into()));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| RecordError::io(out_dir, e))?;
    let mut log = CsvLog::create(out_dir, every)?;
    for k in &run.ticks {
        log.rows(&k.frame, &k.globals, run.goals_of(k), k.min_sep_m)?;
    }
    log.finish()?;
    Ok(vec![out_dir.join("mission.csv"), out_dir.join("agents.csv")])
}
