//! The child processes of the latency benchmark: `cordon-bench child ROLE ...` for the
//! lockstep (world, coordinator, agent) and the two sides of a ping-pong. Each reads
//! its flags with clap ([`Role`]), takes CLOCK_MONOTONIC timestamps at every step of a
//! tick and writes them into a binary file of the row's work directory when it is done
//! (nothing is written or read during the measured ticks besides the clock).
//!
//! The frames are synthetic but valid for the run's shape (phase `Assign`, finite
//! values): vehicle `n` of tick `t` sits at `(t + n, salt)` and must answer
//! [`answer`], so a control that crossed from another run (another salt) or tick counts
//! as `wrong`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use cordon_bus::{bus_config, AgentPort, BusError, BusSpec, CoordinatorPort, FrameMsg, RunId, WakeStrategy, WorldPort};
use cordon_core::frame::{Control, Fleet, Frame, Globals, Goals, Vehicle};
use cordon_core::index::Grid;
use cordon_core::switching::Phase;
use cordon_core::V2;
use iceoryx2::prelude::*;

use crate::sys::{cpu_jiffies, futex_wait, futex_wake, mono_ns, pin, thread_cpu_ns};
use crate::BenchError;

/// Marks a record slot that was never written (the agent skipped that tick).
pub(crate) const UNSET: u64 = u64::MAX;
/// Words per world record: tick, w0, w1, w2, missing, wrong, globals_missing,
/// world CPU time in publish_frame, world CPU time in collect.
pub(crate) const WORLD_REC: usize = 9;
/// Words of the world file header: magic, ready_ns, loop_start, loop_end,
/// steal delta, total delta, idle delta, number of records.
pub(crate) const WORLD_HDR: usize = 8;
/// Words per agent record: tick, seen, copied, globals, pub, sent.
pub(crate) const AGENT_REC: usize = 6;
/// Words per coordinator record: tick, seen, pub, sent.
pub(crate) const COORD_REC: usize = 4;
pub(crate) const MAGIC: u64 = 0xC0D0_1A7E;

/// A child role and its flags (`cordon-bench child ROLE --flag value ...`).
#[derive(Debug, Clone, clap::Subcommand)]
pub enum Role {
    /// The lockstep's world: publishes the frames, collects and checks the controls.
    World(Lockstep),
    /// Publishes goals once and globals every tick (central mode).
    Coordinator(Lockstep),
    /// One agent: copies its vehicle out of the frame, does the math, answers.
    Agent {
        /// The run's flags.
        #[command(flatten)]
        lockstep: Lockstep,
        /// Fleet-wide agent number (`0..agents`, UGVs first).
        #[arg(long)]
        id: u32,
    },
    /// Measures the round trips of a ping-pong.
    Ping(PingPong),
    /// Answers a ping.
    Pong(PingPong),
}

/// What every process of one lockstep row is started with.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Lockstep {
    /// Run id.
    #[arg(long)]
    pub run: String,
    /// Agent processes of the run (half UGVs, rounded up, then UAVs).
    #[arg(long)]
    pub agents: u32,
    /// Wake-up strategy: futex | events.
    #[arg(long, default_value = "futex")]
    pub strategy: WakeStrategy,
    /// A coordinator publishes globals every tick; agents wait for them.
    #[arg(long)]
    pub central: bool,
    /// Measured ticks (recorded).
    #[arg(long, default_value_t = 0)]
    pub ticks: u64,
    /// Warm-up ticks before them (not recorded).
    #[arg(long, default_value_t = 0)]
    pub warmup: u64,
    /// Dummy math iterations per agent and tick.
    #[arg(long, default_value_t = 0)]
    pub iters: u64,
    /// Makes the frames (and so the answers) of concurrent runs differ.
    #[arg(long, default_value_t = 0)]
    pub salt: u64,
    /// The world's per-tick deadline for the controls (ms).
    #[arg(long, default_value_t = 1000)]
    pub deadline_ms: u64,
    /// Futex: no CPU pinning (`BusSpec::pin_cores = false`).
    #[arg(long)]
    pub no_pin: bool,
    /// Where to write the record file (none: nothing is written).
    #[arg(long)]
    pub dir: Option<PathBuf>,
}

/// Which ping-pong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PingKind {
    /// An iceoryx2 event service each way (the `Events` wake-up).
    Event,
    /// A raw futex word in shared memory (the `Futex` wake-up).
    Futex,
}

impl PingKind {
    /// `"event"` / `"futex"`.
    pub fn as_str(self) -> &'static str {
        match self {
            PingKind::Event => "event",
            PingKind::Futex => "futex",
        }
    }
}

/// What both sides of a ping-pong are started with.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct PingPong {
    /// Event or futex.
    #[arg(long, value_enum)]
    pub kind: PingKind,
    /// Run id (names the services / the shared-memory object).
    #[arg(long)]
    pub run: String,
    /// Round trips.
    #[arg(long)]
    pub iters: u32,
    /// Pin to this CPU.
    #[arg(long)]
    pub cpu: Option<u32>,
    /// Ping: write the round trips (ns) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl Lockstep {
    /// The flags that make a child parse back into `self`.
    pub(crate) fn to_args(&self) -> Vec<String> {
        let mut v: Vec<String> = [
            ("--run", self.run.clone()),
            ("--agents", self.agents.to_string()),
            ("--strategy", self.strategy.to_string()),
            ("--ticks", self.ticks.to_string()),
            ("--warmup", self.warmup.to_string()),
            ("--iters", self.iters.to_string()),
            ("--salt", self.salt.to_string()),
            ("--deadline-ms", self.deadline_ms.to_string()),
        ]
        .into_iter()
        .flat_map(|(k, v)| [k.to_owned(), v])
        .collect();
        if let Some(d) = &self.dir {
            v.extend(["--dir".into(), d.display().to_string()]);
        }
        v.extend(self.central.then(|| "--central".into()));
        v.extend(self.no_pin.then(|| "--no-pin".into()));
        v
    }

    /// The run's bus spec: `agents` split into UGVs (half, rounded up) and UAVs, one column.
    pub fn spec(&self) -> Result<BusSpec, BusError> {
        let n_ugv = self.agents.div_ceil(2);
        let mut spec = BusSpec::new(&self.run, n_ugv, self.agents - n_ugv, 1, self.strategy)?;
        spec.pin_cores = !self.no_pin;
        Ok(spec)
    }

    fn total(&self) -> u64 {
        self.warmup + self.ticks
    }

    /// Index of `tick` among the measured ticks.
    fn slot(&self, tick: u64) -> Option<usize> {
        (tick >= self.warmup && tick < self.total()).then(|| (tick - self.warmup) as usize)
    }

    /// Writes the record file `name` into `--dir` (if given).
    fn write(&self, name: &str, words: &[u64]) -> Result<(), BenchError> {
        match &self.dir {
            Some(d) => write_words(&d.join(name), words),
            None => Ok(()),
        }
    }
}

impl PingPong {
    /// The flags that make a child parse back into `self`.
    pub(crate) fn to_args(&self) -> Vec<String> {
        let mut v = vec!["--kind".into(), self.kind.as_str().into(), "--run".into(), self.run.clone()];
        v.extend(["--iters".into(), self.iters.to_string()]);
        if let Some(c) = self.cpu {
            v.extend(["--cpu".into(), c.to_string()]);
        }
        if let Some(o) = &self.out {
            v.extend(["--out".into(), o.display().to_string()]);
        }
        v
    }
}

/// Dependent floating point work, `iters` iterations (~1 ns each): the agents'
/// stand-in for real computation.
pub fn dummy_math(iters: u64, seed: f64) -> f64 {
    let mut x = seed;
    for _ in 0..iters {
        x = std::hint::black_box(x * 1.000_000_1 + 1e-9);
    }
    x
}

/// Iterations of [`dummy_math`] that take about `ns` nanoseconds (the fastest of 20
/// short runs, so that a preemption does not skew it).
pub fn calibrate_math(ns: u64) -> u64 {
    let n = 200_000u64;
    let mut best = f64::MAX;
    for _ in 0..20 {
        let t = Instant::now();
        std::hint::black_box(dummy_math(n, 1.0));
        best = best.min(t.elapsed().as_nanos() as f64 / n as f64);
    }
    ((ns as f64 / best.max(1e-3)) as u64).max(1)
}

/// Vehicle number `n` of the synthetic frame of `tick`.
pub fn vehicle(tick: u64, n: u32, salt: u64) -> Vehicle {
    Vehicle { pos: V2::new(tick as f64 + f64::from(n), salt as f64), vel: V2::zeros(), alive: true }
}

/// The control an agent answers to its vehicle (the world checks it).
pub fn answer(v: &Vehicle) -> [f64; 2] {
    [v.pos.x * 2.0, v.pos.y]
}

/// Fills `f` with the synthetic frame of `tick` (keeps the vectors' memory).
pub fn synthetic_frame(f: &mut Frame, fleet: Fleet, tick: u64, salt: u64) {
    f.tick = tick;
    f.t = tick as f64 * 0.01;
    f.phase = Phase::Assign;
    f.ugvs.clear();
    f.uavs.clear();
    for n in 0..fleet.len() as u32 {
        let v = vehicle(tick, n, salt);
        if (n as usize) < fleet.n_ugv {
            f.ugvs.push(v);
        } else {
            f.uavs.push(v);
        }
    }
}

fn write_words(path: &Path, words: &[u64]) -> Result<(), BenchError> {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(path, bytes).map_err(|e| BenchError::io(format!("write {}", path.display()), &e))
}

/// Reads a file written by a child.
pub(crate) fn read_words(path: &Path) -> Result<Vec<u64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect())
}

pub(crate) const WORLD_FILE: &str = "world.bin";
pub(crate) const COORD_FILE: &str = "coordinator.bin";
pub(crate) fn agent_file(id: u32) -> String {
    format!("agent-{id}.bin")
}

/// Record buffer, filled with [`UNSET`] up front (touches every page before the run).
fn records(n: u64, width: usize) -> Vec<u64> {
    vec![UNSET; n as usize * width]
}

fn world(c: &Lockstep) -> Result<(), BenchError> {
    let spec = c.spec()?;
    let fleet = spec.shape.fleet;
    let mut port = WorldPort::new(&spec)?;
    port.announce_ready()?;
    let ready_deadline = Instant::now() + Duration::from_secs(60) + Duration::from_millis(100) * c.agents;
    let report = port.wait_ready(c.central, ready_deadline)?;
    let ready_ns = mono_ns();
    if !report.all_ready() {
        let _ = port.publish_stop(0, 0.0);
        return Err(BenchError::NotReady(report.to_string()));
    }
    let expected = vec![true; fleet.len()];
    let deadline = Duration::from_millis(c.deadline_ms);
    let mut frame = Frame { tick: 0, t: 0.0, phase: Phase::Assign, ugvs: Vec::new(), uavs: Vec::new() };
    let mut rec = records(c.ticks, WORLD_REC);
    let cpu0 = cpu_jiffies();
    let loop_start = mono_ns();
    let (mut missing_total, mut wrong_total) = (0u64, 0u64);
    for tick in 0..c.total() {
        synthetic_frame(&mut frame, fleet, tick, c.salt);
        let cpu_a = thread_cpu_ns();
        let t0 = Instant::now();
        let w0 = mono_ns();
        let pos: Vec<V2> = frame.ugvs.iter().map(|v| v.pos).collect();
        port.publish_frame(&frame, &Grid::build(&pos, |_| true, SYNTHETIC_CELL))?;
        let w1 = mono_ns();
        let cpu_b = thread_cpu_ns();
        let got = port.collect(tick, &expected, c.central, t0 + deadline)?;
        let w2 = mono_ns();
        let cpu_c = thread_cpu_ns();
        let wrong = (got.controls.iter().enumerate())
            .filter(|(n, u)| u.is_some_and(|u| u.value != answer(&vehicle(tick, *n as u32, c.salt))))
            .count() as u64;
        missing_total += got.missing.len() as u64;
        wrong_total += wrong;
        if let Some(s) = c.slot(tick) {
            rec[s * WORLD_REC..(s + 1) * WORLD_REC].copy_from_slice(&[
                tick,
                w0,
                w1,
                w2,
                got.missing.len() as u64,
                wrong,
                u64::from(got.globals_missing),
                cpu_b - cpu_a,
                cpu_c - cpu_b,
            ]);
        }
    }
    let loop_end = mono_ns();
    let cpu1 = cpu_jiffies();
    port.publish_stop(c.total(), c.total() as f64 * 0.01)?;
    let (ds, dt, di) = match (cpu0, cpu1) {
        (Some(a), Some(b)) => (b.0 - a.0, b.1 - a.1, b.2 - a.2),
        _ => (0, 0, 0),
    };
    let mut words = vec![MAGIC, ready_ns, loop_start, loop_end, ds, dt, di, c.ticks];
    words.extend_from_slice(&rec);
    c.write(WORLD_FILE, &words)?;
    if missing_total + wrong_total > 0 {
        eprintln!("latency world: {missing_total} missing and {wrong_total} wrong controls");
    }
    Ok(())
}

/// The synthetic frame's index cell side (m).
const SYNTHETIC_CELL: f64 = 200.0;

/// How long a coordinator or agent waits for the next frame before it gives up.
const IDLE: Duration = Duration::from_secs(180);

/// The next frame and when it arrived (CLOCK_MONOTONIC); None at the stop.
fn next_frame<F>(wait: impl FnOnce(Instant) -> Result<FrameMsg<F>, BusError>) -> Result<Option<(F, u64)>, BenchError> {
    match wait(Instant::now() + IDLE) {
        Ok(FrameMsg::Frame(f)) => Ok(Some((f, mono_ns()))),
        Ok(FrameMsg::Stop { .. }) | Err(BusError::Stopped) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

fn agent(c: &Lockstep, id: u32) -> Result<(), BenchError> {
    let spec = c.spec()?;
    let me = spec.shape.fleet.agent(id as usize).ok_or_else(|| BenchError::Arg {
        arg: "--id",
        value: id.to_string(),
        detail: format!("not in 0..{}", c.agents),
    })?;
    let mut port = AgentPort::new(&spec, me, c.central)?;
    port.announce_ready()?;
    if c.central && me.kind == cordon_core::frame::Kind::Ugv {
        // Like the real agent: its goal comes first (exercises the goals path).
        port.wait_goals(1, Instant::now() + IDLE)?;
    }
    let mut rec = records(c.ticks, AGENT_REC);
    let mut last = None;
    // The port hands over a view of the sample; the agent reads its own slot (and, as
    // the real agent does, the cells around it) out of shared memory.
    let mut around = Vec::new();
    let mut hint = None;
    while let Some((f, seen)) = next_frame(|dl| port.wait_frame(last, dl))? {
        let tick = f.tick();
        let v = match me.kind {
            cordon_core::frame::Kind::Ugv => f.ugv_around(me.index, hint, SYNTHETIC_CELL, &mut around).ok(),
            cordon_core::frame::Kind::Uav => f.uavs(&mut around).ok().and_then(|()| around.get(me.index).map(|e| e.1)),
        }
        .unwrap_or_else(|| vehicle(0, 0, 0));
        hint = Some(v.pos);
        drop(f);
        let copied = mono_ns();
        if c.central {
            match port.wait_globals(tick, Instant::now() + Duration::from_millis(c.deadline_ms) * 5) {
                Ok(_) => {}
                Err(BusError::Superseded { .. }) => {
                    last = Some(tick);
                    continue;
                }
                Err(BusError::Stopped) => break,
                Err(e) => return Err(e.into()),
            }
        }
        let globals = mono_ns();
        std::hint::black_box(dummy_math(c.iters, v.pos.x));
        let publ = mono_ns();
        let u = answer(&v);
        port.publish_control(&Control { tick, agent: me, value: V2::new(u[0], u[1]), answer: Default::default() })?;
        let sent = mono_ns();
        if let Some(s) = c.slot(tick) {
            rec[s * AGENT_REC..(s + 1) * AGENT_REC].copy_from_slice(&[tick, seen, copied, globals, publ, sent]);
        }
        last = Some(tick);
    }
    c.write(&agent_file(id), &rec)
}

fn coordinator(c: &Lockstep) -> Result<(), BenchError> {
    let spec = c.spec()?;
    let mut port = CoordinatorPort::new(&spec)?;
    let points = (0..spec.shape.fleet.n_ugv).map(|i| V2::new(i as f64, 0.0)).collect();
    port.publish_goals(&Goals { generation: 1, points })?;
    port.announce_ready()?;
    let mut rec = records(c.ticks, COORD_REC);
    let mut last = None;
    while let Some((f, seen)) = next_frame(|dl| port.wait_frame(last, dl))? {
        let tick = f.tick;
        let publ = mono_ns();
        port.publish_globals(&Globals {
            tick,
            gamma: tick as f64,
            log_beta: 0.0,
            phi_g: 1.0,
            gamma_a: 0.0,
            log_beta_a: 0.0,
            phase: Phase::Assign,
            goal_generation: 1,
        })?;
        let sent = mono_ns();
        if let Some(s) = c.slot(tick) {
            rec[s * COORD_REC..(s + 1) * COORD_REC].copy_from_slice(&[tick, seen, publ, sent]);
        }
        last = Some(tick);
    }
    c.write(COORD_FILE, &rec)
}

/// How long a ping-pong side waits for its peer.
const PINGPONG_TIMEOUT: Duration = Duration::from_secs(60);

/// iceoryx2 event ping-pong over the services `cordon/<run>/ping.ev` and `pong.ev`:
/// `ping` measures `iters` round trips (returned, in ns), `pong` answers until ping
/// says stop (returns an empty vector).
fn event_pingpong(run: &RunId, ping: bool, iters: u32) -> Result<Vec<u64>, BenchError> {
    let config = bus_config(run)?;
    let node = NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| BenchError::iox("node", e))?;
    let open = |suffix: &str| {
        let name = format!("cordon/{run}/{suffix}");
        let name = ServiceName::new(&name).map_err(|e| BenchError::iox("service name", e))?;
        node.service_builder(&name).event().open_or_create().map_err(|e| BenchError::iox("open event", e))
    };
    let (to_peer, from_peer) = if ping { ("ping.ev", "pong.ev") } else { ("pong.ev", "ping.ev") };
    let listener = open(from_peer)?.listener_builder().create().map_err(|e| BenchError::iox("listener", e))?;
    let notifier = open(to_peer)?.notifier_builder().create().map_err(|e| BenchError::iox("notifier", e))?;
    let t_end = Instant::now() + PINGPONG_TIMEOUT;
    let mut rtt = Vec::new();
    if ping {
        // wait for pong's hello
        let mut hello = false;
        while !hello {
            if Instant::now() > t_end {
                return Err(BenchError::Timeout("event ping: pong never said hello"));
            }
            listener.timed_wait(|_| hello = true, Duration::from_millis(50)).map_err(|e| BenchError::iox("wait", e))?;
        }
        rtt.reserve(iters as usize);
        for _ in 0..iters {
            let t0 = mono_ns();
            notifier.notify_with_custom_event_id(EventId::new(1)).map_err(|e| BenchError::iox("notify", e))?;
            let mut got = false;
            while !got {
                listener.timed_wait(|_| got = true, Duration::from_secs(1)).map_err(|e| BenchError::iox("wait", e))?;
                if !got && Instant::now() > t_end {
                    return Err(BenchError::Timeout("event ping: no pong"));
                }
            }
            rtt.push(mono_ns() - t0);
        }
        let _ = notifier.notify_with_custom_event_id(EventId::new(2));
    } else {
        // hello until ping listens
        while notifier.notify().map_err(|e| BenchError::iox("notify", e))? == 0 {
            if Instant::now() > t_end {
                return Err(BenchError::Timeout("event pong: ping never listened"));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut stop = false;
        while !stop && Instant::now() < t_end {
            let mut pings = 0;
            listener
                .timed_wait(|ev| if ev.id.as_value() == 2 { stop = true } else { pings += 1 }, Duration::from_secs(1))
                .map_err(|e| BenchError::iox("wait", e))?;
            for _ in 0..pings {
                notifier.notify().map_err(|e| BenchError::iox("notify", e))?;
            }
        }
    }
    Ok(rtt)
}

/// Raw futex ping-pong on one shared word (the shared-memory object
/// `/cordon.<run>.pingpong`, a leftover of the run if it stays): ping writes odd
/// values, pong even. `ping` measures `iters` round trips (returned, in ns) and
/// unlinks the object, `pong` answers (returns an empty vector).
fn futex_pingpong(run: &RunId, ping: bool, iters: u32) -> Result<Vec<u64>, BenchError> {
    let path = format!("/{}pingpong", run.domain_prefix());
    let shm = |e: std::io::Error| BenchError::io(format!("shm {path}"), &e);
    let name = std::ffi::CString::new(path.clone()).map_err(|e| shm(std::io::Error::other(e)))?;
    // SAFETY: plain libc calls; the mapping is never unmapped (the process exits).
    let word: &AtomicU32 = unsafe {
        let fd = libc::shm_open(name.as_ptr(), libc::O_RDWR | libc::O_CREAT, 0o600);
        if fd < 0 || libc::ftruncate(fd, 4096) != 0 {
            return Err(shm(std::io::Error::last_os_error()));
        }
        let p = libc::mmap(core::ptr::null_mut(), 4096, libc::PROT_READ | libc::PROT_WRITE, libc::MAP_SHARED, fd, 0);
        libc::close(fd);
        if p == libc::MAP_FAILED {
            return Err(shm(std::io::Error::last_os_error()));
        }
        &*(p as *const AtomicU32)
    };
    let t_end = Instant::now() + PINGPONG_TIMEOUT;
    let wait_for = |want: u32| -> bool {
        loop {
            let v = word.load(Ordering::Acquire);
            if v == want {
                return true;
            }
            if Instant::now() > t_end {
                return false;
            }
            futex_wait(word, v, Duration::from_millis(100));
        }
    };
    // pong announces itself with HELLO
    const HELLO: u32 = 1_000_000_000;
    let mut rtt = Vec::new();
    if ping {
        if !wait_for(HELLO) {
            return Err(BenchError::Timeout("futex ping: no pong"));
        }
        word.store(0, Ordering::Release);
        rtt.reserve(iters as usize);
        for i in 0..iters {
            let t0 = mono_ns();
            word.store(2 * i + 1, Ordering::Release);
            futex_wake(word);
            if !wait_for(2 * i + 2) {
                return Err(BenchError::Timeout("futex ping: pong stopped answering"));
            }
            rtt.push(mono_ns() - t0);
        }
        // SAFETY: our own name.
        unsafe { libc::shm_unlink(name.as_ptr()) };
    } else {
        word.store(HELLO, Ordering::Release);
        futex_wake(word);
        for i in 0..iters {
            if !wait_for(2 * i + 1) {
                return Err(BenchError::Timeout("futex pong: ping stopped"));
            }
            word.store(2 * i + 2, Ordering::Release);
            futex_wake(word);
        }
    }
    Ok(rtt)
}

fn pingpong(p: &PingPong, ping: bool) -> Result<(), BenchError> {
    if let Some(c) = p.cpu {
        pin(c);
    }
    let run = RunId::new(&p.run)?;
    let rtt = match p.kind {
        PingKind::Event => event_pingpong(&run, ping, p.iters)?,
        PingKind::Futex => futex_pingpong(&run, ping, p.iters)?,
    };
    match (&p.out, ping) {
        (Some(out), true) => write_words(out, &rtt),
        _ => Ok(()),
    }
}

/// Runs a child role; exit code 10 (and one line on stderr) if it failed.
pub fn main(role: &Role) -> ExitCode {
    set_log_level(LogLevel::Warn);
    let (name, r) = match role {
        Role::World(c) => ("world", world(c)),
        Role::Coordinator(c) => ("coordinator", coordinator(c)),
        Role::Agent { lockstep, id } => ("agent", agent(lockstep, *id)),
        Role::Ping(p) => ("ping", pingpong(p, true)),
        Role::Pong(p) => ("pong", pingpong(p, false)),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cordon-bench child {name}: {e}");
            ExitCode::from(10)
        }
    }
}
