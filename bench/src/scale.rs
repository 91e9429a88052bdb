//! `cordon-bench scale`: how the cost of a tick grows with the fleet (issue 10).
//!
//! Every size is a cells-layout scenario made from a base (default
//! `scenarios/swarm-1k.toml`): `area.cells = k` with one UGV per guard point
//! (`2 k (k + 1)` of them, the k whose count is nearest the size asked for), the base's
//! cell side and UAVs, and `ugv.init_radius = 0.75 k W` (swarm-1k's ratio), so that the
//! vehicles start at the same density at every size and the cost per vehicle is
//! comparable. `run.max_time = ticks * dt`, `run.stop_on_detection = false`.
//!
//! - **inproc**: each size in its own child process (`cordon-bench scale-child`, hidden),
//!   so that neither memory nor caches of one size pollute the next:
//!   `cordon::inproc::run_with` on `--threads` threads, a timestamp after every tick.
//!   The tick loop (ticks 1..T) is timed apart from what comes before tick 0 (the
//!   assignment); peak RSS is the child's `VmHWM`.
//! - **procs**: the scenario as real processes, `cordon::launch` exactly as `cordon run`
//!   does (futex wake-ups); `--procs` gives approximate process counts
//!   (`2 + UGVs + UAVs`). Tick p50 / p99 are the world's histogram (`summary.json`);
//!   start-up, the tick loop and memory are watched from this side (see [`ProcsWatch`]).
//!   Each row has a deadline; past it the run's process group is killed.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cordon::{inproc, launch};
use cordon_bus::{Deadlines, WakeStrategy};
use cordon_core::model::Model;

use crate::BenchError;

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleConfig {
    /// The base scenario (a cells layout).
    pub scenario: PathBuf,
    /// Approximate UGV counts of the in-process rows.
    pub sizes: Vec<usize>,
    /// Approximate process counts of the multi-process rows.
    pub procs: Vec<usize>,
    /// Ticks per row (at least 2).
    pub ticks: u64,
    /// Threads of the in-process rows (0: every core).
    pub threads: usize,
    /// Longest a row may take (then it is killed and reported as failed).
    pub timeout: Duration,
    /// The `cordon-bench` executable that runs the in-process children.
    pub program: PathBuf,
}

/// `inproc` or `procs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Every role in one process (`cordon run --inproc`).
    Inproc,
    /// One process per role and vehicle (`cordon run`).
    Procs,
}

impl Mode {
    /// Its name in the table and the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Inproc => "inproc",
            Mode::Procs => "procs",
        }
    }
}

/// One size in one mode. A number that was not measured is None (`null` in the JSON).
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleRow {
    /// inproc or procs.
    pub mode: Mode,
    /// UGVs + UAVs.
    pub vehicles: usize,
    /// Ticks flown.
    pub ticks: u64,
    /// Ticks per second of wall time over the tick loop (tick 0 and its assignment apart).
    pub ticks_per_s: Option<f64>,
    /// µs of wall time per vehicle and tick (`1e6 / (ticks_per_s * vehicles)`).
    pub us_per_vehicle_tick: Option<f64>,
    /// Median wall time of a tick, µs (procs: the world's frame-to-last-control latency).
    pub tick_p50_us: Option<f64>,
    /// 99th percentile, µs.
    pub tick_p99_us: Option<f64>,
    /// From the start (child process / launch) to the start of tick 0, s.
    pub startup_s: Option<f64>,
    /// inproc: the child's peak RSS; procs: mean agent PSS + the world's PSS (MiB).
    pub peak_rss_mb: Option<f64>,
    /// The assignment before tick 0 (see the module docs and docs/benchmarks.md), ms.
    pub assignment_ms: Option<f64>,
    /// inproc only, not in the JSON: CPU time of the child (every thread) per vehicle
    /// and tick over the tick loop, µs — robust against the steal time and load of a
    /// shared machine, which wall time is not.
    pub cpu_us_per_vehicle_tick: Option<f64>,
    /// Why the row failed, if it did.
    pub error: Option<String>,
}

impl ScaleRow {
    fn failed(mode: Mode, vehicles: usize, error: String) -> Self {
        ScaleRow {
            mode,
            vehicles,
            ticks: 0,
            ticks_per_s: None,
            us_per_vehicle_tick: None,
            tick_p50_us: None,
            tick_p99_us: None,
            startup_s: None,
            peak_rss_mb: None,
            assignment_ms: None,
            cpu_us_per_vehicle_tick: None,
            error: Some(error),
        }
    }

    /// The row as the JSON object of `--json`: exactly the ten documented fields.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "mode": self.mode.as_str(),
            "vehicles": self.vehicles,
            "ticks": self.ticks,
            "ticks_per_s": self.ticks_per_s,
            "us_per_vehicle_tick": self.us_per_vehicle_tick,
            "tick_p50_us": self.tick_p50_us,
            "tick_p99_us": self.tick_p99_us,
            "startup_s": self.startup_s,
            "peak_rss_mb": self.peak_rss_mb,
            "assignment_ms": self.assignment_ms,
        })
    }
}

/// Every row, in-process ones first.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleReport {
    /// In the order measured.
    pub rows: Vec<ScaleRow>,
    /// Threads of the in-process rows.
    pub threads: usize,
    /// The machine.
    pub host: crate::latency::HostInfo,
}

/// The k of a k x k cells layout with one UGV per guard point (`2 k (k + 1)`) nearest
/// to `ugvs` (1..=128, the scenario's range).
pub fn cells_for(ugvs: usize) -> usize {
    (1..=128usize).min_by_key(|&k| (2 * k * (k + 1)).abs_diff(ugvs)).unwrap_or(1)
}

/// The overrides that make the base scenario `k x k` cells with one UGV per guard point.
pub fn overrides(base: &Model, k: usize, ticks: u64) -> Vec<String> {
    let s = &base.scenario;
    let radius = 0.75 * k as f64 * s.area.column_width;
    vec![
        format!("area.cells={k}"),
        format!("ugv.count={}", 2 * k * (k + 1)),
        format!("ugv.init_radius={radius:?}"),
        format!("run.max_time={:?}", ticks as f64 * base.dt()),
        "run.stop_on_detection=false".into(),
    ]
}

fn sized(cfg: &ScaleConfig, k: usize) -> Result<Model, BenchError> {
    let base = crate::load(&cfg.scenario, 1, &[])?;
    let set = overrides(&base, k, cfg.ticks);
    cordon_bus::args::load_model(&cfg.scenario, &set).map_err(|e| BenchError::Scenario(e.to_string()))
}

/// Measures every row of `cfg`. Rows that fail carry their error; only bad input
/// (the base scenario, `--ticks`) is an `Err`.
pub fn run(cfg: &ScaleConfig) -> Result<ScaleReport, BenchError> {
    if cfg.ticks < 2 {
        return Err(BenchError::Arg {
            arg: "--ticks",
            value: cfg.ticks.to_string(),
            detail: "at least 2 (tick 0 holds the assignment)".into(),
        });
    }
    let base = crate::load(&cfg.scenario, 1, &[])?;
    let n_uav = base.n_uav();
    // every size is checked before the first one runs
    let inproc_k: Vec<usize> = cfg.sizes.iter().filter(|&&n| n > 0).map(|&n| cells_for(n)).collect();
    let procs_k: Vec<usize> =
        cfg.procs.iter().filter(|&&n| n > 0).map(|&p| cells_for(p.saturating_sub(2 + n_uav))).collect();
    for &k in inproc_k.iter().chain(&procs_k) {
        sized(cfg, k)?;
    }
    let mut rows = Vec::new();
    for &k in &inproc_k {
        let vehicles = 2 * k * (k + 1) + n_uav;
        eprintln!("scale: inproc, {vehicles} vehicles ({k} x {k} cells), {} ticks", cfg.ticks);
        rows.push(inproc_row(cfg, k).unwrap_or_else(|e| ScaleRow::failed(Mode::Inproc, vehicles, e)));
    }
    for &k in &procs_k {
        let m = sized(cfg, k)?;
        let vehicles = m.n_ugv() + m.n_uav();
        eprintln!("scale: procs, {} processes, {} ticks", vehicles + 2, cfg.ticks);
        rows.push(procs_row(cfg, m).unwrap_or_else(|e| ScaleRow::failed(Mode::Procs, vehicles, e)));
    }
    for r in rows.iter().filter(|r| r.error.is_some()) {
        eprintln!("scale: {} {} vehicles failed: {}", r.mode.as_str(), r.vehicles, r.error.as_deref().unwrap_or(""));
    }
    Ok(ScaleReport { rows, threads: cfg.threads, host: crate::latency::host_info() })
}

fn threads(n: usize) -> usize {
    if n == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        n
    }
}

/// One in-process size in a child process; its answer is one JSON line on stdout.
fn inproc_row(cfg: &ScaleConfig, k: usize) -> Result<ScaleRow, String> {
    let mut cmd = Command::new(&cfg.program);
    cmd.arg("scale-child")
        .arg("--scenario")
        .arg(&cfg.scenario)
        .arg("--cells")
        .arg(k.to_string())
        .arg("--ticks")
        .arg(cfg.ticks.to_string())
        .arg("--threads")
        .arg(cfg.threads.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    let mut child = crate::sys::spawn_in_group(&mut cmd, 0)
        .map_err(|e| format!("spawn {} scale-child: {e}", cfg.program.display()))?;
    let pgid = child.id() as i32;
    // the answer is one short line: it fits the pipe, so waiting before reading is safe
    let status = crate::sys::wait_or_kill(&mut child, pgid, Instant::now() + cfg.timeout)
        .ok_or_else(|| format!("killed after {} s (--timeout-s)", cfg.timeout.as_secs()))?;
    let mut out = String::new();
    if let Some(mut so) = child.stdout.take() {
        use std::io::Read as _;
        so.read_to_string(&mut out).map_err(|e| format!("read the child's answer: {e}"))?;
    }
    if !status.success() {
        return Err(format!("the child failed ({status}); see its message above"));
    }
    let line = out.lines().last().unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(line).map_err(|e| format!("the child's answer {line:?}: {e}"))?;
    let f = |key: &str| v[key].as_f64();
    let ticks = v["ticks"].as_u64().ok_or_else(|| format!("the child's answer {line:?} has no ticks"))?;
    let vehicles = v["vehicles"].as_u64().unwrap_or(0) as usize;
    Ok(ScaleRow {
        mode: Mode::Inproc,
        vehicles,
        ticks,
        ticks_per_s: f("ticks_per_s"),
        us_per_vehicle_tick: f("ticks_per_s").map(|t| 1e6 / (t * vehicles.max(1) as f64)),
        tick_p50_us: f("tick_p50_us"),
        tick_p99_us: f("tick_p99_us"),
        startup_s: f("startup_s"),
        peak_rss_mb: f("peak_rss_mb"),
        assignment_ms: f("assignment_ms"),
        cpu_us_per_vehicle_tick: f("cpu_us_per_tick").map(|c| c / vehicles.max(1) as f64),
        error: None,
    })
}

/// The `q` quantile (nearest rank) of ascending `v`.
pub(crate) fn quantile(v: &[f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let i = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    Some(v[i])
}

/// A value of `/proc/<pid>/status` or `smaps_rollup` in kB.
fn proc_kb(path: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    line[key.len()..].split_whitespace().next()?.parse().ok()
}

/// `cordon-bench scale-child`: one size in this process; prints one JSON line.
///
/// `startup_s` counts from this function's start to the start of tick 0; the tick loop
/// is ticks 1..T, timed between the timestamps taken after each tick; `assignment_ms`
/// is the time from the runner's call to the end of tick 0, less one mean tick and less
/// the initial state's draw (timed apart), i.e. the assignment plus the runner's O(N)
/// set-up.
pub fn child(scenario: &Path, k: usize, ticks: u64, threads_arg: usize) -> Result<String, BenchError> {
    let start = Instant::now();
    let cfg = ScaleConfig {
        scenario: scenario.to_path_buf(),
        sizes: Vec::new(),
        procs: Vec::new(),
        ticks,
        threads: threads_arg,
        timeout: Duration::ZERO,
        program: PathBuf::new(),
    };
    let m = sized(&cfg, k)?;
    let t_init = Instant::now();
    cordon_core::init::initial_state(&m.scenario).map_err(|e| BenchError::Scenario(e.to_string()))?;
    let init_s = t_init.elapsed().as_secs_f64();
    let opts = inproc::Options { threads: threads(threads_arg) };
    let mut stamps: Vec<Instant> = Vec::with_capacity(ticks as usize + 1);
    let mut cpu: Vec<u64> = Vec::with_capacity(ticks as usize + 1);
    let call = Instant::now();
    let w = inproc::run_with(&m, &opts, &mut [], |_| {
        stamps.push(Instant::now());
        cpu.push(crate::sys::process_cpu_ns());
        true
    })
    .map_err(|e| BenchError::Mission { seed: m.scenario.run.seed, detail: e.to_string() })?;
    let (Some(first), Some(last)) = (stamps.first().copied(), stamps.last().copied()) else {
        return Err(BenchError::Mission { seed: m.scenario.run.seed, detail: "no tick ran".into() });
    };
    let loop_ticks = stamps.len().saturating_sub(1).max(1) as f64;
    let loop_s = (last - first).as_secs_f64();
    let mean_s = loop_s / loop_ticks;
    let mut d: Vec<f64> = stamps.windows(2).map(|w| (w[1] - w[0]).as_secs_f64() * 1e6).collect();
    d.sort_by(f64::total_cmp);
    let before0 = (first - call).as_secs_f64() - mean_s;
    let rss = proc_kb("/proc/self/status", "VmHWM:").map(|kb| kb as f64 / 1024.0);
    let v = serde_json::json!({
        "vehicles": m.n_ugv() + m.n_uav(),
        "ticks": w.tick(),
        "ticks_per_s": (loop_s > 0.0).then(|| loop_ticks / loop_s),
        "tick_p50_us": quantile(&d, 0.5),
        "tick_p99_us": quantile(&d, 0.99),
        "startup_s": (first - start).as_secs_f64() - mean_s,
        "peak_rss_mb": rss,
        "assignment_ms": (before0 - init_s).max(0.0) * 1e3,
        "cpu_us_per_tick": (cpu.last().unwrap_or(&0) - cpu.first().unwrap_or(&0)) as f64 / 1e3 / loop_ticks,
    });
    Ok(v.to_string())
}

/// The children of `ppid`: `(pid, comm)` from `/proc/<pid>/stat`.
fn children(ppid: u32) -> Vec<(u32, String)> {
    let Ok(dir) = std::fs::read_dir("/proc") else { return Vec::new() };
    let mut out = Vec::new();
    for e in dir.flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<u32>().ok()) else { continue };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { continue };
        // "pid (comm) state ppid ..."; comm may hold spaces and parentheses
        let (Some(open), Some(close)) = (stat.find('('), stat.rfind(')')) else { continue };
        let comm = stat[open + 1..close].to_string();
        let parent = stat[close + 1..].split_whitespace().nth(1).and_then(|s| s.parse::<u32>().ok());
        if parent == Some(ppid) {
            out.push((pid, comm));
        }
    }
    out
}

/// What this side sees of a multi-process run: when the world created its partial run
/// directory (every process is up: tick 0 starts next) and when it renamed it into
/// place (the last tick is done), and the peak PSS of each child.
#[derive(Debug, Default)]
struct ProcsWatch {
    tick0: Option<Instant>,
    end: Option<Instant>,
    /// pid -> (is the world, largest PSS seen in kB)
    pss: HashMap<u32, (bool, u64)>,
    world: Option<u32>,
}

impl ProcsWatch {
    fn sample(&mut self, me: u32) {
        for (pid, comm) in children(me) {
            let is_world = comm == "cordon-world";
            if is_world {
                self.world = Some(pid);
            }
            if comm != "cordon-agent" && !is_world {
                continue;
            }
            if let Some(kb) = proc_kb(&format!("/proc/{pid}/smaps_rollup"), "Pss:") {
                let e = self.pss.entry(pid).or_insert((is_world, 0));
                e.1 = e.1.max(kb);
            }
        }
    }

    /// Mean agent PSS + the world's, MiB.
    fn footprint_mb(&self) -> Option<f64> {
        let agents: Vec<u64> = self.pss.values().filter(|(w, _)| !w).map(|(_, kb)| *kb).collect();
        let world = self.pss.values().find(|(w, _)| *w).map(|(_, kb)| *kb)?;
        if agents.is_empty() {
            return None;
        }
        let mean = agents.iter().sum::<u64>() as f64 / agents.len() as f64;
        Some((mean + world as f64) / 1024.0)
    }
}

/// Whether `dir` holds an entry whose name starts with `prefix`.
fn has_entry(dir: &Path, prefix: &str) -> bool {
    std::fs::read_dir(dir)
        .map(|d| d.flatten().any(|e| e.file_name().to_str().is_some_and(|n| n.starts_with(prefix))))
        .unwrap_or(false)
}

fn procs_row(cfg: &ScaleConfig, m: Model) -> Result<ScaleRow, String> {
    let vehicles = m.n_ugv() + m.n_uav();
    let bin_dir = crate::paper::bin_dir().map_err(|e| e.to_string())?;
    let parent = PathBuf::from("runs/bench");
    std::fs::create_dir_all(&parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    let name = format!("scale-procs-{vehicles}");
    let out = parent.join(&name);
    let me = std::process::id();
    let opts = launch::LaunchOpts {
        listen: Vec::new(),
        bin_dir,
        out: out.clone(),
        run_id: format!("scale{vehicles}-{me}"),
        strategy: WakeStrategy::Futex,
        grace: Deadlines::default().grace,
        faults: Vec::new(),
        world_args: vec!["--force".into(), "--ready-timeout-s".into(), cfg.timeout.as_secs().max(1).to_string()],
        external: Vec::new(),
    };
    let partial = format!(".{name}.partial-");
    let start = Instant::now();
    let deadline = start + cfg.timeout;
    let model = m.clone();
    let handle = std::thread::spawn(move || launch::launch(&model, &opts).map_err(|e| e.to_string()));
    let mut w = ProcsWatch::default();
    let mut next_sample: Option<Instant> = None;
    let mut killed = false;
    while !handle.is_finished() {
        let now = Instant::now();
        if w.tick0.is_none() && has_entry(&parent, &partial) {
            w.tick0 = Some(now);
            next_sample = Some(now + Duration::from_millis(300));
        } else if w.tick0.is_some() && w.end.is_none() && !has_entry(&parent, &partial) {
            w.end = Some(now);
        }
        if w.end.is_none() && next_sample.is_some_and(|t| now >= t) {
            w.sample(me);
            next_sample = Some(Instant::now() + Duration::from_secs(2));
        }
        if now >= deadline && !killed {
            // the world leads the run's process group; without it, every child of ours
            let world = w.world.or_else(|| children(me).into_iter().find(|(_, c)| c == "cordon-world").map(|p| p.0));
            if let Some(pgid) = world {
                // SAFETY: kill(2) on the process group the launcher created for this run.
                unsafe { libc::kill(-(pgid as i32), libc::SIGKILL) };
            }
            killed = true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let launched = handle.join().map_err(|_| "the launcher thread panicked".to_string())?;
    if killed {
        return Err(format!("killed after {} s (--timeout-s)", cfg.timeout.as_secs()));
    }
    launched?;
    let path = out.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let s: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let ticks = s["ticks"].as_u64().ok_or_else(|| format!("{}: no ticks", path.display()))?;
    let q = |k: &str| s["tick_latency_us"][k].as_f64();
    let (p50, p99, max) = (q("p50"), q("p99"), q("max"));
    // Tick 0 holds the assignment: the world's largest latency less a median tick.
    let assignment_ms = max.zip(p50).map(|(max, p50)| (max - p50).max(0.0) / 1e3);
    let loop_s = match (w.tick0, w.end) {
        (Some(a), Some(b)) => Some((b - a).as_secs_f64() - assignment_ms.unwrap_or(0.0) / 1e3),
        _ => None,
    };
    let ticks_per_s = loop_s.filter(|&l| l > 0.0).map(|l| ticks as f64 / l);
    Ok(ScaleRow {
        mode: Mode::Procs,
        vehicles,
        ticks,
        ticks_per_s,
        us_per_vehicle_tick: ticks_per_s.map(|t| 1e6 / (t * vehicles as f64)),
        tick_p50_us: p50,
        tick_p99_us: p99,
        startup_s: w.tick0.map(|t| (t - start).as_secs_f64()),
        peak_rss_mb: w.footprint_mb(),
        assignment_ms,
        cpu_us_per_vehicle_tick: None,
        error: None,
    })
}

impl ScaleReport {
    /// A title line and one table of every row.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Scale: {} cores ({}); in process on {} thread(s); one run of this command\n",
            self.host.cores,
            self.host.cpu_model,
            threads(self.threads)
        );
        s.push_str(
            "| mode | vehicles | ticks | ticks/s | us / vehicle-tick | tick p50 us | tick p99 us | startup s | peak RSS MB | assignment ms | CPU us / vehicle-tick |\n\
             | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
        );
        let n = |v: Option<f64>, prec: usize| v.map_or_else(|| "-".to_string(), |x| format!("{x:.prec$}"));
        for r in &self.rows {
            if let Some(e) = &r.error {
                let _ = writeln!(s, "| {} | {} | failed: {e} | | | | | | | | |", r.mode.as_str(), r.vehicles);
                continue;
            }
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.mode.as_str(),
                r.vehicles,
                r.ticks,
                n(r.ticks_per_s, 1),
                n(r.us_per_vehicle_tick, 3),
                n(r.tick_p50_us, 0),
                n(r.tick_p99_us, 0),
                n(r.startup_s, 2),
                n(r.peak_rss_mb, 1),
                n(r.assignment_ms, 1),
                n(r.cpu_us_per_vehicle_tick, 3)
            );
        }
        s
    }

    /// `--json`: an array of the rows' objects ([`ScaleRow::json`]).
    pub fn json(&self) -> String {
        serde_json::Value::Array(self.rows.iter().map(ScaleRow::json).collect()).to_string()
    }

    /// No row failed.
    pub fn all_ok(&self) -> bool {
        self.rows.iter().all(|r| r.error.is_none())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_nearest_the_size() {
        assert_eq!(cells_for(250), 11);
        assert_eq!(cells_for(1000), 22);
        assert_eq!(cells_for(10_000), 70);
        assert_eq!(cells_for(60), 5);
        assert_eq!(cells_for(0), 1);
        assert_eq!(cells_for(usize::MAX), 128);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), Some(2.0));
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.99), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
