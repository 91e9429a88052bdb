//! The synthetic lockstep latency benchmark (`cordon-bench latency`, also
//! `cordon bench latency`).
//!
//! For each agent count N and each [`WakeStrategy`] the benchmark spawns one
//! world, N agent processes and, in central mode (the default, like `cordon
//! run`: 43 processes for N = 41), one coordinator, and runs `warmup + ticks` lockstep
//! ticks with ~1 µs of dummy math per agent. Every process takes
//! CLOCK_MONOTONIC timestamps (one clock for the whole machine on Linux) at each
//! step of a tick and writes them to a file when it is done; the parent turns
//! them into the tick latency quantiles and the [`Hops`] breakdown. In the same
//! run it measures the iceoryx2-event and raw-futex ping-pong floor between two
//! processes and the in-process cost of the same math (N x the dummy math in
//! one loop, no bus).
//!
//! # Children
//!
//! The children are `cordon-bench child ROLE --flag value ...` (see
//! [`ChildLauncher`] and [`child::Role`]): the lockstep's world, coordinator and
//! agents, and the two sides of each ping-pong. Children die with the parent
//! (`PR_SET_PDEATHSIG`), live in one process group per row that is SIGKILLed on
//! a hang, and the run's iceoryx2 files are removed after each row.
//!
//! # Measured
//!
//! `cordon bench latency` (release, default config: central mode, ~1 µs of
//! math, futex pinned), this 2-core VM (Intel Xeon, no steal, other load <= 2.4 %
//! except the 512 rows, 9-19 %), 38 s in all. Tick latency in µs:
//!
//! | N   | strategy | tick p50 | p99   | p99.9 | in-process N x math |
//! |-----|----------|----------|-------|-------|---------------------|
//! | 8   | futex    | 91       | 163   | 242   | 6.5                 |
//! | 8   | events   | 120      | 227   | 1106  | 6.4                 |
//! | 41  | futex    | 218      | 373   | 1370  | 32                  |
//! | 41  | events   | 382      | 704   | 2248  | 32                  |
//! | 128 | futex    | 1013     | 1799  | 5681  | 101                 |
//! | 128 | events   | 1383     | 2583  | 8411  | 101                 |
//! | 512 | futex    | 5341     | 15471 | 26409 | 404                 |
//! | 512 | events   | 8515     | 16969 | 23349 | 406                 |
//!
//! Both cores are 85-100 % busy from N = 41 on: the tick is the CPU work of
//! every process (~10 µs per process and tick at N = 41 with futex, ~18 µs
//! with events, ~21 / 33 µs at N = 512) run one after another on 2 cores,
//! not the wake-up latency. The world's own CPU in `publish_frame` is 17-86 µs
//! with futex and 29-2500 µs with events (one datagram per listener, ~5 µs
//! each); frame -> first agent 19-240 µs; agent compute 1.1-2 µs; last control
//! -> world 6-13 µs up to N = 128, ~470-580 µs at 512 (draining 512 controls).
//! Floor: iceoryx2 event ping-pong 6.6 µs same core / 74 µs cross core, raw
//! futex 2.1 / 63 µs. Run-to-run spread on this shared VM: p50 +-15 %, tails
//! much more.

pub mod child;
mod report;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cordon_bus::{remove_run, run_leftovers, RunId, WakeStrategy, MAX_AGENTS};

pub use child::{calibrate_math, Lockstep, PingKind, PingPong as PingPongArgs, Role};
pub use report::{Hops, Quantiles, CSV_HEADER};

use crate::sys::{self, mono_ns};
use crate::BenchError;
use child::{agent_file, read_words, COORD_FILE, WORLD_FILE};

/// The first argument of a child process: `cordon-bench child ROLE ...`.
pub const CHILD_ARG: &str = "child";

/// The default agent counts: 8, 41 (the paper), 128, 512.
pub const DEFAULT_AGENTS: [u32; 4] = [8, 41, 128, 512];

/// How to start a child: `program args... ROLE --flag value...`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChildLauncher {
    /// The executable (`cordon-bench`, or anything whose `args` lead to [`child::main`]).
    pub program: PathBuf,
    /// Arguments before the role: `[CHILD_ARG]`.
    pub args: Vec<String>,
}

impl ChildLauncher {
    /// This executable with [`CHILD_ARG`] (the default).
    pub fn current_exe() -> std::io::Result<Self> {
        Ok(Self::with_program(std::env::current_exe()?))
    }

    /// `program child ...` (e.g. the `cordon-bench` binary from a test).
    pub fn with_program(program: impl Into<PathBuf>) -> Self {
        ChildLauncher { program: program.into(), args: vec![CHILD_ARG.to_owned()] }
    }

    /// Spawns child `role` with `flags` in process group `pgid` (0: a new group led by
    /// the child), SIGKILLed if this process dies; its stdout is discarded.
    fn spawn(&self, role: &str, flags: &[String], pgid: i32) -> std::io::Result<Child> {
        let mut cmd = Command::new(&self.program);
        cmd.args(&self.args).arg(role).args(flags).stdin(Stdio::null()).stdout(Stdio::null());
        sys::spawn_in_group(&mut cmd, pgid)
    }
}

/// What to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyConfig {
    /// Agent counts, one row per count and strategy ([`DEFAULT_AGENTS`]).
    pub agents: Vec<u32>,
    /// Strategies, in this order per agent count (default: futex, events).
    pub strategies: Vec<WakeStrategy>,
    /// Measured ticks per row; `None`: [`default_ticks`] of N.
    pub ticks: Option<u64>,
    /// Warm-up ticks before them; `None`: [`default_warmup`] of the ticks.
    pub warmup: Option<u64>,
    /// A coordinator publishes globals every tick and agents wait for them
    /// (like `cordon run`); false: no coordinator (`nav = "local"`).
    pub central: bool,
    /// Dummy math per agent and tick, calibrated in ns (default 1000).
    pub math_ns: u64,
    /// Round trips per ping-pong pair (4 pairs: event / futex x same / cross
    /// core); 0 skips the floor.
    pub pingpong_iters: u32,
    /// Per-tick deadline of the world's `collect` (a control later than this is missing).
    pub tick_deadline: Duration,
    /// `BusSpec::pin_cores` for the futex strategy (default true, like `cordon run`).
    pub pin_cores: bool,
    /// How to start the children; `None`: [`ChildLauncher::current_exe`].
    pub launcher: Option<ChildLauncher>,
    /// Prefix of the run ids (`PREFIX-N-fx`, `PREFIX-pp`); default `lat<pid>`.
    pub run_prefix: String,
    /// Directory for the children's record files (a fresh subdirectory per run,
    /// removed afterwards); default the system temp dir.
    pub work_dir: PathBuf,
    /// Print one progress line per row on stderr.
    pub progress: bool,
}

impl Default for LatencyConfig {
    fn default() -> Self {
        LatencyConfig {
            agents: DEFAULT_AGENTS.to_vec(),
            strategies: vec![WakeStrategy::Futex, WakeStrategy::Events],
            ticks: None,
            warmup: None,
            central: true,
            math_ns: 1000,
            pingpong_iters: 5000,
            tick_deadline: Duration::from_secs(1),
            pin_cores: true,
            launcher: None,
            run_prefix: format!("lat{}", std::process::id()),
            work_dir: std::env::temp_dir(),
            progress: false,
        }
    }
}

impl LatencyConfig {
    fn log(&self, line: String) {
        if self.progress {
            eprintln!("{line}");
        }
    }

    fn launcher(&self) -> Result<ChildLauncher, BenchError> {
        match &self.launcher {
            Some(l) => Ok(l.clone()),
            None => ChildLauncher::current_exe().map_err(|e| BenchError::io("current_exe", &e)),
        }
    }

    /// The ping-pong's run id.
    fn pingpong_run(&self) -> String {
        format!("{}-pp", self.run_prefix)
    }
}

/// Default measured ticks for N agents: 5000 up to 64 agents (enough for a
/// p99.9 of 5 samples), 2000 up to 256, then 1000. The default run (8, 41, 128,
/// 512 agents, both strategies) takes about a minute on 2 cores.
pub fn default_ticks(n: u32) -> u64 {
    match n {
        0..=64 => 5000,
        65..=256 => 2000,
        _ => 1000,
    }
}

/// Default warm-up: a tenth of the measured ticks, 20..=200.
pub fn default_warmup(ticks: u64) -> u64 {
    (ticks / 10).clamp(20, 200)
}

/// Parses an agent list such as `"8,41,128,512"` (each 1..=`MAX_AGENTS`).
pub fn parse_agents(s: &str) -> Result<Vec<u32>, String> {
    let v: Result<Vec<u32>, String> = s
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| match x.parse::<u32>() {
            Ok(n) if (1..=MAX_AGENTS).contains(&n) => Ok(n),
            _ => Err(format!("bad agent count {x:?} (1..={MAX_AGENTS})")),
        })
        .collect();
    match v {
        Ok(v) if v.is_empty() => Err("empty agent list".into()),
        r => r,
    }
}

/// The machine the numbers were measured on.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct HostInfo {
    /// CPUs this process may run on (what `nproc` prints).
    pub cores: usize,
    /// `model name` of /proc/cpuinfo.
    pub cpu_model: String,
    /// Kernel release.
    pub kernel: String,
}

/// Reads [`HostInfo`] of this machine.
pub fn host_info() -> HostInfo {
    let cpu_model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown".into());
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").map(|s| s.trim().to_owned()).unwrap_or_default();
    HostInfo { cores: sys::allowed_cpus().len().max(1), cpu_model, kernel }
}

/// One row: N agents, one strategy.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyRow {
    /// Agent processes.
    pub agents: u32,
    /// Wake-up strategy.
    pub strategy: WakeStrategy,
    /// With a coordinator.
    pub central: bool,
    /// Processes of the lockstep (agents + world + coordinator).
    pub processes: u32,
    /// Measured ticks asked for.
    pub ticks: u64,
    /// Warm-up ticks before them.
    pub warmup: u64,
    /// Measured ticks the world recorded (== `ticks` unless it failed).
    pub measured: u64,
    /// From spawning the first process until every process was ready (s).
    pub startup_s: f64,
    /// Steal time of all CPUs during the measured ticks (%), if readable.
    pub steal_pct: Option<f64>,
    /// Non-idle time of all CPUs during the measured ticks (%), if readable.
    pub cpu_busy_pct: Option<f64>,
    /// CPU time of processes other than the benchmark during the row (from
    /// spawning to reaping), % of all CPUs: a concurrent build or test shows here.
    pub other_cpu_pct: Option<f64>,
    /// World: from just before `publish_frame(t)` until `collect(t)` returned.
    pub tick: Quantiles,
    /// Where the time goes.
    pub hops: Hops,
    /// The same math in one process: N x the dummy math (+ the answer), per tick.
    pub inproc: Quantiles,
    /// Controls that did not arrive before the deadline (sum over ticks).
    pub missing: u64,
    /// Controls with a wrong value (cross-talk).
    pub wrong: u64,
    /// Ticks whose globals did not arrive (central mode).
    pub globals_missing: u64,
    /// iceoryx2 / futex files of the run left after the cleanup (`run_leftovers`).
    pub leftovers: usize,
    /// Why the row failed (a process failed or hung); the numbers are then partial.
    pub error: Option<String>,
}

/// One ping-pong pair: the floor of a wake-up between two processes.
#[derive(Debug, Clone, PartialEq)]
pub struct PingPong {
    /// `"event"` (iceoryx2 event service, the `Events` wake-up) or `"futex"` (a raw futex word).
    pub kind: &'static str,
    /// Both processes pinned to one core (else to two different cores).
    pub same_core: bool,
    /// Round trip (notify -> peer wakes -> notifies back -> wake).
    pub rtt: Quantiles,
}

/// Everything [`run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyReport {
    /// The machine.
    pub host: HostInfo,
    /// Requested math per agent (ns).
    pub math_ns: u64,
    /// Dummy math iterations per agent and tick (calibrated to `math_ns`).
    pub math_iters: u64,
    /// Rows in the order agents x strategies of the config.
    pub rows: Vec<LatencyRow>,
    /// The floor: event and futex, same core and (with 2+ cores) cross core;
    /// empty if `pingpong_iters == 0`. A pair that failed has `rtt.n == 0`.
    pub pingpong: Vec<PingPong>,
}

impl LatencyReport {
    /// Every row [`LatencyRow::ok`] and every ping-pong pair measured.
    pub fn all_ok(&self) -> bool {
        self.rows.iter().all(LatencyRow::ok) && self.pingpong.iter().all(|p| p.rtt.n > 0)
    }
}

// ---------------------------------------------------------------- parent

/// N x the agent's math in one loop, per tick.
fn inproc_tick(n: u32, iters: u64) -> Quantiles {
    let reps = (400_000 / u64::from(n).max(1)).clamp(200, 5000);
    let mut out = Vec::with_capacity(reps as usize);
    for r in 0..reps {
        let t0 = mono_ns();
        for id in 0..n {
            let v = child::vehicle(r, id, 1);
            std::hint::black_box(child::dummy_math(iters, v.pos.x));
            std::hint::black_box(child::answer(&v));
        }
        out.push(mono_ns() - t0);
    }
    Quantiles::from_ns(&mut out)
}

/// CPU time used by everything but the benchmark between two samples, in % of
/// all CPUs (clamped at 0; jiffies are coarse: +-1 % on short rows).
fn other_cpu_pct(a: (Option<(u64, u64, u64)>, f64), b: (Option<(u64, u64, u64)>, f64)) -> Option<f64> {
    let ((s0, t0, i0), (s1, t1, i1)) = (a.0?, b.0?);
    let hz = sys::jiffies_per_s();
    let total = (t1 - t0) as f64 / hz;
    let busy = ((t1 - t0) - (i1 - i0) - (s1 - s0)) as f64 / hz;
    (total > 0.0).then(|| (100.0 * (busy - (b.1 - a.1)) / total).max(0.0))
}

fn load_sample() -> (Option<(u64, u64, u64)>, f64) {
    (sys::cpu_jiffies(), sys::own_cpu_s())
}

/// A fresh empty directory for one run's record files.
fn fresh_dir(base: &Path, run: &str) -> Result<PathBuf, BenchError> {
    let dir = base.join(format!("cordon-latency-{run}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| BenchError::io(format!("create {}", dir.display()), &e))?;
    Ok(dir)
}

/// One ping-pong pair pinned to `cpus` (ping, pong).
fn pingpong(
    launcher: &ChildLauncher,
    cfg: &LatencyConfig,
    kind: PingKind,
    cpus: (u32, u32),
) -> Result<PingPong, String> {
    let run = cfg.pingpong_run();
    let run_id = RunId::new(&run).map_err(|e| e.to_string())?;
    let _ = remove_run(&run_id);
    let dir = fresh_dir(&cfg.work_dir, &run).map_err(|e| e.to_string())?;
    let same = cpus.0 == cpus.1;
    let out = dir.join(format!("pingpong-{}.bin", kind.as_str()));
    let side = |cpu, out: Option<PathBuf>| {
        PingPongArgs { kind, run: run.clone(), iters: cfg.pingpong_iters, cpu: Some(cpu), out }.to_args()
    };
    let mut pong = launcher.spawn("pong", &side(cpus.1, None), 0).map_err(|e| e.to_string())?;
    let pgid = pong.id() as i32;
    let st = match launcher.spawn("ping", &side(cpus.0, Some(out.clone())), pgid) {
        Ok(mut p) => sys::wait_or_kill(&mut p, pgid, Instant::now() + Duration::from_secs(90)),
        Err(e) => {
            sys::wait_or_kill(&mut pong, pgid, Instant::now());
            return Err(e.to_string());
        }
    };
    sys::wait_or_kill(&mut pong, pgid, Instant::now() + Duration::from_secs(5));
    let r = read_words(&out);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = remove_run(&run_id);
    let mut rtt = r.map_err(|e| format!("{} ping-pong ({st:?}): {e}", kind.as_str()))?;
    Ok(PingPong { kind: kind.as_str(), same_core: same, rtt: Quantiles::from_ns(&mut rtt) })
}

/// The floor alone: an iceoryx2-event and a raw-futex ping-pong between two
/// processes, on one core and (with 2+ cores) across two, `cfg.pingpong_iters` round
/// trips each. A pair that failed has `rtt.n == 0` (and says why on stderr with
/// `cfg.progress`).
pub fn floor(cfg: &LatencyConfig) -> Result<Vec<PingPong>, BenchError> {
    check_run_id("--run", &cfg.pingpong_run())?;
    let launcher = cfg.launcher()?;
    let cpus = sys::allowed_cpus();
    let (c0, c1) = (cpus.first().copied().unwrap_or(0), cpus.get(1).copied());
    let mut pp = Vec::new();
    for kind in [PingKind::Event, PingKind::Futex] {
        for pair in [Some((c0, c0)), c1.map(|c1| (c0, c1))].into_iter().flatten() {
            let where_ = if pair.0 == pair.1 { "same core" } else { "cross core" };
            match pingpong(&launcher, cfg, kind, pair) {
                Ok(p) => {
                    cfg.log(format!("latency: ping-pong {} {where_}: p50 {:.1} µs", kind.as_str(), p.rtt.p50));
                    pp.push(p);
                }
                Err(e) => {
                    cfg.log(format!("latency: ping-pong {} {where_}: {e}", kind.as_str()));
                    pp.push(PingPong { kind: kind.as_str(), same_core: pair.0 == pair.1, rtt: Quantiles::default() });
                }
            }
        }
    }
    Ok(pp)
}

fn check_run_id(arg: &'static str, run: &str) -> Result<RunId, BenchError> {
    RunId::new(run).map_err(|e| BenchError::Arg { arg, value: run.to_owned(), detail: e.to_string() })
}

/// A row that failed before it measured anything.
fn failed_row(mut row: LatencyRow, e: impl ToString) -> LatencyRow {
    row.error = Some(e.to_string());
    row
}

/// Runs one row; failures end up in [`LatencyRow::error`].
fn run_row(launcher: &ChildLauncher, cfg: &LatencyConfig, n: u32, strategy: WakeStrategy, iters: u64) -> LatencyRow {
    let ticks = cfg.ticks.unwrap_or_else(|| default_ticks(n));
    let warmup = cfg.warmup.unwrap_or_else(|| default_warmup(ticks));
    let mut row = LatencyRow {
        agents: n,
        strategy,
        central: cfg.central,
        processes: n + 1 + u32::from(cfg.central),
        ticks,
        warmup,
        measured: 0,
        startup_s: 0.0,
        steal_pct: None,
        cpu_busy_pct: None,
        other_cpu_pct: None,
        tick: Quantiles::default(),
        hops: Hops::default(),
        inproc: inproc_tick(n, iters),
        missing: 0,
        wrong: 0,
        globals_missing: 0,
        leftovers: 0,
        error: None,
    };
    let short = match strategy {
        WakeStrategy::Futex => "fx",
        WakeStrategy::Events => "ev",
    };
    let run = format!("{}-{n}-{short}", cfg.run_prefix);
    let run_id = match RunId::new(&run) {
        Ok(r) => r,
        Err(e) => return failed_row(row, e),
    };
    let _ = remove_run(&run_id);
    let dir = match fresh_dir(&cfg.work_dir, &run) {
        Ok(d) => d,
        Err(e) => return failed_row(row, e),
    };
    let lockstep = Lockstep {
        run: run.clone(),
        agents: n,
        strategy,
        central: cfg.central,
        ticks,
        warmup,
        iters,
        salt: u64::from(std::process::id()) * 1000 + u64::from(n),
        deadline_ms: cfg.tick_deadline.as_millis() as u64,
        no_pin: !cfg.pin_cores,
        dir: Some(dir.clone()),
    };
    let flags = lockstep.to_args();
    let mut errors = Vec::new();
    let load0 = load_sample();
    let spawn_ns = mono_ns();
    let mut world = match launcher.spawn("world", &flags, 0) {
        Ok(c) => c,
        Err(e) => return failed_row(row, format!("spawn world: {e}")),
    };
    let pgid = world.id() as i32;
    let mut others = Vec::new();
    if cfg.central {
        match launcher.spawn("coordinator", &flags, pgid) {
            Ok(c) => others.push(("coordinator".to_string(), c)),
            Err(e) => errors.push(format!("spawn coordinator: {e}")),
        }
    }
    for id in 0..n {
        let mut a = flags.clone();
        a.extend(["--id".into(), id.to_string()]);
        match launcher.spawn("agent", &a, pgid) {
            Ok(c) => others.push((format!("agent {id}"), c)),
            Err(e) => {
                errors.push(format!("spawn agent {id}: {e}"));
                break;
            }
        }
    }
    let total = ticks + warmup;
    let budget = Duration::from_secs(90)
        + Duration::from_millis(100) * n
        + Duration::from_micros(50 + 60 * u64::from(n)) * total as u32;
    match sys::wait_or_kill(&mut world, pgid, Instant::now() + budget) {
        None => errors.push(format!("the world did not finish within {} s (killed)", budget.as_secs())),
        Some(s) if !s.success() => errors.push(format!("the world failed ({s})")),
        _ => {}
    }
    let others_deadline = Instant::now() + Duration::from_secs(20);
    for (name, c) in &mut others {
        match sys::wait_or_kill(c, pgid, others_deadline) {
            Some(s) if s.success() => {}
            Some(s) => errors.push(format!("{name} failed ({s})")),
            None => errors.push(format!("{name} did not exit (killed)")),
        }
    }
    row.other_cpu_pct = other_cpu_pct(load0, load_sample());
    let world_words = read_words(&dir.join(WORLD_FILE));
    let agents: Vec<Option<Vec<u64>>> = (0..n).map(|id| read_words(&dir.join(agent_file(id))).ok()).collect();
    let coord = if cfg.central { read_words(&dir.join(COORD_FILE)).ok() } else { None };
    if cfg.central && coord.is_none() {
        errors.push("no coordinator records".into());
    }
    match world_words.and_then(|w| report::parse(&w, &agents, coord.as_deref())) {
        Ok(p) => {
            row.startup_s = p.ready_ns.saturating_sub(spawn_ns) as f64 / 1e9;
            row.steal_pct = p.steal_pct;
            row.cpu_busy_pct = p.busy_pct;
            row.tick = p.tick;
            row.hops = p.hops;
            row.missing = p.missing;
            row.wrong = p.wrong;
            row.globals_missing = p.globals_missing;
            row.measured = p.measured;
        }
        Err(e) => errors.push(e),
    }
    let missing_files = agents.iter().filter(|a| a.is_none()).count();
    if missing_files > 0 {
        errors.push(format!("{missing_files} agent(s) wrote no records"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = remove_run(&run_id) {
        errors.push(format!("remove_run: {e}"));
    }
    row.leftovers = run_leftovers(&run_id).len();
    if !errors.is_empty() {
        errors.truncate(5);
        row.error = Some(errors.join("; "));
    }
    row
}

/// Runs the whole benchmark: the ping-pong floor, then one row per agent count
/// and strategy. Row failures are reported in [`LatencyRow::error`]; `Err` only
/// if nothing could be started.
pub fn run(cfg: &LatencyConfig) -> Result<LatencyReport, BenchError> {
    let bad = |detail: String| BenchError::Arg { arg: "--agents", value: format!("{:?}", cfg.agents), detail };
    if cfg.agents.is_empty() || cfg.strategies.is_empty() {
        return Err(bad("no agents or no strategies".into()));
    }
    if let Some(&n) = cfg.agents.iter().find(|&&n| n == 0 || n > MAX_AGENTS) {
        return Err(bad(format!("{n} agents, supported: 1..={MAX_AGENTS}")));
    }
    check_run_id("--run", &format!("{}-{MAX_AGENTS}-fx", cfg.run_prefix))?;
    let launcher = cfg.launcher()?;
    let host = host_info();
    let iters = calibrate_math(cfg.math_ns);
    let pingpong = if cfg.pingpong_iters > 0 { floor(cfg)? } else { Vec::new() };
    let mut rows = Vec::new();
    for &n in &cfg.agents {
        for &s in &cfg.strategies {
            let t = Instant::now();
            let r = run_row(&launcher, cfg, n, s, iters);
            cfg.log(format!(
                "latency: N={n} {s}: {} in {:.1} s, tick p50 {:.0} µs p99 {:.0} µs{}",
                if r.ok() { "ok" } else { "FAILED" },
                t.elapsed().as_secs_f64(),
                r.tick.p50,
                r.tick.p99,
                r.error.as_deref().map(|e| format!(" ({e})")).unwrap_or_default()
            ));
            rows.push(r);
        }
    }
    Ok(LatencyReport { host, math_ns: cfg.math_ns, math_iters: iters, rows, pingpong })
}
