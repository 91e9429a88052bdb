//! `cordon-gateway`: one per host of a run spread over several hosts (docs/hosts.md).
//!
//! * `cordon-gateway home --listen tcp/IP:PORT --remote SET --run-id .. --scenario ..`:
//!   on the first host (started by `cordon run --listen`);
//! * `cordon-gateway join --connect tcp/HOST:PORT --agents SET`: on another host
//!   (started by `cordon join`); prints `joined RUN STRATEGY SCENARIO_FILE` when ready;
//! * `tls/HOST:PORT` endpoints with `--tls-cert/--tls-key` (home) and `--tls-ca` (join),
//!   user/password authentication with `--auth-file` (home) and `--user
//!   --password-file` (join): `cordon_bus::relay::security`, docs/hosts.md "Security".
//!
//! The relay itself is `cordon_bus::relay`; this binary holds the Zenoh session.

mod away;
mod hello;
mod home;
mod rogue;
mod session;
mod token;

use std::process::ExitCode;
use std::time::Duration;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use cordon_bus::process::{init_tracing, install_signal_handlers, Exit};
use cordon_bus::relay::{parse_endpoint, AgentSet, JoinSecurity, ListenSecurity};

#[derive(Parser)]
#[command(about = "cordon gateway: one host's iceoryx2 domain of a run, bridged to another host over Zenoh")]
struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The first host (world and coordinator here).
    Home {
        #[command(flatten)]
        run: cordon_bus::args::RunArgs,
        /// The only endpoint to listen on (tcp/IP:PORT or tls/IP:PORT).
        #[arg(long)]
        listen: String,
        /// The agents that run on the other host (ugv:20..37,uav:2; ranges inclusive).
        #[arg(long)]
        remote: String,
        #[command(flatten)]
        security: ListenSecurity,
        /// At exit, write the count of samples dropped from foreign Zenoh peers here.
        #[arg(long, value_name = "FILE")]
        report: Option<PathBuf>,
    },
    /// Another host (agents only).
    Join {
        /// The first host's endpoint (tcp/HOST:PORT or tls/HOST:PORT), the only one
        /// connected to.
        #[arg(long)]
        connect: String,
        /// The agents this host runs (must equal the first host's --remote).
        #[arg(long)]
        agents: String,
        /// Give up if the first host does not answer within this (s).
        #[arg(long, default_value_t = 3.0)]
        timeout_s: f64,
        #[command(flatten)]
        security: JoinSecurity,
    },
    /// Tests only: a foreign Zenoh peer publishing forged samples on a run's keys.
    #[command(hide = true)]
    Rogue {
        /// The endpoint to connect to.
        #[arg(long)]
        connect: String,
        /// The run whose keys to publish on.
        #[arg(long)]
        run_id: String,
        /// Forge samples for agent ids 0..IDS.
        #[arg(long, default_value_t = 64)]
        ids: u32,
        /// For how long (s).
        #[arg(long, default_value_t = 3.0)]
        for_s: f64,
        #[command(flatten)]
        security: JoinSecurity,
    },
}

fn main() -> ExitCode {
    init_tracing();
    install_signal_handlers();
    let a = Args::parse();
    match gateway(a.cmd) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}

fn gateway(cmd: Cmd) -> Result<(), Exit> {
    match cmd {
        Cmd::Home { run, listen, remote, security, report } => {
            let t = parse_endpoint(&listen).map_err(|e| Exit::Input(format!("--listen {e}")))?;
            security.check(t, "--listen", &listen).map_err(Exit::Input)?;
            let (model, spec) = run.setup()?;
            let remote =
                AgentSet::parse(&remote, &spec.shape.fleet).map_err(|e| Exit::Input(format!("--remote {e}")))?;
            let scenario = std::fs::read_to_string(&run.scenario)
                .map_err(|e| Exit::Input(format!("{}: cannot read: {e}", run.scenario.display())))?;
            check_split(&model, &remote)?;
            home::run(home::Home {
                spec,
                remote,
                scenario,
                endpoint: session::Endpoint::Listen(listen),
                security: session::Security { listen: security, ..Default::default() },
                world_pid: run.world_pid,
                report,
            })
            .map_err(Exit::Run)
        }
        Cmd::Join { connect, agents, timeout_s, security } => {
            let security = join_security(&connect, &security)?;
            if !(timeout_s > 0.0 && timeout_s <= 3600.0) {
                return Err(Exit::Input(format!("--timeout-s {timeout_s}: allowed (0, 3600]")));
            }
            away::run(away::Join {
                endpoint: session::Endpoint::Connect(connect),
                security,
                agents,
                timeout: Duration::from_secs_f64(timeout_s),
            })
            .map_err(|e| match e {
                away::JoinError::Input(m) => Exit::Input(m),
                away::JoinError::Run(m) => Exit::Run(m),
            })
        }
        Cmd::Rogue { connect, run_id, ids, for_s, security } => {
            let security = join_security(&connect, &security)?;
            let duration = std::time::Duration::try_from_secs_f64(for_s)
                .map_err(|e| Exit::Input(format!("--for-s {for_s}: {e}")))?;
            rogue::run(&rogue::Rogue { endpoint: session::Endpoint::Connect(connect), security, run_id, ids, duration })
                .map_err(Exit::Run)
        }
    }
}

/// The joining side's endpoint and flags checked, the password read.
fn join_security(connect: &str, s: &JoinSecurity) -> Result<session::Security, Exit> {
    let t = parse_endpoint(connect).map_err(|e| Exit::Input(format!("--connect {e}")))?;
    let credentials = s.check(t, "--connect", connect).map_err(Exit::Input)?;
    Ok(session::Security { tls_ca: s.tls_ca.clone(), credentials, ..Default::default() })
}

/// What cannot be split across hosts.
fn check_split(model: &cordon_core::model::Model, remote: &AgentSet) -> Result<(), Exit> {
    use cordon_core::frame::Kind;
    let auction = model.scenario.ugv.assignment == cordon_core::scenario::AssignmentKind::Auction;
    if auction && remote.agents().iter().any(|a| a.kind == Kind::Ugv) {
        return Err(Exit::Input(
            "--remote: ugv.assignment = \"auction\" runs among the UGV agents themselves and is not relayed \
             between hosts; keep every UGV on the first host or use another assignment"
                .into(),
        ));
    }
    Ok(())
}
