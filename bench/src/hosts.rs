//! `cordon bench hosts`: the tick of the scenario's mission with part of the agents on a
//! second host behind the gateway (`scripts/two-hosts.sh`: a private mount namespace,
//! one Zenoh TCP session on 127.0.0.1) against all on one host, alternating in one
//! session. Tick latency as the world measures it (frame published to the last control
//! in, `summary.json` `tick_latency_us`), in microseconds.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::BenchError;

/// What to measure.
#[derive(Debug, Clone)]
pub struct HostsConfig {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Its seed.
    pub seed: u64,
    /// Pairs of runs (local, two hosts), the order alternating.
    pub rounds: u32,
    /// The agents on the second host (`CORDON_REMOTE` of the script; None: its default).
    pub remote: Option<String>,
    /// `--set` overrides.
    pub set: Vec<String>,
    /// The two-host runs over TLS (`CORDON_TLS=1` of the script).
    pub tls: bool,
    /// The two-host runs with user/password authentication (`CORDON_AUTH=1`).
    pub auth: bool,
}

/// One run's tick latency (us).
#[derive(Debug, Clone, Copy)]
pub struct Tick {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
}

/// Every round's pair.
#[derive(Debug, Clone)]
pub struct HostsReport {
    /// (all local, two hosts) per round.
    pub rounds: Vec<(Tick, Tick)>,
    /// The agents on the second host.
    pub remote: String,
    /// The session's security: `tcp`, `tls`, `tcp+auth` or `tls+auth`.
    pub security: String,
    /// Each of [`crate::hops::HOPS`]: its times (us) over every tick of the two-host runs.
    pub hops: Vec<Vec<f64>>,
}

fn tick_of(dir: &Path) -> Result<Tick, BenchError> {
    let f = dir.join("summary.json");
    let text = std::fs::read_to_string(&f).map_err(|e| BenchError::io(format!("read {}", f.display()), &e))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| BenchError::Io { op: format!("parse {}", f.display()), detail: e.to_string() })?;
    let get = |k: &str| v["tick_latency_us"][k].as_f64();
    match (get("p50"), get("p99")) {
        (Some(p50), Some(p99)) => Ok(Tick { p50, p99 }),
        _ => Err(BenchError::Io { op: format!("read {}", f.display()), detail: "no tick_latency_us".into() }),
    }
}

fn status(what: &'static str, c: &mut Command) -> Result<(), BenchError> {
    let out = c.output().map_err(|e| BenchError::io(format!("start the {what} run"), &e))?;
    if out.status.success() {
        return Ok(());
    }
    let err = String::from_utf8_lossy(&out.stderr);
    let last = err.lines().rfind(|l| l.starts_with("error")).unwrap_or("see its stderr").to_string();
    Err(BenchError::Launch { strategy: what, detail: format!("{}: {last}", out.status) })
}

/// Runs the rounds.
pub fn run(c: &HostsConfig) -> Result<HostsReport, BenchError> {
    let bin = crate::paper::bin_dir()?;
    let root = bin.parent().and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
    let script = root.join("scripts/two-hosts.sh");
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err(BenchError::Arg {
            arg: "hosts",
            value: String::new(),
            detail: "needs root (scripts/two-hosts.sh uses unshare --mount)".into(),
        });
    }
    let mut sets: Vec<String> = Vec::new();
    for s in &c.set {
        sets.push("--set".into());
        sets.push(s.clone());
    }
    let local_dir = root.join("runs/bench/hosts-local");
    let two_dir = root.join("runs/bench/hosts-two");
    // the gateways' hop logs: scripts/two-hosts.sh gives the directory to every host
    let hop_dir = root.join("runs/bench/hosts-hops");
    let mut hops = vec![Vec::new(); crate::hops::HOPS.len()];
    let seed = c.seed.to_string();
    let mut rounds = Vec::new();
    for r in 0..c.rounds {
        let mut pair = [None, None];
        let order = if r % 2 == 0 { [0, 1] } else { [1, 0] };
        for which in order {
            if which == 0 {
                let mut cmd = Command::new(bin.join("cordon"));
                cmd.arg("run").arg(&c.scenario).args(["--seed", &seed, "--force", "--out"]).arg(&local_dir);
                status("local", cmd.args(&sets).current_dir(&root))?;
                pair[0] = Some(tick_of(&local_dir)?);
            } else {
                let mut cmd = Command::new("bash");
                cmd.arg(&script).arg(&c.scenario).arg(&two_dir).arg(&seed).arg("--").arg("--force");
                cmd.args(&sets).env("CORDON_BIN", &bin).current_dir(&root);
                if let Some(remote) = &c.remote {
                    cmd.env("CORDON_REMOTE", remote);
                }
                cmd.env("CORDON_TLS", if c.tls { "1" } else { "0" }).env("CORDON_AUTH", if c.auth { "1" } else { "0" });
                let _ = std::fs::remove_dir_all(&hop_dir);
                std::fs::create_dir_all(&hop_dir)
                    .map_err(|e| BenchError::io(format!("create {}", hop_dir.display()), &e))?;
                cmd.env(cordon_bus::relay::hops::HOP_LOG_ENV, &hop_dir);
                status("two-hosts", &mut cmd)?;
                pair[1] = Some(tick_of(&two_dir)?);
                let mut stamps = crate::hops::Stamps::new();
                crate::hops::read(&hop_dir, &mut stamps)?;
                for (all, new) in hops.iter_mut().zip(crate::hops::durations(&stamps)) {
                    all.extend(new);
                }
            }
        }
        if let [Some(a), Some(b)] = pair {
            rounds.push((a, b));
        }
    }
    let security = format!("{}{}", if c.tls { "tls" } else { "tcp" }, if c.auth { "+auth" } else { "" });
    let _ = std::fs::remove_dir_all(&hop_dir);
    let remote = c.remote.clone().unwrap_or_else(|| "the script's default".into());
    Ok(HostsReport { rounds, remote, security, hops })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

impl HostsReport {
    /// The markdown table: each round, then the medians and their ratio.
    pub fn markdown(&self) -> String {
        let mut s = format!(
            "agents on the second host: {}; session: {}\n\n| round | all local p50 us | p99 us | two hosts p50 us | p99 us | p50 ratio |\n| --- | --- | --- | --- | --- | --- |\n",
            self.remote, self.security
        );
        for (i, (a, b)) in self.rounds.iter().enumerate() {
            s.push_str(&format!(
                "| {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.2} |\n",
                i + 1,
                a.p50,
                a.p99,
                b.p50,
                b.p99,
                b.p50 / a.p50
            ));
        }
        let m = |f: fn(&(Tick, Tick)) -> f64| median(self.rounds.iter().map(f).collect());
        let (a50, a99, b50, b99) = (m(|r| r.0.p50), m(|r| r.0.p99), m(|r| r.1.p50), m(|r| r.1.p99));
        s.push_str(&format!("| median | {a50:.0} | {a99:.0} | {b50:.0} | {b99:.0} | {:.2} |\n", b50 / a50));
        s.push_str(
            "\nWhere a two-host tick goes (the gateways' hop logs, every tick of every two-host run but tick 0; \
             one machine's CLOCK_MONOTONIC):\n\n| hop | p50 us | p99 us | ticks |\n| --- | --- | --- | --- |\n",
        );
        for (h, v) in crate::hops::HOPS.iter().zip(&self.hops) {
            let mut v = v.clone();
            v.sort_by(f64::total_cmp);
            let q = |q| crate::scale::quantile(&v, q).unwrap_or(f64::NAN);
            let (p50, p99) = (q(0.5), q(0.99));
            s.push_str(&format!("| {} | {p50:.0} | {p99:.0} | {} |\n", h.name, v.len()));
        }
        s
    }
}
