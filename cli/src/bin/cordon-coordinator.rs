//! `cordon-coordinator --run-id RUN --scenario FILE`: assignment and phi_g monitoring.

#[path = "common.rs"]
mod common;

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon coordinator process: central assignment, global phi_g, phase and column switching")]
struct Args {
    #[command(flatten)]
    run: common::RunArgs,
    /// The world's pid: exit as soon as it is gone (launchers pass it).
    #[arg(long)]
    world_pid: Option<u32>,
}

fn main() -> ExitCode {
    common::init_tracing();
    let a = Args::parse();
    let (model, spec) = match a.run.setup() {
        Ok(x) => x,
        Err(c) => return c,
    };
    match cordon_runner::procs::coordinator::run(&model, &spec, a.world_pid) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => common::fail(1, &e),
    }
}
