//! `cordon run` without `--inproc`: spawn 1 world + 1 coordinator + one process per
//! vehicle, wait for the world to finish, then make sure nothing of the run is left.
//!
//! No orphans: every child is in one new process group (the world's pid), gets
//! SIGTERM when the launcher dies (PR_SET_PDEATHSIG), and after the world exits the
//! rest get a grace period, then SIGTERM, then SIGKILL — always by process group,
//! never by name. Afterwards the run's iceoryx2 files are removed in one place.

use cordon_bus::process::{install_signal_handlers, stop_requested};
use cordon_bus::{remove_run, RunId, WakeStrategy};
use cordon_core::frame::AgentId;
use cordon_core::model::Model;

use crate::error::LaunchError;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

/// What to launch.
#[derive(Debug, Clone)]
pub struct LaunchOpts {
    /// Directory holding `cordon-world`, `cordon-coordinator`, `cordon-agent`.
    pub bin_dir: PathBuf,
    /// The run directory (the world writes it).
    pub out: PathBuf,
    pub run_id: String,
    pub strategy: WakeStrategy,
    /// Grace period between the world's exit and SIGTERM to the rest, for up to 200
    /// processes (`cordon_bus::deadlines::grace_for` adds to it with the run's size).
    pub grace: Duration,
    /// Fault tests: agents started with `--fault MODE[:ARG]` (agent/src/faults.rs).
    pub faults: Vec<(AgentId, String)>,
    /// Extra arguments for the world (e.g. `--tick-deadline-ms 500`).
    pub world_args: Vec<String>,
    /// Vehicles left to processes the user starts (`cordon run --external ugv:7`): not
    /// spawned; the world waits for them like for any agent (its ready timeout names them).
    pub external: Vec<AgentId>,
    /// A run over several hosts: per joining host, a gateway of this host listens on its
    /// endpoint, and its agents are not started here (they join there, `cordon join`).
    pub listen: Vec<Listen>,
}

/// `cordon run --listen EP --remote SET`.
#[derive(Debug, Clone)]
pub struct Listen {
    /// The only endpoint the gateway listens on (`tcp/IP:PORT`).
    pub endpoint: String,
    /// The agents on the other host.
    pub remote: cordon_bus::relay::AgentSet,
    /// TLS files and the user dictionary of the gateway (checked before).
    pub security: cordon_bus::relay::ListenSecurity,
}

/// A spawned child and what it is.
pub(crate) struct Proc {
    pub(crate) name: String,
    pub(crate) child: Child,
}

pub(crate) fn command(bin_dir: &Path, exe: &str, pgid: Option<i32>) -> Command {
    let mut c = Command::new(bin_dir.join(exe));
    c.process_group(pgid.unwrap_or(0));
    // SAFETY: prctl is async-signal-safe; the closure only calls it.
    unsafe {
        c.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    c
}

/// A run id unique on this machine: scenario name, seed, launcher pid.
pub fn default_run_id(model: &Model) -> String {
    let s = &model.scenario.run;
    let name: String =
        s.name.chars().filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_').take(20).collect();
    format!("{name}-s{}-{}", s.seed, std::process::id())
}

/// Removes a file when dropped.
pub(crate) struct RemoveOnDrop(pub(crate) PathBuf);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

pub(crate) fn signal_group(pgid: i32, sig: i32) {
    // SAFETY: kill(2) on a process group we created.
    unsafe {
        libc::kill(-pgid, sig);
    }
}

/// Spawn the run, wait for the world, clean up. Returns the number of processes.
pub fn launch(model: &Model, opts: &LaunchOpts) -> Result<usize, LaunchError> {
    install_signal_handlers();
    // The world and the coordinator hold descriptors for every agent; raised here, the
    // limit is inherited by every process, and a run too big for it fails before any
    // process starts.
    let need = cordon_bus::process::open_files_needed(model.fleet().len());
    cordon_bus::process::raise_open_files(need).map_err(LaunchError::Limit)?;
    // Every process reads the very same resolved scenario (the world writes its own
    // copy into the run directory).
    let scenario = std::env::temp_dir().join(format!("cordon-{}.toml", opts.run_id));
    cordon_record::output::write_atomic(&scenario, model.scenario.to_toml().as_bytes())?;
    let _remove = RemoveOnDrop(scenario.clone());
    // each home gateway's count of foreign samples, added to summary.json at the end
    let gateway_reports: Vec<PathBuf> = (0..opts.listen.len())
        .map(|i| std::env::temp_dir().join(format!("cordon-{}-gateway-{i}.txt", opts.run_id)))
        .collect();
    let _remove_reports: Vec<RemoveOnDrop> = gateway_reports.iter().cloned().map(RemoveOnDrop).collect();
    let run = RunId::new(&opts.run_id)?;
    let common = |c: &mut Command| {
        c.arg("--run-id")
            .arg(&opts.run_id)
            .arg("--scenario")
            .arg(&scenario)
            .arg("--strategy")
            .arg(opts.strategy.as_str());
    };
    let mut procs: Vec<Proc> = Vec::new();
    let mut w = command(&opts.bin_dir, "cordon-world", None);
    common(&mut w);
    w.arg("--out").arg(&opts.out).args(&opts.world_args);
    let spawn_err = |what: String, e: std::io::Error| LaunchError::Spawn { what, message: e.to_string() };
    let world = w.spawn().map_err(|e| spawn_err(opts.bin_dir.join("cordon-world").display().to_string(), e))?;
    let pgid = world.id() as i32;
    procs.push(Proc { name: "world".into(), child: world });
    let spawn_rest = |procs: &mut Vec<Proc>| -> Result<(), LaunchError> {
        let mut c = command(&opts.bin_dir, "cordon-coordinator", Some(pgid));
        common(&mut c);
        c.arg("--world-pid").arg(pgid.to_string());
        procs.push(Proc {
            name: "coordinator".into(),
            child: c.spawn().map_err(|e| spawn_err("the coordinator".into(), e))?,
        });
        for (i, (l, report)) in opts.listen.iter().zip(&gateway_reports).enumerate() {
            let mut g = command(&opts.bin_dir, "cordon-gateway", Some(pgid));
            g.arg("home");
            common(&mut g);
            g.arg("--listen").arg(&l.endpoint).arg("--remote").arg(l.remote.to_string());
            g.args(l.security.args()).arg("--report").arg(report);
            g.arg("--world-pid").arg(pgid.to_string());
            let name = if opts.listen.len() == 1 { "gateway".to_string() } else { format!("gateway {}", i + 1) };
            procs.push(Proc { child: g.spawn().map_err(|e| spawn_err(format!("the {name}"), e))?, name });
        }
        for agent in model.fleet().iter() {
            if opts.external.contains(&agent) || opts.listen.iter().any(|l| l.remote.contains(agent)) {
                continue;
            }
            let mut a = command(&opts.bin_dir, "cordon-agent", Some(pgid));
            common(&mut a);
            a.arg("--kind").arg(agent.kind.name()).arg("--id").arg(agent.index.to_string());
            a.arg("--world-pid").arg(pgid.to_string());
            if let Some((_, fault)) = opts.faults.iter().find(|(f, _)| *f == agent) {
                a.arg("--fault").arg(fault);
            }
            let child = a.spawn().map_err(|e| spawn_err(format!("agent {agent}"), e))?;
            procs.push(Proc { name: format!("agent {agent}"), child });
        }
        Ok(())
    };
    let spawned = spawn_rest(&mut procs);
    for agent in &opts.external {
        eprintln!(
            "external {agent}: waiting for it (start it with --run-id {} --scenario {} --id {})",
            opts.run_id,
            scenario.display(),
            agent.index
        );
    }
    let n = procs.len();
    let result = match spawned {
        Err(e) => {
            signal_group(pgid, libc::SIGKILL);
            Err(e)
        }
        Ok(()) => wait_world(&mut procs),
    };
    // The rest: grace, SIGTERM, SIGKILL, reap.
    stop_all(&mut procs, pgid, cordon_bus::deadlines::grace_for(opts.grace, n));
    let _ = remove_run(&run);
    let (status, deaths) = result?;
    if status.success() {
        for report in &gateway_reports {
            crate::foreign::add_to_summary(report, &opts.out, model.scenario.run.dt)?;
        }
    }
    if stop_requested() {
        return Err(LaunchError::Interrupted);
    }
    if status.success() {
        return Ok(n);
    }
    let mut msg = match status.signal() {
        Some(sig) => format!("the world process was killed by signal {sig}"),
        None => format!("the world process failed ({status}); see its message above"),
    };
    if !deaths.is_empty() {
        msg.push_str(&format!("; died before it: {}", deaths.join(", ")));
    }
    Err(LaunchError::World(msg))
}

fn describe(name: &str, s: ExitStatus) -> String {
    match s.signal() {
        Some(sig) => format!("{name} (killed by signal {sig})"),
        None => format!("{name} ({s})"),
    }
}

/// Wait for the world; reap every other child as it exits (so a killed agent is
/// seen dead at once, not as a zombie) and remember who died abnormally. SIGINT /
/// SIGTERM to the launcher are passed to the world, which ends the run cleanly.
fn wait_world(procs: &mut [Proc]) -> Result<(ExitStatus, Vec<String>), LaunchError> {
    let mut deaths = Vec::new();
    let mut reaped = vec![false; procs.len()];
    let mut forwarded = false;
    loop {
        if stop_requested() && !forwarded {
            signal_pid(procs[0].child.id() as i32, libc::SIGTERM);
            forwarded = true;
        }
        if let Some(s) =
            procs[0].child.try_wait().map_err(|e| LaunchError::World(format!("waiting for the world: {e}")))?
        {
            return Ok((s, deaths));
        }
        for (i, p) in procs.iter_mut().enumerate().skip(1) {
            if reaped[i] {
                continue;
            }
            if let Ok(Some(s)) = p.child.try_wait() {
                reaped[i] = true;
                if !s.success() {
                    tracing::warn!("{} exited early", describe(&p.name, s));
                    deaths.push(describe(&p.name, s));
                }
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal_pid(pid: i32, sig: i32) {
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(pid, sig);
    }
}

pub(crate) fn stop_all(procs: &mut [Proc], pgid: i32, grace: Duration) {
    let all_done = |procs: &mut [Proc]| procs.iter_mut().all(|p| matches!(p.child.try_wait(), Ok(Some(_))));
    let until = |procs: &mut [Proc], d: Duration| {
        let end = Instant::now() + d;
        while Instant::now() < end {
            if all_done(procs) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        all_done(procs)
    };
    if !until(procs, grace) {
        let mut left: Vec<&str> = Vec::new();
        for p in procs.iter_mut() {
            if !matches!(p.child.try_wait(), Ok(Some(_))) {
                left.push(p.name.as_str());
            }
        }
        tracing::warn!("still running {} after the world exited: {}; SIGTERM", grace.as_secs_f32(), left.join(", "));
        signal_group(pgid, libc::SIGTERM);
        if !until(procs, Duration::from_secs(1)) {
            signal_group(pgid, libc::SIGKILL);
        }
    }
    for p in procs.iter_mut() {
        let _ = p.child.wait();
    }
}
