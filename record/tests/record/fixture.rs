//! Real runs of `scenarios/paper.toml`, made once per test binary: the CSVs written by
//! the run's own `CsvLog`, run.bin by `RunBinWriter`, side by side.

use cordon_core::model::Model;
use cordon_record::RunBinWriter;
use cordon_world::output::{CsvLog, Recorder};
use cordon_world::Detection;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub struct Fixture {
    pub dir: PathBuf,
    pub model: Model,
    pub detection: Option<Detection>,
    pub coverage: Vec<f64>,
    pub ticks: u64,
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
    let text = std::fs::read_to_string(paper()).unwrap();
    let sc = cordon_core::scenario::parse(&text, "paper.toml", "paper", &ov).unwrap();
    let model = Model::new(&sc).unwrap();
    let mut csv = CsvLog::create(&dir, model.scenario.run.log_every).unwrap();
    let mut bin = RunBinWriter::create(&dir, &model).unwrap();
    let world = {
        let mut recs: [&mut dyn Recorder; 2] = [&mut csv, &mut bin];
        tmp_run(&model, &mut recs).unwrap()
    };
    csv.finish().unwrap();
    bin.finish(world.metrics.detection.as_ref()).unwrap();
    Fixture {
        dir,
        model,
        detection: world.metrics.detection.clone(),
        coverage: world.metrics.coverage.clone(),
        ticks: world.metrics.ticks,
    }
}

/// The whole paper mission (go, four columns, done), detection recorded but not stopping.
pub fn full() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| make("full", &["run.stop_on_detection=false"]))
}

/// The paper mission as configured: it stops at the detection.
pub fn stopped() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| make("stopped", &[]))
}

// TEMPORARY copy of cordon_runner::inproc::run while the runner crate does not build.
fn tmp_run(model: &Model, recorders: &mut [&mut dyn Recorder]) -> Result<cordon_world::World, String> {
    use cordon_agent::Agent;
    use cordon_coordinator::Coordinator;
    use cordon_core::frame::Kind;
    use cordon_world::output::TickView;
    use cordon_world::{Controls, World};
    let init = cordon_core::init::initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let mut coordinator = Coordinator::new(model);
    let mut ugvs: Vec<Agent> = (0..model.n_ugv()).map(|i| Agent::new(model, Kind::Ugv, i)).collect();
    let mut uavs: Vec<Agent> = (0..model.n_uav()).map(|i| Agent::new(model, Kind::Uav, i)).collect();
    let goals = coordinator.assign(&world.frame())?.clone();
    world.set_goals(&goals);
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    loop {
        let frame = world.frame();
        let globals = coordinator.step(&frame);
        for (i, a) in ugvs.iter_mut().enumerate() {
            let g = a.needs_globals().then_some(&globals);
            controls.ugv[i] = a.step(&frame, g, goals.points[i]);
        }
        for (i, a) in uavs.iter_mut().enumerate() {
            let g = a.needs_globals().then_some(&globals);
            controls.uav[i] = a.step(&frame, g, cordon_core::V2::zeros());
        }
        let target = world.target_pos();
        let done = world.step(&globals, &controls);
        let view = TickView {
            frame: &frame,
            globals: &globals,
            goals: world.goals(),
            min_sep_m: world.metrics.current_min_sep_m,
            target,
        };
        for r in recorders.iter_mut() {
            r.record(&view)?;
        }
        if done {
            return Ok(world);
        }
    }
}
