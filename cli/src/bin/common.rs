// Shared by the three process binaries (included with `#[path]`).

use cordon_bus::{BusSpec, WakeStrategy};
use cordon_core::model::Model;
use std::path::Path;
use std::process::ExitCode;

/// Load the scenario and build the bus spec; bad input exits 2.
pub fn setup(scenario: &Path, set: &[String], run_id: &str, strategy: &str) -> Result<(Model, BusSpec), ExitCode> {
    let model = cordon_runner::load::load(scenario, set).map_err(|e| fail(2, &e.to_string()))?;
    let strategy: WakeStrategy =
        strategy.parse().map_err(|e: cordon_bus::BusError| fail(2, &format!("--strategy: {e}")))?;
    let spec = BusSpec::new(run_id, model.n_ugv() as u32, model.n_uav() as u32, strategy)
        .map_err(|e| fail(2, &format!("--run-id {run_id:?}: {e}")))?;
    Ok((model, spec))
}

pub fn fail(code: u8, msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

pub fn init_tracing() {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
}
