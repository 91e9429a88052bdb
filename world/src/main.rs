//! `cordon-world --run-id RUN --scenario FILE [--out DIR]`: the world process.

use clap::Parser;
use cordon_bus::args::RunArgs;
use cordon_bus::clock::ClockArgs;
use cordon_bus::deadlines::DeadlineArgs;
use cordon_bus::process::{init_tracing, Exit};
use cordon_world::node::{run, Options};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon world process: integrates the state, owns simulated time, writes the run directory")]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    /// Run directory [default: runs/<name>-s<seed>/].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace an earlier run in the run directory.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    deadlines: DeadlineArgs,
    #[command(flatten)]
    clock: ClockArgs,
    /// Serve the run live to Foxglove (WebSocket) on this address only.
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = cordon_record::live::DEFAULT_ADDR)]
    live: Option<String>,
}

fn main() -> ExitCode {
    init_tracing();
    let a = Args::parse();
    let r = a.run.setup_hub().and_then(|(model, spec)| {
        let s = &model.scenario.run;
        let out = a.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.name, s.seed)));
        cordon_record::run_dir::check(&out, a.force).map_err(|e| Exit::Input(e.to_string()))?;
        let clock = a.clock.clock().map_err(Exit::Input)?;
        if let Some(addr) = &a.live {
            cordon_record::live::parse_addr(addr).map_err(Exit::Input)?;
        }
        let opts = Options { out, force: a.force, deadlines: a.deadlines.deadlines(), clock, live: a.live.clone() };
        run(&model, &spec, &opts).map(|_| ()).map_err(|e| Exit::Run(e.to_string()))
    });
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
