//! The child processes of the latency benchmark: world, coordinator, agent and
//! the two ping-pong pairs. Each writes its CLOCK_MONOTONIC timestamps into a
//! binary file of the run's work directory when it is done (nothing is written
//! or read during the measured ticks besides the clock).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::domain::bus_config;
use crate::error::BusError;
use crate::names::RunId;
use crate::spec::{BusSpec, WakeStrategy};
use crate::wire::{Control, FrameHeader, Globals, VehicleState, FLAG_ACTIVE, FLAG_ALIVE};
use crate::{AgentPort, CoordinatorPort, WorldPort};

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

/// CLOCK_MONOTONIC in nanoseconds: one clock for every process of the machine.
pub fn mono_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: valid out-pointer; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// CPU time of the calling thread in nanoseconds (a syscall, ~0.2-1 µs).
pub(crate) fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: valid out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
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

/// The control agent `id` answers to its state (checked by the world).
pub fn answer(v: &VehicleState) -> [f64; 2] {
    [v.pos[0] * 2.0, v.pos[1]]
}

/// The state the world publishes for vehicle `id` at `tick`; `salt` makes the
/// states (and so the expected [`answer`]s) of concurrent runs differ.
pub fn vehicle(tick: u64, id: u32, salt: u64) -> VehicleState {
    VehicleState {
        pos: [tick as f64 + id as f64, salt as f64],
        vel: [0.0, 0.0],
        flags: FLAG_ALIVE | FLAG_ACTIVE,
        _pad: 0,
    }
}

/// `(steal, total, idle)` jiffies of all CPUs from /proc/stat.
pub(crate) fn cpu_jiffies() -> Option<(u64, u64, u64)> {
    let s = std::fs::read_to_string("/proc/stat").ok()?;
    let line = s.lines().find(|l| l.starts_with("cpu "))?;
    let v: Vec<u64> = line.split_whitespace().skip(1).filter_map(|x| x.parse().ok()).collect();
    // user nice system idle iowait irq softirq steal (guest* are already in user)
    if v.len() < 8 {
        return None;
    }
    let total = v[..8].iter().sum();
    Some((v[7], total, v[3] + v[4]))
}

/// Pins the calling thread to `cpu` (best effort; `None`: no pinning).
pub fn pin(cpu: Option<u32>) {
    if let Some(c) = cpu {
        crate::pinning::pin_to(c);
    }
}

/// Parsed `key=value` arguments of a child.
pub(crate) struct Kv(HashMap<String, String>);

impl Kv {
    pub(crate) fn parse(args: &[String]) -> Result<Self, String> {
        let mut m = HashMap::new();
        for a in args {
            let (k, v) = a.split_once('=').ok_or_else(|| format!("bad child argument {a:?}"))?;
            m.insert(k.to_owned(), v.to_owned());
        }
        Ok(Kv(m))
    }

    fn str(&self, k: &str) -> Result<&str, String> {
        self.0.get(k).map(String::as_str).ok_or_else(|| format!("missing child argument {k}"))
    }

    fn num<T: std::str::FromStr>(&self, k: &str) -> Result<T, String> {
        let s = self.str(k)?;
        s.parse().map_err(|_| format!("bad value {s:?} for {k}"))
    }

    fn opt<T: std::str::FromStr>(&self, k: &str) -> Result<Option<T>, String> {
        if self.0.contains_key(k) {
            self.num(k).map(Some)
        } else {
            Ok(None)
        }
    }
}

/// What every lockstep child needs.
struct Common {
    spec: BusSpec,
    n: u32,
    central: bool,
    ticks: u64,
    warmup: u64,
    iters: u64,
    salt: u64,
    deadline: Duration,
    dir: PathBuf,
}

impl Common {
    fn from(kv: &Kv) -> Result<Self, String> {
        let n: u32 = kv.num("agents")?;
        let strategy: WakeStrategy = kv.str("strategy")?.parse().map_err(|e: BusError| e.to_string())?;
        let n_ugv = n.div_ceil(2);
        let mut spec = BusSpec::new(kv.str("run")?, n_ugv, n - n_ugv, strategy).map_err(|e| e.to_string())?;
        spec.pin_cores = kv.num::<u8>("pin")? != 0;
        Ok(Common {
            spec,
            n,
            central: kv.num::<u8>("central")? != 0,
            ticks: kv.num("ticks")?,
            warmup: kv.num("warmup")?,
            iters: kv.num("iters")?,
            salt: kv.num("salt")?,
            deadline: Duration::from_millis(kv.num("deadline_ms")?),
            dir: PathBuf::from(kv.str("dir")?),
        })
    }

    fn total(&self) -> u64 {
        self.warmup + self.ticks
    }

    /// Index of `tick` among the measured ticks.
    fn slot(&self, tick: u64) -> Option<usize> {
        (tick >= self.warmup && tick < self.total()).then(|| (tick - self.warmup) as usize)
    }
}

fn write_words(path: &Path, words: &[u64]) -> Result<(), String> {
    let mut bytes = Vec::with_capacity(words.len() * 8);
    for w in words {
        bytes.extend_from_slice(&w.to_le_bytes());
    }
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads a file written by [`write_words`].
pub(crate) fn read_words(path: &Path) -> Result<Vec<u64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8]))).collect())
}

pub(crate) fn world_file(dir: &Path) -> PathBuf {
    dir.join("world.bin")
}
pub(crate) fn coord_file(dir: &Path) -> PathBuf {
    dir.join("coordinator.bin")
}
pub(crate) fn agent_file(dir: &Path, id: u32) -> PathBuf {
    dir.join(format!("agent-{id}.bin"))
}
pub(crate) fn pingpong_file(dir: &Path, kind: &str, same_core: bool) -> PathBuf {
    dir.join(format!("pingpong-{kind}-{}.bin", if same_core { "same" } else { "cross" }))
}

/// Record buffer, filled with [`UNSET`] up front (touches every page before the run).
fn records(n: u64, width: usize) -> Vec<u64> {
    vec![UNSET; n as usize * width]
}

fn world(kv: &Kv) -> Result<ExitCode, String> {
    let c = Common::from(kv)?;
    let err = |e: BusError| format!("world: {e}");
    let mut port = WorldPort::new(&c.spec).map_err(err)?;
    port.announce_ready().map_err(err)?;
    let ready_deadline = Instant::now() + Duration::from_secs(60) + Duration::from_millis(100) * c.n;
    let report = port.wait_ready(c.central, ready_deadline).map_err(err)?;
    let ready_ns = mono_ns();
    if !report.all_ready() {
        let _ = port.publish_stop(0, 0.0);
        return Err(format!("world: not every process came up: {report}"));
    }
    let n = c.n as usize;
    let expected = vec![true; n];
    let mut vehicles: Vec<VehicleState> = (0..c.n).map(|i| vehicle(0, i, c.salt)).collect();
    let mut rec = records(c.ticks, WORLD_REC);
    let cpu0 = cpu_jiffies();
    let loop_start = mono_ns();
    let (mut missing_total, mut wrong_total) = (0u64, 0u64);
    for tick in 0..c.total() {
        for (i, v) in vehicles.iter_mut().enumerate() {
            *v = vehicle(tick, i as u32, c.salt);
        }
        let header = FrameHeader {
            tick,
            t: tick as f64 * 0.01,
            n_ugv: c.spec.limits.n_ugv,
            n_uav: c.spec.limits.n_uav,
            ..Default::default()
        };
        let cpu_a = thread_cpu_ns();
        let t0 = Instant::now();
        let w0 = mono_ns();
        port.publish_frame(&header, &vehicles).map_err(err)?;
        let w1 = mono_ns();
        let cpu_b = thread_cpu_ns();
        let got = port.collect(tick, &expected, c.central, t0 + c.deadline).map_err(err)?;
        let w2 = mono_ns();
        let cpu_c = thread_cpu_ns();
        let wrong =
            got.controls.iter().zip(&vehicles).filter(|(ctl, v)| ctl.is_some_and(|u| u != answer(v))).count() as u64;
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
    port.publish_stop(c.total(), c.total() as f64 * 0.01).map_err(err)?;
    let (ds, dt, di) = match (cpu0, cpu1) {
        (Some(a), Some(b)) => (b.0 - a.0, b.1 - a.1, b.2 - a.2),
        _ => (0, 0, 0),
    };
    let mut words = vec![MAGIC, ready_ns, loop_start, loop_end, ds, dt, di, c.ticks];
    words.extend_from_slice(&rec);
    write_words(&world_file(&c.dir), &words)?;
    if missing_total + wrong_total > 0 {
        eprintln!("latency world: {missing_total} missing and {wrong_total} wrong controls");
    }
    Ok(ExitCode::SUCCESS)
}

fn agent(kv: &Kv) -> Result<ExitCode, String> {
    let c = Common::from(kv)?;
    let id: u32 = kv.num("id")?;
    let err = |e: BusError| format!("agent {id}: {e}");
    let mut port = AgentPort::new(&c.spec, id).map_err(err)?;
    port.announce_ready().map_err(err)?;
    let mut rec = records(c.ticks, AGENT_REC);
    let mut frame: Vec<VehicleState> = Vec::with_capacity(c.n as usize);
    let idle = Duration::from_secs(180);
    let mut last = None;
    loop {
        let f = match port.wait_frame(last, Instant::now() + idle) {
            Ok(f) => f,
            Err(BusError::Stopped) => break,
            Err(e) => return Err(err(e)),
        };
        let seen = mono_ns();
        if f.is_stop() {
            break;
        }
        let tick = f.tick();
        // Like the real agent: copy the frame out of shared memory, release it.
        frame.clear();
        frame.extend_from_slice(f.vehicles());
        drop(f);
        let copied = mono_ns();
        if c.central {
            match port.wait_globals(tick, Instant::now() + c.deadline * 5) {
                Ok(_) => {}
                Err(BusError::Superseded { .. }) => {
                    last = Some(tick);
                    continue;
                }
                Err(BusError::Stopped) => break,
                Err(e) => return Err(err(e)),
            }
        }
        let globals = mono_ns();
        let v = frame.get(id as usize).copied().unwrap_or_default();
        std::hint::black_box(dummy_math(c.iters, v.pos[0]));
        let publ = mono_ns();
        port.publish_control(&Control { tick, id, _pad: 0, value: answer(&v) }).map_err(err)?;
        let sent = mono_ns();
        if let Some(s) = c.slot(tick) {
            rec[s * AGENT_REC..(s + 1) * AGENT_REC].copy_from_slice(&[tick, seen, copied, globals, publ, sent]);
        }
        last = Some(tick);
    }
    write_words(&agent_file(&c.dir, id), &rec)?;
    Ok(ExitCode::SUCCESS)
}

fn coordinator(kv: &Kv) -> Result<ExitCode, String> {
    let c = Common::from(kv)?;
    let err = |e: BusError| format!("coordinator: {e}");
    let mut port = CoordinatorPort::new(&c.spec).map_err(err)?;
    port.announce_ready().map_err(err)?;
    let mut rec = records(c.ticks, COORD_REC);
    let mut last = None;
    loop {
        let f = match port.wait_frame(last, Instant::now() + Duration::from_secs(180)) {
            Ok(f) => f,
            Err(BusError::Stopped) => break,
            Err(e) => return Err(err(e)),
        };
        let seen = mono_ns();
        if f.is_stop() {
            break;
        }
        let tick = f.tick();
        drop(f);
        let publ = mono_ns();
        port.publish_globals(&Globals { tick, gamma: tick as f64, goal_generation: 1, ..Default::default() })
            .map_err(err)?;
        let sent = mono_ns();
        if let Some(s) = c.slot(tick) {
            rec[s * COORD_REC..(s + 1) * COORD_REC].copy_from_slice(&[tick, seen, publ, sent]);
        }
        last = Some(tick);
    }
    write_words(&coord_file(&c.dir), &rec)?;
    Ok(ExitCode::SUCCESS)
}

/// Why a ping-pong process failed.
#[derive(Debug)]
pub enum PingPongError {
    /// An iceoryx2 call failed (node, services, ports, notify or wait).
    Bus(BusError),
    /// The shared futex word could not be created or mapped.
    Shm(String),
    /// The peer did not answer before the timeout.
    Timeout(&'static str),
}

impl std::fmt::Display for PingPongError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PingPongError::Bus(e) => write!(f, "ping-pong: {e}"),
            PingPongError::Shm(s) => f.write_str(s),
            PingPongError::Timeout(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for PingPongError {}

/// iceoryx2 event ping-pong over the services `cordon/<run>/ping.ev` and
/// `pong.ev`: `ping` measures `iters` round trips (returned, in ns), `pong`
/// answers until ping says stop (returns an empty vector). Gives up after `timeout`.
pub fn event_pingpong_rtt(run: &RunId, ping: bool, iters: u64, timeout: Duration) -> Result<Vec<u64>, PingPongError> {
    let iox = |op: &'static str| move |e: &dyn std::fmt::Debug| PingPongError::Bus(BusError::iox(op, e));
    let config = bus_config(run).map_err(PingPongError::Bus)?;
    let node = NodeBuilder::new().config(&config).create::<ipc::Service>().map_err(|e| iox("node")(&e))?;
    let open = |suffix: &str| {
        let name = format!("cordon/{run}/{suffix}");
        let name = ServiceName::new(&name).map_err(|e| iox("name")(&e))?;
        node.service_builder(&name).event().open_or_create().map_err(|e| iox("open event")(&e))
    };
    let (to_peer, from_peer) = if ping { ("ping.ev", "pong.ev") } else { ("pong.ev", "ping.ev") };
    let listener = open(from_peer)?.listener_builder().create().map_err(|e| iox("listener")(&e))?;
    let notifier = open(to_peer)?.notifier_builder().create().map_err(|e| iox("notifier")(&e))?;
    let t_end = Instant::now() + timeout;
    let mut rtt = Vec::new();
    if ping {
        // wait for pong's hello
        let mut hello = false;
        while !hello {
            if Instant::now() > t_end {
                return Err(PingPongError::Timeout("event ping: pong never said hello"));
            }
            listener.timed_wait(|_| hello = true, Duration::from_millis(50)).map_err(|e| iox("wait")(&e))?;
        }
        rtt.reserve(iters as usize);
        for _ in 0..iters {
            let t0 = mono_ns();
            notifier.notify_with_custom_event_id(EventId::new(1)).map_err(|e| iox("notify")(&e))?;
            let mut got = false;
            while !got {
                listener.timed_wait(|_| got = true, Duration::from_secs(1)).map_err(|e| iox("wait")(&e))?;
                if !got && Instant::now() > t_end {
                    return Err(PingPongError::Timeout("event ping: no pong"));
                }
            }
            rtt.push(mono_ns() - t0);
        }
        let _ = notifier.notify_with_custom_event_id(EventId::new(2));
    } else {
        // hello until ping listens
        while notifier.notify().map_err(|e| iox("notify")(&e))? == 0 {
            if Instant::now() > t_end {
                return Err(PingPongError::Timeout("event pong: ping never listened"));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut stop = false;
        while !stop && Instant::now() < t_end {
            let mut pings = 0;
            listener
                .timed_wait(|ev| if ev.id.as_value() == 2 { stop = true } else { pings += 1 }, Duration::from_secs(1))
                .map_err(|e| iox("wait")(&e))?;
            for _ in 0..pings {
                notifier.notify().map_err(|e| iox("notify")(&e))?;
            }
        }
    }
    Ok(rtt)
}

/// iceoryx2 event ping-pong child: `ping` measures the round trips, `pong` answers.
fn event_pingpong(kv: &Kv, ping: bool) -> Result<ExitCode, String> {
    pin(kv.opt("cpu")?);
    let iters: u64 = kv.num("iters")?;
    let run = RunId::new(kv.str("run")?).map_err(|e| e.to_string())?;
    let dir = PathBuf::from(kv.str("dir")?);
    let rtt = event_pingpong_rtt(&run, ping, iters, Duration::from_secs(60)).map_err(|e| e.to_string())?;
    if ping {
        write_words(&pingpong_file(&dir, "event", kv.str("same")? == "1"), &rtt)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// A raw `futex(2)` call on `word` (`FUTEX_WAIT` / `FUTEX_WAKE` with `val`,
/// optional relative timeout); the result is ignored.
pub fn futex_op(word: &AtomicU32, op: i32, val: u32, timeout: Option<Duration>) {
    let ts = timeout
        .map(|t| libc::timespec { tv_sec: t.as_secs() as libc::time_t, tv_nsec: t.subsec_nanos() as libc::c_long });
    let tsp = ts.as_ref().map_or(core::ptr::null(), |t| t as *const libc::timespec);
    // SAFETY: word lives in a shared mapping for the whole call.
    unsafe {
        libc::syscall(libc::SYS_futex, word.as_ptr(), op, val, tsp, core::ptr::null::<u32>(), 0u32);
    }
}

/// Raw futex ping-pong on one shared word (the shared memory object
/// `/cordon.<run>.pingpong`): ping writes odd values, pong even. `ping` measures
/// `iters` round trips (returned, in ns) and unlinks the object, `pong` answers
/// (returns an empty vector). Gives up after `timeout`.
pub fn futex_pingpong_rtt(run: &str, ping: bool, iters: u32, timeout: Duration) -> Result<Vec<u64>, PingPongError> {
    let name =
        std::ffi::CString::new(format!("/cordon.{run}.pingpong")).map_err(|e| PingPongError::Shm(e.to_string()))?;
    // SAFETY: plain libc calls; the mapping is never unmapped (the process exits).
    let word: &AtomicU32 = unsafe {
        let fd = libc::shm_open(name.as_ptr(), libc::O_RDWR | libc::O_CREAT, 0o600);
        if fd < 0 || libc::ftruncate(fd, 4096) != 0 {
            return Err(PingPongError::Shm(format!("futex ping-pong: shm_open: {}", std::io::Error::last_os_error())));
        }
        let p = libc::mmap(core::ptr::null_mut(), 4096, libc::PROT_READ | libc::PROT_WRITE, libc::MAP_SHARED, fd, 0);
        libc::close(fd);
        if p == libc::MAP_FAILED {
            return Err(PingPongError::Shm("futex ping-pong: mmap failed".into()));
        }
        &*(p as *const AtomicU32)
    };
    let t_end = Instant::now() + timeout;
    let wait_for = |want: u32| -> bool {
        loop {
            let v = word.load(Ordering::Acquire);
            if v == want {
                return true;
            }
            if Instant::now() > t_end {
                return false;
            }
            futex_op(word, libc::FUTEX_WAIT, v, Some(Duration::from_millis(100)));
        }
    };
    // pong announces itself with HELLO
    const HELLO: u32 = 1_000_000_000;
    let mut rtt = Vec::new();
    if ping {
        if !wait_for(HELLO) {
            return Err(PingPongError::Timeout("futex ping: no pong"));
        }
        word.store(0, Ordering::Release);
        rtt.reserve(iters as usize);
        for i in 0..iters {
            let t0 = mono_ns();
            word.store(2 * i + 1, Ordering::Release);
            futex_op(word, libc::FUTEX_WAKE, 1, None);
            if !wait_for(2 * i + 2) {
                return Err(PingPongError::Timeout("futex ping: pong stopped answering"));
            }
            rtt.push(mono_ns() - t0);
        }
        // SAFETY: our own name.
        unsafe { libc::shm_unlink(name.as_ptr()) };
    } else {
        word.store(HELLO, Ordering::Release);
        futex_op(word, libc::FUTEX_WAKE, 1, None);
        for i in 0..iters {
            if !wait_for(2 * i + 1) {
                return Err(PingPongError::Timeout("futex pong: ping stopped"));
            }
            word.store(2 * i + 2, Ordering::Release);
            futex_op(word, libc::FUTEX_WAKE, 1, None);
        }
    }
    Ok(rtt)
}

/// Raw futex ping-pong child (see [`futex_pingpong_rtt`]).
fn futex_pingpong(kv: &Kv, ping: bool) -> Result<ExitCode, String> {
    pin(kv.opt("cpu")?);
    let iters: u32 = kv.num("iters")?;
    let dir = PathBuf::from(kv.str("dir")?);
    let rtt = futex_pingpong_rtt(kv.str("run")?, ping, iters, Duration::from_secs(60)).map_err(|e| e.to_string())?;
    if ping {
        write_words(&pingpong_file(&dir, "futex", kv.str("same")? == "1"), &rtt)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs child `role` with `key=value` arguments.
pub(crate) fn run_role(role: &str, args: &[String]) -> ExitCode {
    set_log_level(LogLevel::Warn);
    let r = Kv::parse(args).and_then(|kv| match role {
        "world" => world(&kv),
        "agent" => agent(&kv),
        "coordinator" => coordinator(&kv),
        "event-ping" => event_pingpong(&kv, true),
        "event-pong" => event_pingpong(&kv, false),
        "futex-ping" => futex_pingpong(&kv, true),
        "futex-pong" => futex_pingpong(&kv, false),
        r => Err(format!("unknown latency child role {r:?}")),
    });
    match r {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cordon latency child {role}: {e}");
            ExitCode::from(10)
        }
    }
}
