//! `cordon-agent --run-id RUN --scenario FILE --kind ugv|uav --id N`: one vehicle.

use clap::Parser;
use cordon_agent::faults::Fault;
use cordon_agent::laws::Registry;
use cordon_agent::node::{run, Options};
use cordon_bus::args::{KindArg, RunArgs};
use cordon_bus::process::{init_tracing, Exit};
use cordon_core::frame::AgentId;
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "cordon agent process: one vehicle's control from its neighbours in shared memory")]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    #[arg(long, value_enum)]
    kind: KindArg,
    /// Vehicle id within its kind (0-based).
    #[arg(long)]
    id: usize,
    /// Fault tests only: inject a fault (MODE[:ARG], see agent/src/faults.rs).
    #[arg(long, hide = true)]
    fault: Option<Fault>,
}

fn main() -> ExitCode {
    init_tracing();
    let a = Args::parse();
    match agent(&a) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}

fn agent(a: &Args) -> Result<(), Exit> {
    if a.fault == Some(Fault::Never) {
        return Err(Exit::Run("fault: never starting".into()));
    }
    if a.fault == Some(Fault::IgnoreTerm) {
        // SAFETY: setting a signal disposition to SIG_IGN.
        unsafe {
            libc::signal(libc::SIGTERM, libc::SIG_IGN);
        }
    }
    let (mut model, spec) = a.run.setup()?;
    let file = a.run.scenario.display().to_string();
    Registry::builtin().resolve(&mut model.scenario, &file).map_err(|e| Exit::Input(e.to_string()))?;
    let agent = AgentId { kind: a.kind.into(), index: a.id };
    if !model.fleet().contains(agent) {
        let n = model.fleet().count(agent.kind);
        return Err(Exit::Input(format!("--id {}: allowed 0..{} for --kind {}", a.id, n, agent.kind.name())));
    }
    run(&model, &spec, agent, &Options { world_pid: a.run.world_pid, fault: a.fault })
        .map_err(|e| Exit::Run(e.to_string()))
}
