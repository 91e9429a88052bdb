//! `cordon-bench paper`: the scenario's whole mission (`run.stop_on_detection = false`)
//! as real processes — 1 world + 1 coordinator + one per vehicle, 43 for the paper,
//! started by `cordon::launch` exactly as `cordon run` does — once with the futex
//! wake-ups and once with the naive iceoryx2 events, beside the in-process cost of
//! the same mission and the ping-pong floor, all in one run of the command.
//!
//! The processes are the production binaries `cordon-world`, `cordon-coordinator`
//! and `cordon-agent` from the directory of this executable (`cargo build --release`
//! builds them); the run directories go to `runs/bench/paper-{futex,events}/`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use cordon::{inproc, launch};
use cordon_bus::{Deadlines, WakeStrategy};

use crate::latency::{self, HostInfo, LatencyConfig, PingPong};
use crate::BenchError;

/// One multi-process run, as its `summary.json` reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRow {
    /// The wake-up strategy.
    pub strategy: WakeStrategy,
    /// Ticks flown.
    pub ticks: u64,
    /// World-measured tick latency (µs): frame published to last control received.
    pub p50: f64,
    /// 99th percentile (µs).
    pub p99: f64,
    /// Largest (µs).
    pub max: f64,
}

/// What [`run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperReport {
    /// The seed.
    pub seed: u64,
    /// Processes of a multi-process run.
    pub processes: usize,
    /// The machine.
    pub host: HostInfo,
    /// Futex, then events.
    pub designs: Vec<DesignRow>,
    /// Ticks of the in-process mission.
    pub inproc_ticks: u64,
    /// Its mean wall time per tick (µs), every role in one thread.
    pub inproc_us: f64,
    /// The ping-pong floor ([`latency::floor`]).
    pub floor: Vec<PingPong>,
}

fn summary(dir: &Path) -> Result<serde_json::Value, BenchError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| BenchError::io(format!("read {}", path.display()), &e))?;
    serde_json::from_str(&text)
        .map_err(|e| BenchError::Io { op: format!("parse {}", path.display()), detail: e.to_string() })
}

/// The directory of this executable, where the production binaries are.
pub(crate) fn bin_dir() -> Result<PathBuf, BenchError> {
    let exe = std::env::current_exe().map_err(|e| BenchError::io("current_exe", &e))?;
    let dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
    for b in ["cordon-world", "cordon-coordinator", "cordon-agent"] {
        if !dir.join(b).exists() {
            return Err(BenchError::Io {
                op: format!("find {}", dir.join(b).display()),
                detail: "not built (cargo build --release builds every binary)".into(),
            });
        }
    }
    Ok(dir)
}

/// Runs the comparison for the scenario at `path` (`set`: scenario overrides).
pub fn run(path: &Path, seed: u64, set: &[String]) -> Result<PaperReport, BenchError> {
    let mut set = set.to_vec();
    set.push("run.stop_on_detection=false".into());
    let m = crate::load(path, seed, &set)?;
    let bin_dir = bin_dir()?;
    let t0 = Instant::now();
    let w = inproc::run(&m, &mut [], |_| true).map_err(|e| BenchError::Mission { seed, detail: e.to_string() })?;
    let inproc_us = t0.elapsed().as_secs_f64() * 1e6 / w.tick().max(1) as f64;
    let mut designs = Vec::new();
    for strategy in [WakeStrategy::Futex, WakeStrategy::Events] {
        let out = PathBuf::from("runs/bench").join(format!("paper-{strategy}"));
        let opts = launch::LaunchOpts {
            listen: Vec::new(),
            bin_dir: bin_dir.clone(),
            out: out.clone(),
            run_id: launch::default_run_id(&m),
            strategy,
            grace: Deadlines::default().grace,
            faults: Vec::new(),
            // the bench's own directory: each run of the bench replaces the last
            world_args: vec!["--force".into()],
            external: Vec::new(),
        };
        launch::launch(&m, &opts)
            .map_err(|e| BenchError::Launch { strategy: strategy.as_str(), detail: e.to_string() })?;
        let v = summary(&out)?;
        let l = &v["tick_latency_us"];
        let q = |k: &str| l[k].as_f64().unwrap_or(f64::NAN);
        designs.push(DesignRow {
            strategy,
            ticks: v["ticks"].as_u64().unwrap_or(0),
            p50: q("p50"),
            p99: q("p99"),
            max: q("max"),
        });
    }
    let floor = latency::floor(&LatencyConfig { pingpong_iters: 20_000, ..Default::default() })?;
    Ok(PaperReport {
        seed,
        processes: 2 + m.n_ugv() + m.n_uav(),
        host: latency::host_info(),
        designs,
        inproc_ticks: w.tick(),
        inproc_us,
        floor,
    })
}

impl PaperReport {
    /// A title line, the table (both designs, in process, the floor) and the ratio.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Paper scenario, seed {}, {} processes; {} cores ({}); one run of this command\n",
            self.seed, self.processes, self.host.cores, self.host.cpu_model
        );
        s.push_str("| design | ticks | tick p50 us | p99 us | max us |\n| --- | ---: | ---: | ---: | ---: |\n");
        for d in &self.designs {
            let name = match d.strategy {
                WakeStrategy::Futex => "futex wake-ups (ours)",
                WakeStrategy::Events => "iceoryx2 events, every agent notifies (naive)",
            };
            let _ = writeln!(s, "| {name} | {} | {:.0} | {:.0} | {:.0} |", d.ticks, d.p50, d.p99, d.max);
        }
        let _ = writeln!(
            s,
            "| in process (all roles, one thread) | {} | {:.1} (mean) | | |",
            self.inproc_ticks, self.inproc_us
        );
        for p in &self.floor {
            let _ = writeln!(
                s,
                "| ping-pong floor: {} {} | {} round trips | {:.1} | {:.1} | {:.1} |",
                p.kind,
                if p.same_core { "same core" } else { "cross core" },
                p.rtt.n,
                p.rtt.p50,
                p.rtt.p99,
                p.rtt.max
            );
        }
        if let [futex, events] = &self.designs[..] {
            let _ = writeln!(s, "\nnaive / futex p50 ratio: {:.2}", events.p50 / futex.p50);
        }
        s
    }
}
