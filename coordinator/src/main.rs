//! `cordon-coordinator --run-id RUN --scenario FILE`: assignment and phi_g monitoring.

use clap::Parser;
use cordon_bus::args::RunArgs;
use cordon_bus::process::{init_tracing, Exit};
use cordon_coordinator::node::run;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon coordinator process: central assignment, global phi_g, phase and column switching")]
struct Args {
    #[command(flatten)]
    run: RunArgs,
}

fn main() -> ExitCode {
    init_tracing();
    let a = Args::parse();
    let r = a
        .run
        .setup_hub()
        .and_then(|(model, spec)| run(&model, &spec, a.run.world_pid).map_err(|e| Exit::Run(e.to_string())));
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
