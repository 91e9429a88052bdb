//! `cordon-busbench`: lockstep tick latency of the bus, per wake-up strategy.
//!
//! ```text
//! cordon-busbench [--agents N=41] [--ticks T=5000] [--strategy events|futex|both]
//!                 [--central] [--warmup W=200] [--deadline-ms D=1000] [--run BASE]
//!                 [--salt S] [--pingpong-iters K=20000] [--no-pingpong]
//!                 [--skip-agent ID] [--allow-missing] [--no-pin] [--spin-us US]
//! ```
//!
//! The parent spawns itself as 1 world + N agent processes (+ 1 coordinator with
//! `--central`, agents then wait for the globals of every tick) per strategy, in
//! one process group, each child with `PR_SET_PDEATHSIG = SIGKILL`. The world
//! measures each tick from just before `publish_frame` to the end of `collect`
//! and checks every control (its value is derived from the frame and the salt, so
//! cross-talk between runs would show up as `wrong`). Then two processes measure
//! the round trip of an iceoryx2 event ping-pong and of a raw futex ping-pong,
//! pinned to the same core and to different cores (the floor).
//!
//! `cordon-busbench latency ...` runs the hop-by-hop latency benchmark of
//! [`cordon_bus::latency`] (the same as `cordon bench latency`).
//!
//! Exit code 0 iff every tick of every strategy was complete and correct.
//! Children are `cordon-busbench child <role> ...` (not meant to be run by hand).
//! `cordon-busbench clean RUN...` calls `remove_run` for each run and prints the report.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use cordon_bus::latency::bench::{
    answer, dummy_math, event_pingpong_rtt, futex_pingpong_rtt, pin, spawn_in_group, vehicle, PingPongError,
};
use cordon_bus::{
    remove_run, run_leftovers, AgentPort, BusError, BusSpec, Control, CoordinatorPort, FrameHeader, Globals, RunId,
    VehicleState, WakeStrategy, WorldPort,
};
use iceoryx2::prelude::*;

// ---------------------------------------------------------------- arguments

#[derive(Debug, Clone)]
struct Args {
    agents: u32,
    ticks: u64,
    warmup: u64,
    strategies: Vec<WakeStrategy>,
    central: bool,
    deadline_ms: u64,
    run: String,
    salt: u64,
    pingpong_iters: u64,
    pingpong: bool,
    skip_agent: Option<u32>,
    allow_missing: bool,
    math_iters: u64,
    pin: bool,
    spin_us: Option<u64>,
    // child-only
    id: u32,
    cpu: Option<u32>,
}

impl Default for Args {
    fn default() -> Self {
        Args {
            agents: 41,
            ticks: 5000,
            warmup: 200,
            strategies: vec![WakeStrategy::Events, WakeStrategy::Futex],
            central: false,
            deadline_ms: 1000,
            run: format!("bb{}", std::process::id()),
            salt: u64::from(std::process::id()),
            pingpong_iters: 20_000,
            pingpong: true,
            skip_agent: None,
            allow_missing: false,
            math_iters: 0,
            pin: true,
            spin_us: None,
            id: 0,
            cpu: None,
        }
    }
}

fn parse(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut a = Args::default();
    fn val<T: std::str::FromStr>(it: &mut impl Iterator<Item = String>, flag: &str) -> Result<T, String> {
        let v = it.next().ok_or(format!("{flag} needs a value"))?;
        v.parse().map_err(|_| format!("bad value {v:?} for {flag}"))
    }
    while let Some(f) = it.next() {
        match f.as_str() {
            "--agents" => a.agents = val(&mut it, &f)?,
            "--ticks" => a.ticks = val(&mut it, &f)?,
            "--warmup" => a.warmup = val(&mut it, &f)?,
            "--strategy" => {
                let s: String = val(&mut it, &f)?;
                a.strategies = match s.as_str() {
                    "both" => vec![WakeStrategy::Events, WakeStrategy::Futex],
                    s => vec![s.parse().map_err(|e: BusError| e.to_string())?],
                }
            }
            "--central" => a.central = true,
            "--deadline-ms" => a.deadline_ms = val(&mut it, &f)?,
            "--run" => a.run = val(&mut it, &f)?,
            "--salt" => a.salt = val(&mut it, &f)?,
            "--pingpong-iters" => a.pingpong_iters = val(&mut it, &f)?,
            "--no-pingpong" => a.pingpong = false,
            "--skip-agent" => a.skip_agent = Some(val(&mut it, &f)?),
            "--allow-missing" => a.allow_missing = true,
            "--math-iters" => a.math_iters = val(&mut it, &f)?,
            "--no-pin" => a.pin = false,
            "--spin-us" => a.spin_us = Some(val(&mut it, &f)?),
            "--id" => a.id = val(&mut it, &f)?,
            "--cpu" => a.cpu = Some(val(&mut it, &f)?),
            "-h" | "--help" => return Err(USAGE.into()),
            _ => return Err(format!("unknown argument {f:?}\n{USAGE}")),
        }
    }
    if a.agents == 0 {
        return Err("--agents must be >= 1".into());
    }
    Ok(a)
}

const USAGE: &str = "usage: cordon-busbench [--agents N] [--ticks T] [--strategy events|futex|both] \
[--central] [--warmup W] [--deadline-ms D] [--run BASE] [--salt S] [--pingpong-iters K] [--no-pingpong] \
[--skip-agent ID] [--allow-missing] [--no-pin] [--spin-us US]";

/// Child flags forwarded by the parent.
fn child_flags(a: &Args, run: &str, strategy: WakeStrategy) -> Vec<String> {
    let mut v = vec![
        "--run".into(),
        run.into(),
        "--agents".into(),
        a.agents.to_string(),
        "--ticks".into(),
        a.ticks.to_string(),
        "--warmup".into(),
        a.warmup.to_string(),
        "--strategy".into(),
        strategy.to_string(),
        "--deadline-ms".into(),
        a.deadline_ms.to_string(),
        "--salt".into(),
        a.salt.to_string(),
        "--math-iters".into(),
        a.math_iters.to_string(),
        "--pingpong-iters".into(),
        a.pingpong_iters.to_string(),
    ];
    if a.central {
        v.push("--central".into());
    }
    if a.allow_missing {
        v.push("--allow-missing".into());
    }
    if !a.pin {
        v.push("--no-pin".into());
    }
    if let Some(us) = a.spin_us {
        v.extend(["--spin-us".into(), us.to_string()]);
    }
    v
}

fn spec_of(a: &Args, run: &str, strategy: WakeStrategy) -> Result<BusSpec, BusError> {
    // Split the agents into UGVs and UAVs like a scenario would.
    let n_ugv = a.agents.div_ceil(2);
    let mut spec = BusSpec::new(run, n_ugv, a.agents - n_ugv, strategy)?;
    spec.pin_cores = a.pin;
    if let Some(us) = a.spin_us {
        spec.world_spin = Duration::from_micros(us);
    }
    Ok(spec)
}

// ---------------------------------------------------------------- the math

/// Iterations of [`dummy_math`] that take about 1 µs.
fn calibrate_math() -> u64 {
    let n = 2_000_000;
    let t = Instant::now();
    std::hint::black_box(dummy_math(n, 1.0));
    let per_iter_ns = t.elapsed().as_nanos() as f64 / n as f64;
    ((1000.0 / per_iter_ns) as u64).max(1)
}

// ---------------------------------------------------------------- children

fn child_world(a: &Args, strategy: WakeStrategy) -> Result<ExitCode, BusError> {
    let spec = spec_of(a, &a.run, strategy)?;
    let n = a.agents;
    let mut world = WorldPort::new(&spec)?;
    world.announce_ready()?;
    let t_ready = Instant::now();
    let report = world.wait_ready(a.central, Instant::now() + Duration::from_secs(120))?;
    println!("READY {:.3}s {report}", t_ready.elapsed().as_secs_f64());
    if !report.all_ready() && !a.allow_missing {
        world.publish_stop(0, 0.0)?;
        return Ok(ExitCode::from(2));
    }
    let expected = vec![true; n as usize];
    let deadline = Duration::from_millis(a.deadline_ms);
    let mut lat = Vec::with_capacity(a.ticks as usize);
    let (mut missing, mut wrong, mut globals_missing) = (0u64, 0u64, 0u64);
    let mut vehicles: Vec<VehicleState> = (0..n).map(|i| vehicle(0, i, a.salt)).collect();
    let total = a.warmup + a.ticks;
    for tick in 0..total {
        for (i, v) in vehicles.iter_mut().enumerate() {
            *v = vehicle(tick, i as u32, a.salt);
        }
        let header = FrameHeader {
            tick,
            t: tick as f64 * 0.01,
            n_ugv: spec.limits.n_ugv,
            n_uav: spec.limits.n_uav,
            ..Default::default()
        };
        let t0 = Instant::now();
        world.publish_frame(&header, &vehicles)?;
        let c = world.collect(tick, &expected, a.central, t0 + deadline)?;
        let dt = t0.elapsed();
        if !c.missing.is_empty() {
            missing += c.missing.len() as u64;
            println!("MISSING tick={tick} ids={:?} waited_ms={}", c.missing, c.waited.as_millis());
        }
        if c.globals_missing {
            globals_missing += 1;
        }
        for (i, ctl) in c.controls.iter().enumerate() {
            if let Some(v) = ctl {
                if *v != answer(&vehicles[i]) {
                    wrong += 1;
                }
            }
        }
        if tick >= a.warmup {
            lat.push(dt.as_nanos() as u64);
        }
    }
    world.publish_stop(total, total as f64 * 0.01)?;
    lat.sort_unstable();
    let q = |p: usize| lat.get((lat.len() * p / 100).min(lat.len().saturating_sub(1))).copied().unwrap_or(0);
    let mean = lat.iter().sum::<u64>() / lat.len().max(1) as u64;
    println!(
        "RESULT strategy={strategy} agents={n} ticks={} p50_us={:.1} p90_us={:.1} p99_us={:.1} max_us={:.1} mean_us={:.1} missing={missing} wrong={wrong} globals_missing={globals_missing}",
        lat.len(),
        q(50) as f64 / 1e3,
        q(90) as f64 / 1e3,
        q(99) as f64 / 1e3,
        lat.last().copied().unwrap_or(0) as f64 / 1e3,
        mean as f64 / 1e3,
    );
    let ok = (missing == 0 && wrong == 0 && globals_missing == 0) || a.allow_missing;
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn child_agent(a: &Args, strategy: WakeStrategy) -> Result<ExitCode, BusError> {
    let spec = spec_of(a, &a.run, strategy)?;
    let mut port = AgentPort::new(&spec, a.id)?;
    port.announce_ready()?;
    let idle = Duration::from_secs(180);
    let mut last = None;
    let mut first = true;
    loop {
        let f = match port.wait_frame(last, Instant::now() + idle) {
            Ok(f) => f,
            Err(e) if e.is_timeout() => {
                eprintln!("agent {}: no frame for {idle:?}, exiting", a.id);
                return Ok(ExitCode::from(3));
            }
            Err(e) => return Err(e),
        };
        if f.is_stop() {
            return Ok(ExitCode::SUCCESS);
        }
        let tick = f.tick();
        let v = f.vehicles().get(a.id as usize).copied().unwrap_or_default();
        drop(f);
        std::hint::black_box(dummy_math(a.math_iters, v.pos[0]));
        if a.central {
            if first {
                // exercise the goals path once
                port.wait_goals(1, Instant::now() + Duration::from_secs(10))?;
                first = false;
            }
            match port.wait_globals(tick, Instant::now() + Duration::from_secs(5)) {
                Ok(g) if g.tick == tick => {}
                Ok(_) | Err(BusError::Superseded { .. }) => {
                    last = Some(tick);
                    continue;
                }
                Err(BusError::Stopped) => return Ok(ExitCode::SUCCESS),
                Err(e) => return Err(e),
            }
        }
        port.publish_control(&Control { tick, id: a.id, _pad: 0, value: answer(&v) })?;
        last = Some(tick);
    }
}

fn child_coordinator(a: &Args, strategy: WakeStrategy) -> Result<ExitCode, BusError> {
    let spec = spec_of(a, &a.run, strategy)?;
    let mut port = CoordinatorPort::new(&spec)?;
    let goals: Vec<[f64; 2]> = (0..spec.limits.n_ugv).map(|i| [i as f64, 0.0]).collect();
    port.publish_goals(1, &goals)?;
    port.announce_ready()?;
    let mut last = None;
    loop {
        let f = match port.wait_frame(last, Instant::now() + Duration::from_secs(180)) {
            Ok(f) => f,
            Err(e) if e.is_timeout() => return Ok(ExitCode::from(3)),
            Err(e) => return Err(e),
        };
        if f.is_stop() {
            return Ok(ExitCode::SUCCESS);
        }
        let tick = f.tick();
        drop(f);
        port.publish_globals(&Globals { tick, gamma: tick as f64, goal_generation: 1, ..Default::default() })?;
        last = Some(tick);
    }
}

/// How long a ping-pong process waits for its peer.
const PINGPONG_TIMEOUT: Duration = Duration::from_secs(30);

/// iceoryx2 event ping-pong: `ping` measures, `pong` answers.
fn child_event_pingpong(a: &Args, ping: bool) -> Result<ExitCode, BusError> {
    pin(a.cpu);
    let run = RunId::new(&a.run)?;
    pingpong_exit("event", a.cpu, ping, event_pingpong_rtt(&run, ping, a.pingpong_iters, PINGPONG_TIMEOUT))
}

/// Raw futex ping-pong on one shared word: ping writes odd values, pong even.
fn child_futex_pingpong(a: &Args, ping: bool) -> Result<ExitCode, BusError> {
    pin(a.cpu);
    let iters = a.pingpong_iters as u32;
    pingpong_exit("futex", a.cpu, ping, futex_pingpong_rtt(&a.run, ping, iters, PINGPONG_TIMEOUT))
}

/// Ping prints its `PINGPONG` line; exit code 4: the peer timed out, 5: no shared memory.
fn pingpong_exit(
    kind: &str,
    cpu: Option<u32>,
    ping: bool,
    r: Result<Vec<u64>, PingPongError>,
) -> Result<ExitCode, BusError> {
    match r {
        Ok(mut rtt) => {
            if ping {
                print_rtt(kind, cpu, &mut rtt);
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(PingPongError::Bus(e)) => Err(e),
        Err(PingPongError::Timeout(_)) => Ok(ExitCode::from(4)),
        Err(PingPongError::Shm(_)) => Ok(ExitCode::from(5)),
    }
}

fn print_rtt(kind: &str, cpu: Option<u32>, rtt: &mut [u64]) {
    rtt.sort_unstable();
    let q =
        |p: usize| rtt.get((rtt.len() * p / 100).min(rtt.len().saturating_sub(1))).copied().unwrap_or(0) as f64 / 1e3;
    println!(
        "PINGPONG kind={kind} cpus={} n={} p50_us={:.2} p99_us={:.2}",
        cpu.map_or("any".into(), |c| format!("{c}")),
        rtt.len(),
        q(50),
        q(99)
    );
}

// ---------------------------------------------------------------- parent

/// Spawns `cordon-busbench child <role> <flags>` in process group `pgid` (0: new
/// group led by the child), dying with the parent.
fn spawn(role: &str, flags: &[String], pgid: i32, stdout: Stdio) -> std::io::Result<Child> {
    let mut cmd = Command::new(std::env::current_exe()?);
    cmd.arg("child").arg(role).args(flags).stdout(stdout);
    spawn_in_group(&mut cmd, pgid)
}

/// Waits for `child` until `deadline`; SIGKILLs the whole group `pgid` after it.
fn wait_or_kill(child: &mut Child, pgid: i32, deadline: Instant) -> Option<std::process::ExitStatus> {
    cordon_bus::latency::bench::wait_or_kill(child, pgid, deadline, Duration::from_millis(5))
}

#[derive(Debug, Default, Clone)]
struct Outcome {
    result: Option<String>,
    ready: Option<String>,
    missing_lines: Vec<String>,
    ok: bool,
    leftovers: Vec<String>,
}

fn run_strategy(a: &Args, strategy: WakeStrategy) -> Outcome {
    let run = format!("{}-{}", a.run, strategy);
    let mut out = Outcome::default();
    if let Ok(r) = RunId::new(&run) {
        let _ = remove_run(&r);
    }
    let flags = child_flags(a, &run, strategy);
    let mut world = match spawn("world", &flags, 0, Stdio::piped()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("spawn world: {e}");
            return out;
        }
    };
    let pgid = world.id() as i32;
    let mut others = Vec::new();
    if a.central {
        match spawn("coordinator", &flags, pgid, Stdio::inherit()) {
            Ok(c) => others.push(c),
            Err(e) => eprintln!("spawn coordinator: {e}"),
        }
    }
    for id in 0..a.agents {
        if Some(id) == a.skip_agent {
            continue;
        }
        let mut f = flags.clone();
        f.extend(["--id".to_string(), id.to_string()]);
        match spawn("agent", &f, pgid, Stdio::inherit()) {
            Ok(c) => others.push(c),
            Err(e) => eprintln!("spawn agent {id}: {e}"),
        }
    }
    // Parse the world's output while it runs.
    let stdout = world.stdout.take();
    let reader = std::thread::spawn(move || {
        let mut lines = Vec::new();
        if let Some(s) = stdout {
            for l in BufReader::new(s).lines().map_while(Result::ok) {
                lines.push(l);
            }
        }
        lines
    });
    let budget = Duration::from_secs(180)
        + Duration::from_millis(a.deadline_ms) * 4
        + Duration::from_micros(2000) * (a.ticks + a.warmup) as u32;
    let status = wait_or_kill(&mut world, pgid, Instant::now() + budget);
    let lines = reader.join().unwrap_or_default();
    let others_deadline = Instant::now() + Duration::from_secs(20);
    let mut others_ok = true;
    for c in &mut others {
        let st = wait_or_kill(c, pgid, others_deadline);
        others_ok &= a.skip_agent.is_some() || st.is_some_and(|s| s.success());
    }
    for l in lines {
        if l.starts_with("RESULT") {
            out.result = Some(l);
        } else if l.starts_with("READY") {
            out.ready = Some(l);
        } else if l.starts_with("MISSING") {
            out.missing_lines.push(l);
        }
    }
    out.ok = status.is_some_and(|s| s.success()) && others_ok && out.result.is_some();
    if let Ok(r) = RunId::new(&run) {
        // What the processes left behind, before we clean anything.
        out.leftovers = leftovers_containing(&run);
        if let Err(e) = remove_run(&r) {
            eprintln!("remove_run {run}: {e}");
        }
        out.leftovers.extend(run_leftovers(&r).iter().map(|p| format!("(after remove_run) {}", p.display())));
    }
    out
}

/// Every entry below /dev/shm and /tmp/iceoryx2 whose path contains `needle`.
fn leftovers_containing(needle: &str) -> Vec<String> {
    fn walk(dir: &std::path::Path, needle: &str, out: &mut Vec<String>) {
        let Ok(rd) = std::fs::read_dir(dir) else { return };
        for e in rd.flatten() {
            let p = e.path();
            if p.to_string_lossy().contains(needle) {
                out.push(p.display().to_string());
            }
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                walk(&p, needle, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(std::path::Path::new("/dev/shm"), needle, &mut out);
    walk(std::path::Path::new("/tmp/iceoryx2"), needle, &mut out);
    out
}

fn field<'a>(line: &'a str, key: &str) -> &'a str {
    line.split_whitespace().find_map(|kv| kv.strip_prefix(key).and_then(|r| r.strip_prefix('='))).unwrap_or("-")
}

fn pingpong(a: &Args, kind: &str, cpus: (usize, usize)) -> Option<String> {
    let run = format!("{}-pp", a.run);
    let mut f = child_flags(a, &run, WakeStrategy::Events);
    let role = |ping: bool| format!("{kind}-{}", if ping { "ping" } else { "pong" });
    let mut fpong = f.clone();
    fpong.extend(["--cpu".into(), cpus.1.to_string()]);
    f.extend(["--cpu".into(), cpus.0.to_string()]);
    let mut pong = spawn(&role(false), &fpong, 0, Stdio::null()).ok()?;
    let pgid = pong.id() as i32;
    let mut ping = spawn(&role(true), &f, pgid, Stdio::piped()).ok()?;
    let mut line = None;
    if let Some(s) = ping.stdout.take() {
        line = BufReader::new(s).lines().map_while(Result::ok).find(|l| l.starts_with("PINGPONG"));
    }
    let deadline = Instant::now() + Duration::from_secs(60);
    wait_or_kill(&mut ping, pgid, deadline);
    wait_or_kill(&mut pong, pgid, deadline);
    if let Ok(r) = RunId::new(&run) {
        let _ = remove_run(&r);
    }
    line
}

fn parent(mut a: Args) -> ExitCode {
    if RunId::new(&format!("{}-events", a.run)).is_err() {
        eprintln!("--run must be a valid run id of at most 33 characters");
        return ExitCode::from(2);
    }
    if a.math_iters == 0 {
        a.math_iters = calibrate_math();
    }
    println!(
        "cordon-busbench: 1 world + {} agents{}, {} ticks (+{} warm-up), ~1 us math = {} iterations, deadline {} ms, futex pinning {}",
        a.agents,
        if a.central { " + 1 coordinator (central)" } else { "" },
        a.ticks,
        a.warmup,
        a.math_iters,
        a.deadline_ms,
        if a.pin { "on" } else { "off" }
    );
    let mut all_ok = true;
    let mut rows = Vec::new();
    for &s in &a.strategies.clone() {
        let t = Instant::now();
        let o = run_strategy(&a, s);
        println!(
            "[{s}] {} in {:.1}s; {}",
            if o.ok { "ok" } else { "FAILED" },
            t.elapsed().as_secs_f64(),
            o.ready.as_deref().unwrap_or("no READY line")
        );
        for m in o.missing_lines.iter().take(5) {
            println!("[{s}] {m}");
        }
        if !o.leftovers.is_empty() {
            println!("[{s}] LEFTOVERS ({}):", o.leftovers.len());
            for l in o.leftovers.iter().take(20) {
                println!("    {l}");
            }
        } else {
            println!("[{s}] no leftovers in /dev/shm or /tmp/iceoryx2");
        }
        all_ok &= o.ok;
        rows.push((s, o));
    }
    println!();
    println!("strategy  agents  ticks   p50_us   p90_us   p99_us   max_us  mean_us  missing  wrong");
    for (s, o) in &rows {
        let r = o.result.as_deref().unwrap_or("");
        println!(
            "{:<8}  {:>6}  {:>5}  {:>7}  {:>7}  {:>7}  {:>7}  {:>7}  {:>7}  {:>5}",
            s.as_str(),
            field(r, "agents"),
            field(r, "ticks"),
            field(r, "p50_us"),
            field(r, "p90_us"),
            field(r, "p99_us"),
            field(r, "max_us"),
            field(r, "mean_us"),
            field(r, "missing"),
            field(r, "wrong"),
        );
    }
    if a.pingpong {
        println!();
        println!("ping-pong round trip (2 processes)   p50_us   p99_us");
        for kind in ["event", "futex"] {
            for (label, cpus) in [("same core", (0, 0)), ("cross core", (0, 1))] {
                match pingpong(&a, kind, cpus) {
                    Some(l) => println!(
                        "{:<6} {:<29} {:>7}  {:>7}",
                        if kind == "event" { "iox2" } else { "futex" },
                        label,
                        field(&l, "p50_us"),
                        field(&l, "p99_us")
                    ),
                    None => println!("{kind} {label}: failed"),
                }
            }
        }
    }
    if all_ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// `cordon-busbench clean RUN...`: `remove_run` for each run, printing the report.
fn clean(runs: impl Iterator<Item = String>) -> ExitCode {
    let mut code = ExitCode::SUCCESS;
    for r in runs {
        match RunId::new(&r).and_then(|id| remove_run(&id)) {
            Ok(rep) => println!(
                "{r}: {} dead node(s) cleaned, services removed {:?}, tick page removed {}, swept {:?}",
                rep.dead_nodes.len(),
                rep.services_removed,
                rep.tick_page_removed,
                rep.swept
            ),
            Err(e) => {
                eprintln!("{r}: {e}");
                code = ExitCode::from(1);
            }
        }
    }
    code
}

/// `cordon-busbench latency [--agents 8,41,128,512] [--ticks N] [--warmup W]
/// [--strategy futex|events|both] [--local] [--pingpong-iters K] [--out FILE.csv]`:
/// [`cordon_bus::latency::run`], markdown on stdout, CSV to `--out`.
fn latency(mut it: impl Iterator<Item = String>) -> ExitCode {
    use cordon_bus::latency;
    let mut cfg = latency::LatencyConfig { progress: true, ..Default::default() };
    let mut out = None;
    let r = (|| -> Result<(), String> {
        fn val(it: &mut impl Iterator<Item = String>, flag: &str) -> Result<String, String> {
            it.next().ok_or(format!("{flag} needs a value"))
        }
        fn num<T: std::str::FromStr>(v: String) -> Result<T, String> {
            v.parse().map_err(|_| format!("bad value {v:?}"))
        }
        while let Some(f) = it.next() {
            match f.as_str() {
                "--agents" => cfg.agents = latency::parse_agents(&val(&mut it, &f)?)?,
                "--ticks" => cfg.ticks = Some(num(val(&mut it, &f)?)?),
                "--warmup" => cfg.warmup = Some(num(val(&mut it, &f)?)?),
                "--strategy" => {
                    cfg.strategies = match val(&mut it, &f)?.as_str() {
                        "both" => vec![WakeStrategy::Futex, WakeStrategy::Events],
                        s => vec![s.parse().map_err(|e: BusError| e.to_string())?],
                    }
                }
                "--local" => cfg.central = false,
                "--no-pin" => cfg.pin_cores = false,
                "--math-ns" => cfg.math_ns = num(val(&mut it, &f)?)?,
                "--pingpong-iters" => cfg.pingpong_iters = num(val(&mut it, &f)?)?,
                "--run" => cfg.run_prefix = val(&mut it, &f)?,
                "--out" => out = Some(std::path::PathBuf::from(val(&mut it, &f)?)),
                _ => return Err(format!("unknown argument {f:?}")),
            }
        }
        Ok(())
    })();
    if let Err(e) = r {
        eprintln!("cordon-busbench latency: {e}");
        return ExitCode::from(2);
    }
    let report = match latency::run(&cfg) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("cordon-busbench latency: {e}");
            return ExitCode::from(1);
        }
    };
    print!("{}", report.markdown());
    if let Some(p) = out {
        if let Err(e) = report.write_csv(&p) {
            eprintln!("{}: {e}", p.display());
            return ExitCode::from(1);
        }
    }
    if report.all_ok() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn main() -> ExitCode {
    if let Some(code) = cordon_bus::latency::maybe_child() {
        return code;
    }
    let mut argv = std::env::args().skip(1).peekable();
    if argv.peek().map(String::as_str) == Some("clean") {
        argv.next();
        return clean(argv);
    }
    if argv.peek().map(String::as_str) == Some("latency") {
        argv.next();
        return latency(argv);
    }
    let child_role = if argv.peek().map(String::as_str) == Some("child") {
        argv.next();
        argv.next()
    } else {
        None
    };
    let a = match parse(argv) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let Some(role) = child_role else {
        return parent(a);
    };
    set_log_level(LogLevel::Warn);
    let strategy = a.strategies.first().copied().unwrap_or_default();
    let r = match role.as_str() {
        "world" => child_world(&a, strategy),
        "agent" => child_agent(&a, strategy),
        "coordinator" => child_coordinator(&a, strategy),
        "event-ping" => child_event_pingpong(&a, true),
        "event-pong" => child_event_pingpong(&a, false),
        "futex-ping" => child_futex_pingpong(&a, true),
        "futex-pong" => child_futex_pingpong(&a, false),
        r => {
            eprintln!("unknown child role {r:?}");
            return ExitCode::from(2);
        }
    };
    match r {
        Ok(c) => c,
        Err(e) => {
            eprintln!("cordon-busbench child {role}: {e}");
            ExitCode::from(10)
        }
    }
}
