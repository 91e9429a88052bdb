//! `cordon run`: one mission, in this process (`--inproc`) or as one process per role
//! and vehicle (the default), writing the run directory.

use super::model;
use cordon::error::LaunchError;
use cordon::{inproc, launch};
use cordon_bus::process::Exit;
use cordon_core::model::Model;
use cordon_record::output::{write_resolved, CsvLog, Summary};
use cordon_record::{run_dir, FigureRecorder, Progress, RunDir};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `cordon run`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML, see README "Scenario keys").
    pub scenario: PathBuf,
    /// RNG seed (overrides run.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory [default: runs/<name>-s<seed>/]. Written through a temporary
    /// sibling renamed into place at the end; an earlier run there is kept unless --force.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace an earlier run in the output directory.
    #[arg(long)]
    pub force: bool,
    /// The run id of a multi-process run (prefix of its iceoryx2 services)
    /// [default: <name>-s<seed>-<pid>].
    #[arg(long)]
    pub run_id: Option<String>,
    /// Run world, coordinator and agents in this one process.
    #[arg(long)]
    pub inproc: bool,
    /// With --inproc: threads for the agents' steps and the neighbour search (0: every
    /// core). The results are the same bits on any number of threads.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Multi-process wake-up strategy: futex (fast) or events (iceoryx2 events, naive).
    #[arg(long, default_value = "futex")]
    pub strategy: String,
    #[command(flatten)]
    pub deadlines: cordon_bus::deadlines::DeadlineArgs,
    #[command(flatten)]
    pub clock: cordon_bus::clock::ClockArgs,
    /// Stream the run live to Foxglove: a WebSocket server on this address only
    /// [default 127.0.0.1:8765] (README "Watching a run live").
    #[arg(long, value_name = "HOST:PORT", num_args = 0..=1, default_missing_value = cordon_record::live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// Fault tests: start one agent with an injected fault (KIND:ID:MODE[:ARG],
    /// see agent/src/faults.rs). Repeatable.
    #[arg(long, hide = true)]
    pub fault: Vec<String>,
    /// Leave vehicle KIND:ID (e.g. ugv:7) to a process you start yourself with this run's
    /// --run-id (docs/protocol.md; examples/python/ugv.py). Repeatable.
    #[arg(long, value_name = "KIND:ID")]
    pub external: Vec<String>,
    /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A run over several hosts: a gateway of this host listens on this endpoint only
    /// (tcp/IP:PORT); the agents of the matching --remote join from another host with
    /// `cordon join` (docs/hosts.md). Repeatable: one gateway, endpoint and joining host
    /// for each --listen / --remote pair, in order.
    #[arg(long, value_name = "ENDPOINT", requires = "remote")]
    pub listen: Vec<String>,
    /// With --listen: the agents that run on that endpoint's host (ugv:20..37,uav:2;
    /// ranges inclusive); this host does not start them. One per --listen.
    #[arg(long, value_name = "AGENTS", requires = "listen")]
    pub remote: Vec<String>,
    /// With --listen: TLS (a tls/ endpoint) and user/password authentication of the
    /// joining host (docs/hosts.md "Security").
    #[command(flatten)]
    pub listen_security: cordon_bus::relay::ListenSecurity,
}

/// Fly the mission; bad input (the scenario, an earlier run in the way) is refused
/// before anything is written.
pub fn run(a: &RunArgs) -> Result<(), Exit> {
    let model = model(&a.scenario, a.seed, a.set.clone())?;
    let s = &model.scenario;
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.run.name, s.run.seed)));
    if a.inproc && !a.external.is_empty() {
        return Err(Exit::Input("--external: only without --inproc (a vehicle of a multi-process run)".into()));
    }
    if a.inproc && !a.listen.is_empty() {
        return Err(Exit::Input("--listen: not with --inproc (a run over two hosts is multi-process)".into()));
    }
    let clock = a.clock.clock().map_err(Exit::Input)?;
    if a.inproc && clock != cordon_bus::clock::Clock::Lockstep {
        return Err(Exit::Input(
            "--clock real: not with --inproc (on the wall clock every vehicle is a process with its own loop)".into(),
        ));
    }
    if let Some(addr) = &a.live {
        cordon_record::live::parse_addr(addr).map_err(Exit::Input)?;
    }
    let multi = if a.inproc { None } else { Some(launch_opts(&model, &dir, a)?) };
    // the flags first: a wrong flag is named even where an earlier run is in the way
    run_dir::check(&dir, a.force).map_err(|e| Exit::Input(e.to_string()))?;
    if let Some(opts) = multi {
        return run_multiprocess(&model, &dir, &opts);
    }
    let threads = if a.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { a.threads };
    let rd = RunDir::create(&dir, a.force).map_err(|e| Exit::Run(e.to_string()))?;
    let out = rd.path().to_path_buf();
    write_resolved(&out, &model).map_err(|e| Exit::Run(e.to_string()))?;
    let mut log = CsvLog::create(&out, s.run.log_every, &model.switching).map_err(|e| Exit::Run(e.to_string()))?;
    let mut bin = cordon_record::RunBinWriter::create(&out, &model).map_err(|e| Exit::Run(e.to_string()))?;
    let mut fig = FigureRecorder::new(&model, false);
    let start = Instant::now();
    let max_ticks = (s.run.max_time / s.run.dt).ceil() as u64;
    let mut progress = Progress::new(&format!("{}-s{}", s.run.name, s.run.seed), max_ticks, s.run.dt);
    cordon_bus::process::install_signal_handlers();
    let opts = inproc::Options { threads };
    let mut live = match &a.live {
        Some(addr) => {
            Some(cordon_record::live::LiveRecorder::start(addr, &model).map_err(|e| Exit::Run(e.to_string()))?)
        }
        None => None,
    };
    let mut recorders: Vec<&mut dyn cordon_record::output::Recorder> = vec![&mut log, &mut bin, &mut fig];
    if let Some(l) = live.as_mut() {
        recorders.push(l);
    }
    let mut world = inproc::run_with(&model, &opts, &mut recorders, |w| {
        progress.tick(w.tick());
        !cordon_bus::process::stop_requested()
    })
    .map_err(|e| Exit::Run(e.to_string()))?;
    let interrupted = cordon_bus::process::stop_requested();
    progress.finish();
    log.finish().map_err(|e| Exit::Run(e.to_string()))?;
    bin.finish(world.metrics.detection.as_ref()).map_err(|e| Exit::Run(e.to_string()))?;
    let gaps = world.fence_gaps();
    let mut summary = Summary::new(&model, world.final_metrics(), &gaps, "inproc", start.elapsed().as_secs_f64());
    summary.interrupted = interrupted;
    summary.write(&out).map_err(|e| Exit::Run(e.to_string()))?;
    fig.set_detection(world.metrics.detection.clone());
    figures(&fig, &model, &out);
    let dir = rd.finish().map_err(|e| Exit::Run(e.to_string()))?;
    println!("{}", one_line(&summary, &dir));
    if interrupted {
        return Err(Exit::Interrupted);
    }
    Ok(())
}

/// `KIND:ID:MODE[:ARG]` (fault tests) -> (the agent, `MODE[:ARG]` for its `--fault`).
fn parse_fault(z: &str) -> Option<(cordon_core::frame::AgentId, String)> {
    let (kind, rest) = z.split_once(':')?;
    let (id, fault) = rest.split_once(':')?;
    let index: usize = id.parse().ok()?;
    let agent = match kind {
        "ugv" => cordon_core::frame::AgentId::ugv(index),
        "uav" => cordon_core::frame::AgentId::uav(index),
        _ => return None,
    };
    fault.parse::<cordon_agent::faults::Fault>().ok()?;
    Some((agent, fault.to_string()))
}

/// `KIND:ID` (`--external`) -> the vehicle, checked against the fleet.
fn parse_external(z: &str, model: &Model) -> Result<cordon_core::frame::AgentId, Exit> {
    let bad = |why: String| Exit::Input(format!("--external {z:?}: {why}"));
    let (kind, id) = z.split_once(':').ok_or_else(|| bad("expected KIND:ID, e.g. ugv:7".into()))?;
    let index: usize = id.parse().map_err(|_| bad(format!("{id:?} is not a vehicle id")))?;
    let agent = match kind {
        "ugv" => cordon_core::frame::AgentId::ugv(index),
        "uav" => cordon_core::frame::AgentId::uav(index),
        _ => return Err(bad(format!("kind {kind:?} is neither ugv nor uav"))),
    };
    if !model.fleet().contains(agent) {
        let n = model.fleet().count(agent.kind);
        return Err(bad(format!("allowed ids 0..{n} for {kind}")));
    }
    Ok(agent)
}

/// The multi-process run's options from its flags, every flag checked (exit 2 for a bad
/// one); nothing is written or started.
fn launch_opts(model: &Model, dir: &Path, a: &RunArgs) -> Result<launch::LaunchOpts, Exit> {
    if a.threads != 1 {
        return Err(Exit::Input(
            "--threads: only with --inproc (a multi-process run has a process per vehicle)".into(),
        ));
    }
    let (strategy, faults) = (&a.strategy, &a.fault);
    let mut world_args = a.deadlines.to_args();
    world_args.extend(a.clock.to_args());
    if let Some(addr) = &a.live {
        world_args.extend(["--live".into(), addr.clone()]);
    }
    if a.force {
        world_args.push("--force".into());
    }
    for z in faults {
        if parse_fault(z).is_none() {
            return Err(Exit::Input(format!("--fault {z:?}: expected KIND:ID:MODE[:ARG]")));
        }
    }
    let external = a.external.iter().map(|z| parse_external(z, model)).collect::<Result<Vec<_>, _>>()?;
    let strategy = strategy.parse().map_err(|e: cordon_bus::BusError| Exit::Input(format!("--strategy: {e}")))?;
    let bin_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .ok_or_else(|| Exit::Run("cannot locate the cordon binaries".into()))?;
    if a.listen.len() != a.remote.len() {
        return Err(Exit::Input(format!(
            "--listen / --remote: {} endpoints and {} agent sets; give one --remote for each --listen",
            a.listen.len(),
            a.remote.len()
        )));
    }
    if a.listen.is_empty() && !a.listen_security.args().is_empty() {
        return Err(Exit::Input("--tls-cert, --tls-key, --auth-file: only with --listen".into()));
    }
    let mut listen: Vec<launch::Listen> = Vec::new();
    for (endpoint, remote) in a.listen.iter().zip(&a.remote) {
        let t = cordon_bus::relay::parse_endpoint(endpoint).map_err(|e| Exit::Input(format!("--listen {e}")))?;
        a.listen_security.check(t, "--listen", endpoint).map_err(Exit::Input)?;
        if listen.iter().any(|l| l.endpoint == *endpoint) {
            return Err(Exit::Input(format!("--listen {endpoint}: given twice (one endpoint per joining host)")));
        }
        let set = cordon_bus::relay::AgentSet::parse(remote, &model.fleet())
            .map_err(|e| Exit::Input(format!("--remote {e}")))?;
        if let Some(twice) = set.agents().iter().find(|&&x| listen.iter().any(|l| l.remote.contains(x))) {
            return Err(Exit::Input(format!("--remote {remote}: {twice} is already on another host's --remote")));
        }
        listen.push(launch::Listen { endpoint: endpoint.clone(), remote: set, security: a.listen_security.clone() });
    }
    let auction = model.scenario.ugv.assignment == cordon_core::scenario::AssignmentKind::Auction;
    if auction && listen.iter().any(|l| l.remote.agents().iter().any(|a| a.kind == cordon_core::frame::Kind::Ugv)) {
        return Err(Exit::Input(
            "--remote: ugv.assignment = \"auction\" runs among the UGV agents themselves and is not relayed between \
             hosts; keep every UGV on this host or use another assignment"
                .into(),
        ));
    }
    Ok(launch::LaunchOpts {
        listen,
        bin_dir,
        out: dir.to_path_buf(),
        run_id: a.run_id.clone().unwrap_or_else(|| launch::default_run_id(model)),
        strategy,
        grace: cordon_bus::Deadlines::default().grace,
        faults: faults.iter().filter_map(|z| parse_fault(z)).collect(),
        world_args,
        external,
    })
}

/// The multi-process run: 1 world + 1 coordinator + one process per vehicle.
fn run_multiprocess(model: &Model, dir: &Path, opts: &launch::LaunchOpts) -> Result<(), Exit> {
    match launch::launch(model, opts) {
        Ok(_) => {}
        Err(LaunchError::Interrupted) => return Err(Exit::Interrupted),
        Err(e) => return Err(Exit::Run(e.to_string())),
    }
    let s = Summary::read(dir).map_err(|e| Exit::Run(e.to_string()))?;
    let timing = match (&s.realtime, &s.tick_latency_us) {
        (Some(r), _) => format!(
            "wall clock x{} (achieved x{:.2}, {} late ticks), command age p50 {:.0} p99 {:.0} ticks ({:.0} / {:.0} us), \
             {} stale",
            r.speed,
            r.achieved_speed,
            r.late_ticks,
            r.age_ticks.p50,
            r.age_ticks.p99,
            r.age_us.p50,
            r.age_us.p99,
            r.stale
        ),
        (None, Some(l)) => format!("tick latency p50 {:.0} us p99 {:.0} us", l.p50, l.p99),
        (None, None) => "no tick timed".into(),
    };
    println!(
        "{}-s{}: {} processes, {timing}; go {}, {}, target {}; wrote {}",
        model.scenario.run.name,
        model.scenario.run.seed,
        s.processes.unwrap_or(0),
        opt(s.go_time_s),
        s.sweep_words(),
        match &s.target.by {
            Some(by) if s.target.detected => format!("found by {by}"),
            _ => "not found".into(),
        },
        dir.display()
    );
    Ok(())
}

/// Draw the run's figures from what the figure recorder kept; a plotting problem is a
/// warning, never a failed run.
pub fn figures(fig: &FigureRecorder, model: &Model, dir: &Path) {
    if let Err(e) = fig.draw(model, &dir.join(cordon_record::figures::FIGURES_DIR)) {
        eprintln!("warning: figures: {e}");
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("never".into(), |x| format!("{x:.1} s"))
}

fn one_line(s: &Summary, dir: &Path) -> String {
    let found = match (&s.target.by, s.target.time_s) {
        (Some(by), Some(t)) => format!("target found by {by} {} at {t:.1} s", s.target.agent.unwrap_or(0)),
        _ => "target not found".into(),
    };
    format!(
        "{}-s{}: go {} (lower bound {}), {}, {}; min separation {:.1} m, {} breaches; wrote {}",
        s.scenario,
        s.seed,
        opt(s.go_time_s),
        opt(s.go_time_lower_bound_s),
        s.sweep_words(),
        found,
        s.min_ugv_separation_m,
        s.shell_breaches,
        dir.display()
    )
}
