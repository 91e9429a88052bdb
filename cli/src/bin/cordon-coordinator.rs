//! `cordon-coordinator --run-id RUN --scenario FILE`: assignment and phi_g monitoring.

#[path = "common.rs"]
mod common;

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon coordinator process: central assignment, global phi_g, phase and column switching")]
struct Args {
    #[arg(long)]
    run_id: String,
    #[arg(long)]
    scenario: PathBuf,
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    #[arg(long, default_value = "futex")]
    strategy: String,
    /// The world's pid: exit as soon as it is gone (launchers pass it).
    #[arg(long)]
    world_pid: Option<u32>,
}

fn main() -> ExitCode {
    common::init_tracing();
    let a = Args::parse();
    let (model, spec) = match common::setup(&a.scenario, &a.set, &a.run_id, &a.strategy) {
        Ok(x) => x,
        Err(c) => return c,
    };
    match cordon_runner::procs::coordinator::run(&model, &spec, a.world_pid) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => common::fail(1, &e),
    }
}
