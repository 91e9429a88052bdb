//! Re-simulating a recorded run in this process, checked against its run.bin tick by
//! tick (run.bin v3: re-simulation is the codec, `cordon_record::runbin`): the scenario
//! from the header, the in-process runner ([`crate::inproc`], the very steps every mode
//! runs), the recorded events injected before the world's step of their tick, and every
//! tick's hash and keyframe compared with the file ([`Verifier`]). A multi-process run
//! re-simulates bit for bit as well (the project's invariant); a cut file re-simulates
//! up to its last whole tick.
//!
//! `cordon export` and `cordon plot` are recorders fed by this re-simulation: the CSVs
//! are written by the run's own [`CsvLog`], so they are byte for byte the run's.

use std::cell::{Cell, RefCell};
use std::path::{Path, PathBuf};

use cordon_core::model::Model;
use cordon_core::V2;
use cordon_record::figures::FIGURES_DIR;
use cordon_record::output::{CsvLog, Recorder, TickView};
use cordon_record::runbin::End;
use cordon_record::{Event, Exported, FigureRecorder, McapRecorder, RecordError, Verifier};
use cordon_world::World;

use crate::error::RunError;
use crate::inproc;

/// What a re-simulation gives beyond the ticks fed to the recorders.
pub struct Replayed {
    /// The world after the last tick (its metrics: detection, coverage, faults).
    pub world: World,
    /// The file's end record (None: the run was killed, or the file is cut).
    pub end: Option<End>,
    /// Why the file ends early, when it does.
    pub truncated: Option<String>,
    /// Ticks checked, and keyframes among them.
    pub ticks: u64,
    pub keyframes: u64,
}

/// Open `run_dir/run.bin` for a re-simulation: the verifier and the model of its header.
pub fn open(run_dir: &Path) -> Result<(Verifier, Model), RunError> {
    let v = Verifier::open(run_dir)?;
    let model = v.header().model()?;
    Ok((v, model))
}

/// Threads for a re-simulation: every core (the bits are the same on any number).
fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A recorder that checks each tick against the file before the others see it.
struct Checked<'a>(&'a RefCell<Verifier>);

impl Recorder for Checked<'_> {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        self.0.borrow_mut().record(v)
    }
}

/// Re-simulate the run of `verifier` (a `model` from [`open`]), feeding every tick,
/// once checked, to `recorders`.
pub fn replay(verifier: Verifier, model: &Model, recorders: &mut [&mut dyn Recorder]) -> Result<Replayed, RunError> {
    let v = RefCell::new(verifier);
    let stopped = Cell::new(false);
    let mut checked = Checked(&v);
    let mut all: Vec<&mut dyn Recorder> = Vec::with_capacity(recorders.len() + 1);
    all.push(&mut checked);
    for r in recorders.iter_mut() {
        all.push(&mut **r);
    }
    let opts = inproc::Options { threads: threads() };
    let world = inproc::run_hooked(
        model,
        &opts,
        &mut all,
        |tick, world, controls| {
            let Some(events) = v.borrow_mut().before_step(tick)? else {
                stopped.set(true);
                return Ok(false);
            };
            for e in events {
                match e {
                    Event::Lost { agent, why } => world.mark_lost(agent, &why),
                    Event::Rejected { agent, .. } => {
                        world.metrics.rejected_controls += 1;
                        controls.set(agent, V2::zeros(), Default::default());
                    }
                }
            }
            Ok(true)
        },
        |_| true,
    )?;
    drop(all);
    let mut v = v.into_inner();
    v.finish(!stopped.get())?;
    let (ticks, keyframes) = v.checked();
    Ok(Replayed { world, end: v.end().cloned(), truncated: v.truncated().map(String::from), ticks, keyframes })
}

/// `cordon export --format csv`: `out_dir/mission.csv` and `out_dir/agents.csv`, one row
/// set every `every` ticks (default: the run's `run.log_every`), from the re-simulation.
pub fn export_csv(run_dir: &Path, every: Option<u64>, out_dir: &Path) -> Result<Exported, RunError> {
    let (v, model) = open(run_dir)?;
    let every = every.unwrap_or(v.header().log_every);
    if every == 0 {
        return Err(RecordError::Invalid("--every must be at least 1 tick".into()).into());
    }
    std::fs::create_dir_all(out_dir).map_err(|e| RecordError::io(out_dir, e))?;
    let mut log = CsvLog::create(out_dir, every, &model.switching)?;
    let r = replay(v, &model, &mut [&mut log])?;
    log.finish()?;
    Ok(Exported { files: vec![out_dir.join("mission.csv"), out_dir.join("agents.csv")], truncated: r.truncated })
}

/// `cordon export --format mcap`: the MCAP file `out_file` from the re-simulation.
pub fn export_mcap(run_dir: &Path, out_file: &Path) -> Result<Exported, RunError> {
    let (v, model) = open(run_dir)?;
    let mut rec = McapRecorder::create(out_file, &model, v.header())?;
    let r = replay(v, &model, &mut [&mut rec])?;
    rec.finish(Some(r.world.metrics.detection.clone()))?;
    Ok(Exported { files: vec![out_file.to_path_buf()], truncated: r.truncated })
}

/// `cordon plot`: every figure into `run_dir/figures/`, from the re-simulation (a cut
/// run.bin is plotted up to its last whole tick, the titles say "(run.bin truncated)").
pub fn plot(run_dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let (v, model) = open(run_dir)?;
    let mut fig = FigureRecorder::new(&model, false);
    let r = replay(v, &model, &mut [&mut fig])?;
    fig.set_detection(r.world.metrics.detection.clone());
    fig.truncated = r.truncated.is_some();
    Ok(fig.draw(&model, &run_dir.join(FIGURES_DIR))?)
}
