// Shared by the process binaries (included with `#[path]`).

use cordon_bus::{BusSpec, WakeStrategy};
use cordon_core::model::Model;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--kind ugv|uav`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum KindArg {
    Ugv,
    Uav,
}

impl From<KindArg> for cordon_core::frame::Kind {
    fn from(k: KindArg) -> Self {
        match k {
            KindArg::Ugv => cordon_core::frame::Kind::Ugv,
            KindArg::Uav => cordon_core::frame::Kind::Uav,
        }
    }
}

/// The arguments every process of a run takes.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Run id: prefixes every iceoryx2 service name ([A-Za-z0-9_-]{1,40}).
    #[arg(long)]
    pub run_id: String,
    /// The scenario file (every process of a run reads the same one).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Override a scenario key: section.key=value. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Wake-up strategy: futex | events.
    #[arg(long, default_value = "futex")]
    pub strategy: String,
}

impl RunArgs {
    /// Load the scenario and build the bus spec; bad input exits 2.
    pub fn setup(&self) -> Result<(Model, BusSpec), ExitCode> {
        setup(&self.scenario, &self.set, &self.run_id, &self.strategy)
    }
}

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
