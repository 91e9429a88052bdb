//! `cordon-agent --run-id RUN --scenario FILE --kind ugv|uav --id N`: one vehicle.

#[path = "common.rs"]
mod common;

use clap::Parser;
use cordon_core::frame::Kind;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon agent process: one vehicle's control from its neighbours in shared memory")]
struct Args {
    #[command(flatten)]
    run: common::RunArgs,
    /// The world's pid: exit as soon as it is gone (launchers pass it).
    #[arg(long)]
    world_pid: Option<u32>,
    #[arg(long, value_enum)]
    kind: common::KindArg,
    /// Vehicle id within its kind (0-based).
    #[arg(long)]
    id: usize,
}

fn main() -> ExitCode {
    common::init_tracing();
    let a = Args::parse();
    let (model, spec) = match a.run.setup() {
        Ok(x) => x,
        Err(c) => return c,
    };
    let kind = Kind::from(a.kind);
    match cordon_runner::procs::agent::run(&model, &spec, kind, a.id, a.world_pid) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => common::fail(1, &e),
    }
}
