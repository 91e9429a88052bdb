//! Real runs of `scenarios/paper.toml`, made once per test binary: the CSVs written by
//! the run's own `CsvLog`, run.bin by `RunBinWriter` (K = 100 for the paper), side by
//! side.

use cordon_core::metrics::Detection;
use cordon_core::model::Model;
use cordon_record::output::{CsvLog, Recorder};
use cordon_record::RunBinWriter;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub struct Fixture {
    pub dir: PathBuf,
    pub model: Model,
    pub detection: Option<Detection>,
    pub coverage: Vec<f64>,
    pub ticks: u64,
    /// The UAVs became active (the go) during the run.
    pub go: bool,
}

fn paper() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml")
}

pub fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cordon-record").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn make(name: &str, overrides: &[&str]) -> Fixture {
    let dir = tmp(name);
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let model = cordon_bus::args::load_model(&paper(), &ov).unwrap();
    let mut csv = CsvLog::create(&dir, model.scenario.run.log_every, &model.switching).unwrap();
    let mut bin = RunBinWriter::create(&dir, &model).unwrap();
    let world = {
        let mut recs: [&mut dyn Recorder; 2] = [&mut csv, &mut bin];
        cordon::inproc::run(&model, &mut recs, |_| true).unwrap()
    };
    csv.finish().unwrap();
    bin.finish(world.metrics.detection.as_ref()).unwrap();
    Fixture {
        dir,
        model,
        detection: world.metrics.detection.clone(),
        coverage: world.metrics.coverage.clone(),
        ticks: world.metrics.ticks,
        go: world.metrics.go_time_s.is_some(),
    }
}

/// The whole paper mission (go, four columns, done), detection recorded but not stopping.
pub fn full() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| make("full", &["run.stop_on_detection=false"]))
}

/// The paper mission stopping at the detection (`run.stop_on_detection = true`).
pub fn stopped() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| make("stopped", &["run.stop_on_detection=true"]))
}
