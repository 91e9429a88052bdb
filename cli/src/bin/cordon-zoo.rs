//! `cordon-zoo`: misbehaving agents for the fault tests (never used in a real run).
//!
//! Takes the arguments of `cordon-agent` plus `--mode MODE [--arg N]`:
//!
//! | mode | behaviour |
//! | --- | --- |
//! | `crash-at N` | a normal agent until tick N, then SIGKILLs itself |
//! | `hang` | comes up, announces ready, never sends a control |
//! | `ignore-term` | a normal agent that ignores SIGTERM (the launcher must SIGKILL it) |
//! | `nan` | sends NaN controls from tick N (default 0) |
//! | `too-fast` | sends controls 1000x the vehicle's limit from tick N |
//! | `other-id N` | a normal agent that also publishes controls claiming to be bus id N |
//! | `never` | exits at once, before creating any port |

#[path = "common.rs"]
mod common;

use clap::{Parser, ValueEnum};
use cordon_agent::Agent;
use cordon_bus::{AgentPort, BusError, Control};
use cordon_core::frame::Kind;
use cordon_runner::procs::agent::bus_id;
use cordon_runner::wire::{frame_from_wire, globals_from_wire, goals_from_wire};
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum Mode {
    CrashAt,
    Hang,
    IgnoreTerm,
    Nan,
    TooFast,
    OtherId,
    Never,
}

#[derive(Parser)]
struct Args {
    #[command(flatten)]
    run: common::RunArgs,
    #[arg(long)]
    world_pid: Option<u32>,
    #[arg(long, value_enum)]
    kind: common::KindArg,
    #[arg(long)]
    id: usize,
    #[arg(long, value_enum)]
    mode: Mode,
    #[arg(long, default_value_t = 0)]
    arg: u64,
}

fn main() -> ExitCode {
    common::init_tracing();
    let a = Args::parse();
    if a.mode == Mode::Never {
        return common::fail(1, "zoo: never starting");
    }
    let (model, spec) = match a.run.setup() {
        Ok(x) => x,
        Err(c) => return c,
    };
    if a.mode == Mode::IgnoreTerm {
        // SAFETY: setting a signal disposition to SIG_IGN.
        unsafe {
            libc::signal(libc::SIGTERM, libc::SIG_IGN);
        }
    }
    let kind = Kind::from(a.kind);
    let bid = bus_id(&model, kind, a.id);
    let Ok(mut port) = AgentPort::new(&spec, bid) else { return common::fail(1, "zoo: port") };
    let mut rogue = if a.mode == Mode::OtherId { AgentPort::new(&spec, a.arg as u32).ok() } else { None };
    if port.announce_ready().is_err() {
        return common::fail(1, "zoo: announce");
    }
    if a.mode == Mode::Hang {
        loop {
            std::thread::sleep(Duration::from_secs(3600));
        }
    }
    let mut agent = Agent::new(&model, kind, a.id);
    let mut last = None;
    loop {
        let view = match port.wait_frame(last, Instant::now() + Duration::from_secs(10)) {
            Ok(v) => v,
            Err(BusError::Stopped) => return ExitCode::SUCCESS,
            Err(_) => return common::fail(1, "zoo: no frame"),
        };
        if view.is_stop() {
            return ExitCode::SUCCESS;
        }
        let Ok(frame) = frame_from_wire(&view) else { return common::fail(1, "zoo: frame") };
        drop(view);
        let tick = frame.tick;
        if a.mode == Mode::CrashAt && tick >= a.arg {
            // SAFETY: killing ourselves, as a crash would.
            unsafe {
                libc::kill(std::process::id() as i32, libc::SIGKILL);
            }
        }
        let globals = match port.wait_globals(tick, Instant::now() + Duration::from_secs(10)) {
            Ok(g) => globals_from_wire(&g).ok(),
            Err(BusError::Stopped) => return ExitCode::SUCCESS,
            Err(_) => None,
        };
        let need = globals.map_or(1, |g| g.goal_generation.max(1));
        let goal = match port.wait_goals(need, Instant::now() + Duration::from_secs(10)) {
            Ok(g) => goals_from_wire(g).points.get(a.id).copied().unwrap_or_default(),
            Err(_) => Default::default(),
        };
        let mut u = agent.step(&frame, globals.as_ref().filter(|_| agent.needs_globals()), goal);
        if tick >= a.arg {
            match a.mode {
                Mode::Nan => u = cordon_core::V2::new(f64::NAN, f64::NAN),
                Mode::TooFast => u *= 1000.0,
                _ => {}
            }
        }
        if let Some(r) = rogue.as_mut() {
            let _ = r.publish_control(&Control { tick, id: a.arg as u32, _pad: 0, value: [1e3, 1e3] });
        }
        if port.publish_control(&Control { tick, id: bid, _pad: 0, value: [u.x, u.y] }).is_err() {
            return common::fail(1, "zoo: publish");
        }
        last = Some(tick);
    }
}
