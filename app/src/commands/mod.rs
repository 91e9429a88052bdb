//! The commands of `cordon`, one file each, and what they share.

pub mod check;
pub mod clean;
pub mod files;
pub mod join;
pub mod run;
pub mod sweep;

use cordon_agent::laws::Registry;
use cordon_bus::args::load_model;
use cordon_bus::process::Exit;
use cordon_core::frame::AgentId;
use cordon_core::model::Model;
use std::path::Path;

/// Load a scenario (with `--seed` as an override); bad input is [`Exit::Input`].
pub fn model(path: &Path, seed: Option<u64>, mut set: Vec<String>) -> Result<Model, Exit> {
    if let Some(s) = seed {
        set.push(format!("run.seed={s}"));
    }
    let mut m = load_model(path, &set).map_err(|e| Exit::Input(e.to_string()))?;
    // the laws and their own keys: only the agent crate's registry knows them
    let file = path.display().to_string();
    let laws = Registry::builtin();
    laws.resolve(&mut m.scenario, &file).map_err(|e| Exit::Input(e.to_string()))?;
    // what only a built law can tell (run.decentralised with a law that needs the
    // coordinator's globals): one agent of each kind, before anything starts
    let shared = std::sync::Arc::new(m.clone());
    for a in [AgentId::ugv(0), AgentId::uav(0)] {
        cordon_agent::Agent::with_laws(&shared, a, &laws)
            .map_err(|e| Exit::Input(cordon_core::scenario::ScenarioError { file: file.clone(), ..e }.to_string()))?;
    }
    Ok(m)
}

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
