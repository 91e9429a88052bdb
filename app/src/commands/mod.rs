//! The commands of `cordon`, one file each, and what they share.

pub mod check;
pub mod clean;
pub mod files;
pub mod run;
pub mod sweep;

use cordon_bus::args::load_model;
use cordon_bus::process::Exit;
use cordon_core::model::Model;
use std::path::Path;

/// Load a scenario (with `--seed` as an override); bad input is [`Exit::Input`].
pub fn model(path: &Path, seed: Option<u64>, mut set: Vec<String>) -> Result<Model, Exit> {
    if let Some(s) = seed {
        set.push(format!("run.seed={s}"));
    }
    load_model(path, &set).map_err(|e| Exit::Input(e.to_string()))
}

/// `A..B` (inclusive) or a single seed; at most [`MAX_SEEDS`] of them.
pub fn parse_seeds(s: &str) -> Result<std::ops::RangeInclusive<u64>, Exit> {
    let bad = || Exit::Input(format!("--seeds {s:?}: expected A..B with A <= B, or one seed"));
    let (a, b) = s.split_once("..").unwrap_or((s, s));
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    if a > b {
        return Err(bad());
    }
    if b - a >= MAX_SEEDS {
        return Err(Exit::Input(format!(
            "--seeds {s:?}: {} seeds: allowed at most {MAX_SEEDS}",
            (b - a).saturating_add(1)
        )));
    }
    Ok(a..=b)
}

/// Most seeds one command takes (a sweep keeps one row per seed).
pub const MAX_SEEDS: u64 = 1_000_000;

/// A progress bar on stderr when it is a terminal, hidden otherwise.
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed}<{eta}")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    pb.set_style(style.progress_chars("=> "));
    pb.set_message(what.to_string());
    pb
}
