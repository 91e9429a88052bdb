//! `cordon join tcp/HOST:PORT --agents SET`: this host's share of a run whose world
//! runs on another host. Starts `cordon-gateway join` (it asks the first host for the
//! run and writes its scenario here), then the agents of SET, all in the gateway's
//! process group; when the gateway ends (the run's stop frame, or the first host lost)
//! the agents get a grace period, SIGTERM, SIGKILL, and the run's files on this host
//! are removed.

use std::io::BufRead;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use cordon_bus::process::{install_signal_handlers, stop_requested};
use cordon_bus::relay::AgentSet;
use cordon_bus::{remove_run, RunId};

use crate::launch::{command, signal_group, stop_all, Proc};

/// What to join.
#[derive(Debug, Clone)]
pub struct JoinOpts {
    /// Directory holding `cordon-gateway` and `cordon-agent`.
    pub bin_dir: PathBuf,
    /// The first host's endpoint (`tcp/HOST:PORT`).
    pub endpoint: String,
    /// The agents of this host, as given (`ugv:20..37,uav:2`).
    pub agents: String,
    /// How long the gateway tries to reach the first host (s).
    pub timeout_s: f64,
    /// TLS and user/password flags, passed to the gateway (checked before).
    pub security: cordon_bus::relay::JoinSecurity,
}

/// Why joining failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JoinError {
    /// Bad input or a handshake refused by the first host (exit 2).
    #[error("{0}")]
    Input(String),
    /// The gateway or an agent failed (exit 1).
    #[error("{0}")]
    Run(String),
    /// SIGINT / SIGTERM.
    #[error("interrupted")]
    Interrupted,
}

/// The gateway's `joined RUN STRATEGY FILE` line.
fn parse_joined(line: &str) -> Option<(String, String, PathBuf)> {
    let mut w = line.strip_prefix("joined ")?.splitn(3, ' ');
    Some((w.next()?.to_string(), w.next()?.to_string(), PathBuf::from(w.next()?)))
}

/// Joins the run; returns the number of processes this host ran.
pub fn join(opts: &JoinOpts) -> Result<usize, JoinError> {
    install_signal_handlers();
    let mut g = command(&opts.bin_dir, "cordon-gateway", None);
    g.arg("join")
        .arg("--connect")
        .arg(&opts.endpoint)
        .arg("--agents")
        .arg(&opts.agents)
        .arg("--timeout-s")
        .arg(opts.timeout_s.to_string())
        .args(opts.security.args())
        .stdout(Stdio::piped());
    let exe = opts.bin_dir.join("cordon-gateway");
    let mut gateway = g.spawn().map_err(|e| JoinError::Run(format!("spawning {}: {e}", exe.display())))?;
    let pgid = gateway.id() as i32;
    let (tx, rx) = mpsc::channel();
    if let Some(out) = gateway.stdout.take() {
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
    }
    let joined = loop {
        if let Ok(line) = rx.recv_timeout(Duration::from_millis(50)) {
            match parse_joined(&line) {
                Some(j) => break j,
                None => continue,
            }
        }
        if let Ok(Some(s)) = gateway.try_wait() {
            return Err(match s.code() {
                Some(2) => JoinError::Input("the gateway refused to join (see its message above)".into()),
                _ => JoinError::Run(format!("the gateway failed ({s}); see its message above")),
            });
        }
        if stop_requested() {
            signal_group(pgid, libc::SIGTERM);
            let _ = gateway.wait();
            return Err(JoinError::Interrupted);
        }
    };
    let (run_id, strategy, scenario) = joined;
    let mut procs = vec![Proc { name: "gateway".into(), child: gateway }];
    let spawned = spawn_agents(opts, &mut procs, pgid, &run_id, &strategy, &scenario);
    let result = match spawned {
        Err(e) => {
            signal_group(pgid, libc::SIGKILL);
            Err(e)
        }
        Ok(()) => wait_gateway(&mut procs),
    };
    let n = procs.len();
    stop_all(&mut procs, pgid, cordon_bus::deadlines::grace_for(cordon_bus::Deadlines::default().grace, n));
    if let Ok(run) = RunId::new(&run_id) {
        let _ = remove_run(&run);
    }
    // the scenario the gateway wrote: a killed gateway cannot remove it itself
    let ours = scenario.parent() == Some(std::env::temp_dir().as_path())
        && scenario.file_name().is_some_and(|f| f.to_string_lossy().starts_with("cordon-join-"));
    if ours {
        let _ = std::fs::remove_file(&scenario);
    }
    let status = result?;
    if stop_requested() {
        return Err(JoinError::Interrupted);
    }
    if status.success() {
        Ok(n)
    } else {
        Err(JoinError::Run(format!("the gateway ended with {status}; see its message above")))
    }
}

fn spawn_agents(
    opts: &JoinOpts,
    procs: &mut Vec<Proc>,
    pgid: i32,
    run_id: &str,
    strategy: &str,
    scenario: &Path,
) -> Result<(), JoinError> {
    let model = cordon_bus::args::load_model(scenario, &[]).map_err(|e| JoinError::Run(e.to_string()))?;
    let set = AgentSet::parse(&opts.agents, &model.fleet()).map_err(|e| JoinError::Input(format!("--agents {e}")))?;
    for &agent in set.agents() {
        let mut a = command(&opts.bin_dir, "cordon-agent", Some(pgid));
        a.arg("--run-id")
            .arg(run_id)
            .arg("--scenario")
            .arg(scenario)
            .arg("--strategy")
            .arg(strategy)
            .arg("--kind")
            .arg(agent.kind.name())
            .arg("--id")
            .arg(agent.index.to_string())
            // the gateway holds the world's place on this host
            .arg("--world-pid")
            .arg(pgid.to_string());
        let child = a.spawn().map_err(|e| JoinError::Run(format!("spawning agent {agent}: {e}")))?;
        procs.push(Proc { name: format!("agent {agent}"), child });
    }
    Ok(())
}

/// Waits for the gateway, reaping agents as they exit; SIGINT / SIGTERM go to it.
fn wait_gateway(procs: &mut [Proc]) -> Result<std::process::ExitStatus, JoinError> {
    let mut forwarded = false;
    let start = Instant::now();
    loop {
        if stop_requested() && !forwarded {
            // SAFETY: kill(2) on our own child.
            unsafe { libc::kill(procs[0].child.id() as i32, libc::SIGTERM) };
            forwarded = true;
        }
        match procs[0].child.try_wait() {
            Ok(Some(s)) => return Ok(s),
            Ok(None) => {}
            Err(e) => return Err(JoinError::Run(format!("waiting for the gateway: {e}"))),
        }
        for p in procs.iter_mut().skip(1) {
            let _ = p.child.try_wait();
        }
        std::thread::sleep(Duration::from_millis(if start.elapsed() < Duration::from_secs(1) { 5 } else { 20 }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joined_line() {
        assert_eq!(
            parse_joined("joined r-1 futex /tmp/cordon-join-r-1.toml"),
            Some(("r-1".into(), "futex".into(), PathBuf::from("/tmp/cordon-join-r-1.toml")))
        );
        assert_eq!(parse_joined("hello"), None);
    }
}
