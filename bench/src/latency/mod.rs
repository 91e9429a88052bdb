//! The lockstep latency benchmark (`cordon bench latency`,
//! `cordon-busbench latency`).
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
//! The children are this very executable, re-executed with [`CHILD_ARG`] (see
//! [`ChildLauncher`]): a binary that calls [`run`] must start its `main` with
//! ```ignore
//! if let Some(code) = cordon_bus::latency::maybe_child() {
//!     return code;
//! }
//! ```
//! (before parsing its own arguments). Children die with the parent
//! (`PR_SET_PDEATHSIG`), live in one process group per row that is SIGKILLed on
//! a hang, and the run's iceoryx2 files are removed after each row.
//!
//! # Measured
//!
//! `cordon-busbench latency` (release, default config: central mode, ~1 µs of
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

mod child;
mod report;

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode, ExitStatus, Stdio};
use std::time::{Duration, Instant};

pub use report::{Hops, Quantiles, CSV_HEADER};

use crate::cleanup::{remove_run, run_leftovers};
use crate::error::BusError;
use crate::names::RunId;
use crate::spec::WakeStrategy;
use child::{agent_file, coord_file, mono_ns, pingpong_file, read_words, world_file};

/// Building blocks of the benchmark shared with the lockstep benchmark of the
/// `cordon-busbench` binary (its own child roles); not a stable API.
#[doc(hidden)]
pub mod bench {
    pub use super::child::{
        answer, dummy_math, event_pingpong_rtt, futex_op, futex_pingpong_rtt, mono_ns, pin, vehicle, PingPongError,
    };
    pub use super::{spawn_in_group, wait_or_kill};
}

/// How often [`run`] polls a child for its exit.
const POLL: Duration = Duration::from_millis(10);

/// First argument of a child process of the benchmark.
pub const CHILD_ARG: &str = "__cordon-bus-latency-child";

/// The default agent counts: 8, 41 (the paper), 128, 512.
pub const DEFAULT_AGENTS: [u32; 4] = [8, 41, 128, 512];

/// How to start a child: `program args... <role> key=value...`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChildLauncher {
    /// The executable (it must dispatch `args` to [`child_main`], e.g. through [`maybe_child`]).
    pub program: PathBuf,
    /// Arguments before the role; [`ChildLauncher::current_exe`] uses `[CHILD_ARG]`.
    pub args: Vec<String>,
}

impl ChildLauncher {
    /// This executable with [`CHILD_ARG`] (the default).
    pub fn current_exe() -> std::io::Result<Self> {
        Ok(ChildLauncher { program: std::env::current_exe()?, args: vec![CHILD_ARG.to_owned()] })
    }

    /// `program CHILD_ARG ...` (e.g. the `cordon-busbench` binary from a test).
    pub fn with_program(program: impl Into<PathBuf>) -> Self {
        ChildLauncher { program: program.into(), args: vec![CHILD_ARG.to_owned()] }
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
    pub pingpong_iters: u64,
    /// Per-tick deadline of the world's `collect` (a control later than this is missing).
    pub tick_deadline: Duration,
    /// [`crate::BusSpec::pin_cores`] for the futex strategy (default true, like `cordon run`).
    pub pin_cores: bool,
    /// How to start the children; `None`: [`ChildLauncher::current_exe`].
    pub launcher: Option<ChildLauncher>,
    /// Prefix of the run ids (`PREFIX-N-strategy`); default `lat<pid>`.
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

/// Parses an agent list such as `"8,41,128,512"`.
pub fn parse_agents(s: &str) -> Result<Vec<u32>, String> {
    let v: Result<Vec<u32>, String> = s
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| match x.parse::<u32>() {
            Ok(n) if (1..=crate::MAX_AGENTS).contains(&n) => Ok(n),
            _ => Err(format!("bad agent count {x:?} (1..={})", crate::MAX_AGENTS)),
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
    HostInfo { cores: crate::pinning::allowed_cpus(usize::MAX).len().max(1), cpu_model, kernel }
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
    /// iceoryx2 / futex files of the run left after the cleanup.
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

/// If this process was started as a child of the benchmark (`argv[1] ==
/// CHILD_ARG`), runs it and returns its exit code. Call first thing in `main`.
pub fn maybe_child() -> Option<ExitCode> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    (args.first().map(String::as_str) == Some(CHILD_ARG)).then(|| child_main(&args[1..]))
}

/// Runs a child: `args` = `<role> key=value...` (what follows [`CHILD_ARG`]).
pub fn child_main(args: &[String]) -> ExitCode {
    match args.split_first() {
        Some((role, rest)) => child::run_role(role, rest),
        None => {
            eprintln!("{CHILD_ARG}: missing role");
            ExitCode::from(2)
        }
    }
}

// ---------------------------------------------------------------- parent

/// Iterations of the dummy math that take about `ns` nanoseconds (the fastest
/// of 20 short runs, so that a preemption does not skew it).
fn calibrate_math(ns: u64) -> u64 {
    let n = 200_000u64;
    let mut best = f64::MAX;
    for _ in 0..20 {
        let t = Instant::now();
        std::hint::black_box(child::dummy_math(n, 1.0));
        best = best.min(t.elapsed().as_nanos() as f64 / n as f64);
    }
    ((ns as f64 / best.max(1e-3)) as u64).max(1)
}

/// N x the agent's math in one loop, per tick.
fn inproc_tick(n: u32, iters: u64) -> Quantiles {
    let reps = (400_000 / u64::from(n).max(1)).clamp(200, 5000);
    let mut out = Vec::with_capacity(reps as usize);
    for r in 0..reps {
        let t0 = mono_ns();
        for id in 0..n {
            let v = child::vehicle(r, id, 1);
            std::hint::black_box(child::dummy_math(iters, v.pos[0]));
            std::hint::black_box(child::answer(&v));
        }
        out.push(mono_ns() - t0);
    }
    Quantiles::from_ns(&mut out)
}

struct Spawner<'a> {
    launcher: &'a ChildLauncher,
}

impl Spawner<'_> {
    /// Spawns a child in process group `pgid` (0: a new group led by the child),
    /// SIGKILLed if the parent dies.
    fn spawn(&self, role: &str, kv: &[(String, String)], pgid: i32) -> std::io::Result<Child> {
        let mut cmd = Command::new(&self.launcher.program);
        cmd.args(&self.launcher.args)
            .arg(role)
            .args(kv.iter().map(|(k, v)| format!("{k}={v}")))
            .stdin(Stdio::null())
            .stdout(Stdio::null());
        spawn_in_group(&mut cmd, pgid)
    }
}

/// Spawns `cmd` in process group `pgid` (0: a new group led by the child); the
/// child is SIGKILLed when this process dies (`PR_SET_PDEATHSIG`) and exits
/// with 70 at once if this process is already gone.
#[doc(hidden)]
pub fn spawn_in_group(cmd: &mut Command, pgid: i32) -> std::io::Result<Child> {
    let parent = std::process::id() as i32;
    cmd.process_group(pgid);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            if libc::getppid() != parent {
                libc::_exit(70);
            }
            Ok(())
        });
    }
    cmd.spawn()
}

/// Waits for `child` (polling every `poll`) until `deadline`, then SIGKILLs the
/// group `pgid` and reaps `child`; `None` if it had to be killed.
#[doc(hidden)]
pub fn wait_or_kill(child: &mut Child, pgid: i32, deadline: Instant, poll: Duration) -> Option<ExitStatus> {
    loop {
        match child.try_wait() {
            Ok(Some(s)) => return Some(s),
            Ok(None) if Instant::now() < deadline => std::thread::sleep(poll),
            _ => {
                // SAFETY: signalling the process group we created, by id.
                unsafe { libc::kill(-pgid, libc::SIGKILL) };
                let _ = child.wait();
                return None;
            }
        }
    }
}

/// CPU seconds of this process and its reaped children.
fn own_cpu_s() -> f64 {
    let sec = |who| {
        // SAFETY: zeroed rusage is a valid out-parameter.
        let mut ru: libc::rusage = unsafe { core::mem::zeroed() };
        // SAFETY: valid pointer.
        unsafe { libc::getrusage(who, &mut ru) };
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 / 1e6;
        tv(ru.ru_utime) + tv(ru.ru_stime)
    };
    sec(libc::RUSAGE_SELF) + sec(libc::RUSAGE_CHILDREN)
}

/// CPU time used by everything but the benchmark between two samples, in % of
/// all CPUs (clamped at 0; jiffies are coarse: +-1 % on short rows).
fn other_cpu_pct(a: (Option<(u64, u64, u64)>, f64), b: (Option<(u64, u64, u64)>, f64)) -> Option<f64> {
    let ((s0, t0, i0), (s1, t1, i1)) = (a.0?, b.0?);
    // SAFETY: plain libc call.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    let total = (t1 - t0) as f64 / hz;
    let busy = ((t1 - t0) - (i1 - i0) - (s1 - s0)) as f64 / hz;
    (total > 0.0).then(|| (100.0 * (busy - (b.1 - a.1)) / total).max(0.0))
}

/// A fresh empty directory for one row's record files.
fn fresh_dir(base: &Path, name: &str) -> Result<PathBuf, BusError> {
    let dir = base.join(format!("cordon-latency-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)
        .map_err(|e| BusError::Io { op: format!("create {}", dir.display()), detail: e.to_string() })?;
    Ok(dir)
}

fn kv(pairs: &[(&str, String)]) -> Vec<(String, String)> {
    pairs.iter().map(|(k, v)| ((*k).to_owned(), v.clone())).collect()
}

fn pingpong(sp: &Spawner, cfg: &LatencyConfig, kind: &'static str, cpus: (u32, u32)) -> Result<PingPong, String> {
    let run = format!("{}-pp", cfg.run_prefix);
    let run_id = RunId::new(&run).map_err(|e| e.to_string())?;
    let _ = remove_run(&run_id);
    let dir = fresh_dir(&cfg.work_dir, &run).map_err(|e| e.to_string())?;
    let same = cpus.0 == cpus.1;
    let base = [
        ("run", run.clone()),
        ("dir", dir.display().to_string()),
        ("iters", cfg.pingpong_iters.to_string()),
        ("same", u8::from(same).to_string()),
    ];
    let with_cpu = |c: u32| {
        let mut v = kv(&base);
        v.push(("cpu".into(), c.to_string()));
        v
    };
    let mut pong = sp.spawn(&format!("{kind}-pong"), &with_cpu(cpus.1), 0).map_err(|e| e.to_string())?;
    let pgid = pong.id() as i32;
    let ping = sp.spawn(&format!("{kind}-ping"), &with_cpu(cpus.0), pgid);
    let deadline = Instant::now() + Duration::from_secs(90);
    let st = match ping {
        Ok(mut p) => wait_or_kill(&mut p, pgid, deadline, POLL),
        Err(e) => {
            wait_or_kill(&mut pong, pgid, Instant::now(), POLL);
            return Err(e.to_string());
        }
    };
    wait_or_kill(&mut pong, pgid, Instant::now() + Duration::from_secs(5), POLL);
    let r = read_words(&pingpong_file(&dir, kind, same));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = remove_run(&run_id);
    let mut rtt = r.map_err(|e| format!("{kind} ping-pong ({st:?}): {e}"))?;
    Ok(PingPong { kind, same_core: same, rtt: Quantiles::from_ns(&mut rtt) })
}

/// Runs one row; failures end up in [`LatencyRow::error`].
fn run_row(sp: &Spawner, cfg: &LatencyConfig, n: u32, strategy: WakeStrategy, iters: u64) -> LatencyRow {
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
        Err(e) => {
            row.error = Some(e.to_string());
            return row;
        }
    };
    let _ = remove_run(&run_id);
    let dir = match fresh_dir(&cfg.work_dir, &run) {
        Ok(d) => d,
        Err(e) => {
            row.error = Some(e.to_string());
            return row;
        }
    };
    let common = kv(&[
        ("run", run.clone()),
        ("agents", n.to_string()),
        ("strategy", strategy.to_string()),
        ("central", u8::from(cfg.central).to_string()),
        ("ticks", ticks.to_string()),
        ("warmup", warmup.to_string()),
        ("iters", iters.to_string()),
        ("salt", (u64::from(std::process::id()) * 1000 + u64::from(n)).to_string()),
        ("deadline_ms", cfg.tick_deadline.as_millis().to_string()),
        ("pin", u8::from(cfg.pin_cores).to_string()),
        ("dir", dir.display().to_string()),
    ]);
    let mut errors = Vec::new();
    let load0 = (child::cpu_jiffies(), own_cpu_s());
    let spawn_ns = mono_ns();
    let mut world = match sp.spawn("world", &common, 0) {
        Ok(c) => c,
        Err(e) => {
            row.error = Some(format!("spawn world: {e}"));
            return row;
        }
    };
    let pgid = world.id() as i32;
    let mut others = Vec::new();
    if cfg.central {
        match sp.spawn("coordinator", &common, pgid) {
            Ok(c) => others.push(("coordinator".to_string(), c)),
            Err(e) => errors.push(format!("spawn coordinator: {e}")),
        }
    }
    for id in 0..n {
        let mut a = common.clone();
        a.push(("id".into(), id.to_string()));
        match sp.spawn("agent", &a, pgid) {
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
    let status = wait_or_kill(&mut world, pgid, Instant::now() + budget, POLL);
    match status {
        None => errors.push(format!("the world did not finish within {} s (killed)", budget.as_secs())),
        Some(s) if !s.success() => errors.push(format!("the world failed ({s})")),
        _ => {}
    }
    let others_deadline = Instant::now() + Duration::from_secs(20);
    for (name, c) in &mut others {
        match wait_or_kill(c, pgid, others_deadline, POLL) {
            Some(s) if s.success() => {}
            Some(s) => errors.push(format!("{name} failed ({s})")),
            None => errors.push(format!("{name} did not exit (killed)")),
        }
    }
    row.other_cpu_pct = other_cpu_pct(load0, (child::cpu_jiffies(), own_cpu_s()));
    let world_words = read_words(&world_file(&dir));
    let agents: Vec<Option<Vec<u64>>> = (0..n).map(|id| read_words(&agent_file(&dir, id)).ok()).collect();
    let coord = if cfg.central { read_words(&coord_file(&dir)).ok() } else { None };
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
pub fn run(cfg: &LatencyConfig) -> Result<LatencyReport, BusError> {
    if cfg.agents.is_empty() || cfg.strategies.is_empty() {
        return Err(BusError::InvalidSize { what: "latency config", detail: "no agents or no strategies".into() });
    }
    if let Some(&n) = cfg.agents.iter().find(|&&n| n == 0 || n > crate::MAX_AGENTS) {
        return Err(BusError::InvalidSize {
            what: "latency config",
            detail: format!("{n} agents, supported: 1..={}", crate::MAX_AGENTS),
        });
    }
    RunId::new(&format!("{}-{}-fx", cfg.run_prefix, crate::MAX_AGENTS))?;
    RunId::new(&format!("{}-pp", cfg.run_prefix))?;
    let launcher = match &cfg.launcher {
        Some(l) => l.clone(),
        None => ChildLauncher::current_exe()
            .map_err(|e| BusError::Io { op: "current_exe".into(), detail: e.to_string() })?,
    };
    let sp = Spawner { launcher: &launcher };
    let host = host_info();
    let iters = calibrate_math(cfg.math_ns);
    let log = |s: String| {
        if cfg.progress {
            eprintln!("{s}");
        }
    };
    let mut pp = Vec::new();
    if cfg.pingpong_iters > 0 {
        let cpus = crate::pinning::allowed_cpus(2);
        let (c0, c1) = (cpus.first().copied().unwrap_or(0), cpus.get(1).copied());
        for kind in ["event", "futex"] {
            for pair in [Some((c0, c0)), c1.map(|c1| (c0, c1))].into_iter().flatten() {
                match pingpong(&sp, cfg, kind, pair) {
                    Ok(p) => {
                        log(format!(
                            "latency: ping-pong {kind} {}: p50 {:.1} µs",
                            if p.same_core { "same core" } else { "cross core" },
                            p.rtt.p50
                        ));
                        pp.push(p);
                    }
                    Err(e) => {
                        log(format!("latency: ping-pong {kind}: {e}"));
                        pp.push(PingPong { kind, same_core: pair.0 == pair.1, rtt: Quantiles::default() });
                    }
                }
            }
        }
    }
    let mut rows = Vec::new();
    for &n in &cfg.agents {
        for &s in &cfg.strategies {
            let t = Instant::now();
            let r = run_row(&sp, cfg, n, s, iters);
            log(format!(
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
    Ok(LatencyReport { host, math_ns: cfg.math_ns, math_iters: iters, rows, pingpong: pp })
}
