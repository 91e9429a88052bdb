//! `cordon-world --run-id RUN --scenario FILE [--out DIR]`: the world process.

#[path = "common.rs"]
mod common;

use clap::Parser;
use cordon_runner::procs::world::{run, WorldOpts};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(about = "cordon world process: integrates the state, owns simulated time, writes the run directory")]
struct Args {
    #[command(flatten)]
    run: common::RunArgs,
    /// Run directory [default: runs/<name>-s<seed>/].
    #[arg(long)]
    out: Option<PathBuf>,
    /// How long to wait for one tick's controls, ms.
    #[arg(long, default_value_t = 5000)]
    tick_deadline_ms: u64,
    /// How long to wait for every process to come up, s.
    #[arg(long, default_value_t = 60)]
    ready_timeout_s: u64,
}

fn main() -> ExitCode {
    common::init_tracing();
    let a = Args::parse();
    let (model, spec) = match a.run.setup() {
        Ok(x) => x,
        Err(c) => return c,
    };
    let s = &model.scenario.run;
    let out = a.out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.name, s.seed)));
    let opts = WorldOpts {
        out,
        tick_deadline: Duration::from_millis(a.tick_deadline_ms),
        ready_deadline: Duration::from_secs(a.ready_timeout_s),
    };
    match run(&model, &spec, &opts) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => common::fail(1, &e),
    }
}
