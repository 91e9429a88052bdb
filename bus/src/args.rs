//! What every process of a run is started with, and how it reads its scenario.

use std::path::{Path, PathBuf};

use cordon_core::model::Model;
use cordon_core::scenario::{self, ScenarioError};

use crate::process::Exit;
use crate::spec::{BusSpec, WakeStrategy};

/// A scenario file larger than this is not a scenario (bytes).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Read, parse, override and validate a scenario file. Every failure is a
/// [`ScenarioError`] naming the file (and the key where there is one): exit code 2.
pub fn load_model(path: &Path, overrides: &[String]) -> Result<Model, ScenarioError> {
    let file = path.display().to_string();
    let fail = |m: String| ScenarioError { file: file.clone(), key: String::new(), message: m };
    let len = std::fs::metadata(path).map_err(|e| fail(format!("cannot read: {e}")))?.len();
    if len > MAX_SCENARIO_BYTES {
        return Err(fail(format!("{len} bytes: not a scenario (allowed at most {MAX_SCENARIO_BYTES})")));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| fail("not a TOML file: the contents are not UTF-8 text".into()))?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario");
    let stem: String =
        stem.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    let s = scenario::parse(&text, &file, &stem, overrides)?;
    Model::new(&s).map_err(|e| fail(e.to_string()))
}

/// The arguments every process of a run takes.
#[derive(Debug, Clone, clap::Args)]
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
    /// The world's pid: exit as soon as it is gone (launchers pass it).
    #[arg(long)]
    pub world_pid: Option<u32>,
}

impl RunArgs {
    /// Load the scenario and build the bus spec; bad input is [`Exit::Input`].
    pub fn setup(&self) -> Result<(Model, BusSpec), Exit> {
        let model = load_model(&self.scenario, &self.set).map_err(|e| Exit::Input(e.to_string()))?;
        let strategy: WakeStrategy =
            self.strategy.parse().map_err(|e: crate::BusError| Exit::Input(format!("--strategy: {e}")))?;
        let spec = BusSpec::for_model(&self.run_id, &model, strategy)
            .map_err(|e| Exit::Input(format!("--run-id {:?}: {e}", self.run_id)))?;
        Ok((model, spec))
    }

    /// [`RunArgs::setup`] for the world and the coordinator, the processes connected to
    /// every agent: their open-file limit raised first ([`crate::process::raise_open_files`]).
    pub fn setup_hub(&self) -> Result<(Model, BusSpec), Exit> {
        let (model, spec) = self.setup()?;
        crate::process::raise_open_files(crate::process::open_files_needed(model.fleet().len())).map_err(Exit::Run)?;
        Ok((model, spec))
    }
}

/// `--kind ugv|uav`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum KindArg {
    /// A ground vehicle.
    Ugv,
    /// An aerial vehicle.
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
