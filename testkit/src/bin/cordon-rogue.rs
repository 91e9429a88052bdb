//! `cordon-rogue --run-id RUN --scenario FILE --topic TOPIC --case CASE`: a rogue process
//! on a live run's services, for the fault tests (never part of a real run). It
//! publishes `--count` samples, one every `--period-ms`, from publishers nobody
//! registered: well-formed copies (`unregistered`) or malformed ones. Every receiver
//! must drop and count them, and the run must end normally with the same bits.
//!
//! | topic | cases |
//! | --- | --- |
//! | frame | unregistered, bad-length, bad-phase, nan, bad-id, bad-index |
//! | globals | unregistered, bad-phase, nan |
//! | control | unregistered, bad-id, nan, claim (agent 0's ready / exiting from another publisher) |
//! | goals | unregistered, bad-length, nan |
//! | messages | unregistered, bad-length (a run with `comm.messages`) |
//! | lifecycle | bad-kind, bad-id, bad-state, claim (an agent's announcement here: agents announce on control) |

use clap::Parser;
use cordon_bus::args::RunArgs;
use cordon_bus::process::Exit;
use cordon_bus::rogue::RoguePort;
use cordon_bus::wire::{
    frame_vehicles, goals_to_wire, Control, FrameHeader, Globals, GoalsHeader, Lifecycle, MessagesHeader, KIND_UGV,
    STATE_EXITING, STATE_READY,
};
use cordon_core::frame::{Frame, Vehicle};
use cordon_core::index::ugv_index;
use cordon_core::switching::Phase;
use cordon_core::V2;
use std::process::ExitCode;
use std::time::Duration;

/// A rogue process on a live run's services (fault tests only): publishes samples from
/// publishers nobody registered, well-formed or malformed; every receiver must drop and
/// count them.
#[derive(Parser)]
#[command(name = "cordon-rogue")]
struct Args {
    #[command(flatten)]
    run: RunArgs,
    /// frame | globals | control | goals | messages | lifecycle
    #[arg(long)]
    topic: String,
    /// frame: unregistered, bad-length, bad-phase, nan, bad-id, bad-index; globals: unregistered,
    /// bad-phase, nan; control: unregistered, bad-id, nan, claim; goals: unregistered,
    /// bad-length, nan; messages: unregistered, bad-length; lifecycle: bad-kind, bad-id,
    /// bad-state, claim.
    #[arg(long)]
    case: String,
    /// How many samples to publish.
    #[arg(long, default_value_t = 200)]
    count: u32,
    /// Milliseconds between two samples.
    #[arg(long, default_value_t = 5)]
    period_ms: u64,
}

fn main() -> ExitCode {
    let a = Args::parse();
    match rogue(&a) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}

fn rogue(a: &Args) -> Result<(), Exit> {
    let (model, spec) = a.run.setup()?;
    let mut port = RoguePort::new(&spec).map_err(|e| Exit::Run(e.to_string()))?;
    let fleet = model.fleet();
    let n_ugv = fleet.n_ugv;
    let v = Vehicle { pos: V2::new(1.0, 2.0), vel: V2::zeros(), alive: true };
    let frame = Frame { tick: 0, t: 0.0, phase: Phase::Converge, ugvs: vec![v; n_ugv], uavs: vec![v; fleet.n_uav] };
    let good_globals = Globals { tick: 0, phase: 1, goal_generation: 1, ..Globals::default() };
    let goals = cordon_core::frame::Goals { generation: 9, points: vec![V2::new(3.0, 4.0); n_ugv] };
    for k in 0..u64::from(a.count) {
        // ticks near the run's own, so that a receiver that forgot to check would act on them
        let tick = k;
        let r = match (a.topic.as_str(), a.case.as_str()) {
            ("frame", case) => {
                let grid = ugv_index(&model, &frame);
                let mut h = FrameHeader::of(&Frame { tick, ..frame.clone() }, &grid);
                let mut vs: Vec<_> = frame_vehicles(&frame, &grid).into_iter().flatten().collect();
                match case {
                    "unregistered" => {}
                    "bad-length" => {
                        vs.pop();
                    }
                    "bad-phase" => (h.phase, h.column) = (2, 99),
                    "nan" => vs[0].pos[0] = f64::NAN,
                    "bad-id" => vs[0].id = u32::MAX,
                    "bad-index" => h.cell = -1.0,
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for frame"))),
                }
                port.frame(&h, &vs)
            }
            ("globals", case) => {
                let mut g = Globals { tick, ..good_globals };
                match case {
                    "unregistered" => {}
                    "bad-phase" => (g.phase, g.column) = (2, 0),
                    "nan" => g.gamma = f64::NAN,
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for globals"))),
                }
                port.globals(&g)
            }
            ("control", case) => {
                let mut c = Control { tick, id: 0, dropped: 0, value: [1e3, 1e3], ..Control::default() };
                match case {
                    "unregistered" => {}
                    "bad-id" => c.id = fleet.len() as u32 + 7,
                    "nan" => c.value = [f64::NAN, 0.0],
                    // agent 0's `ready` and `exiting` by turns, from a publisher not its own
                    "claim" => {
                        let state = if k % 2 == 0 { STATE_READY } else { STATE_EXITING };
                        c = Control::announcement(0, std::process::id(), state, 0);
                    }
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for control"))),
                }
                port.control(&c)
            }
            ("goals", case) => {
                let (mut h, mut pts) = goals_to_wire(&goals);
                match case {
                    "unregistered" => {}
                    "bad-length" => {
                        pts.pop();
                        h = GoalsHeader { n: h.n - 1, ..h };
                    }
                    "nan" => pts[0][1] = f64::NAN,
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for goals"))),
                }
                port.goals(&h, &pts)
            }
            ("messages", case) => {
                // well-formed: one finite message per vehicle, for a tick near the run's
                let mut ms = vec![[0.5; cordon_core::frame::MSG_WORDS]; fleet.len()];
                match case {
                    "unregistered" => {}
                    "bad-length" => {
                        ms.pop();
                    }
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for messages"))),
                }
                // far ahead of the run's tick: a receiver that forgot to check the publisher
                // would keep it over the world's own and lose every later relay
                let h = MessagesHeader { tick: u64::MAX / 2 + tick, n: ms.len() as u32, _pad: 0 };
                port.messages(&h, &ms)
            }
            ("lifecycle", case) => {
                let mut l = Lifecycle {
                    id: 3,
                    kind: KIND_UGV,
                    pid: std::process::id(),
                    state: STATE_READY,
                    ..Default::default()
                };
                match case {
                    "bad-kind" => l.kind = 9,
                    "bad-id" => l.id = fleet.len() as u32 + 7,
                    "bad-state" => l.state = 77,
                    "claim" => {}
                    _ => return Err(Exit::Input(format!("--case {case}: unknown for lifecycle"))),
                }
                port.lifecycle(&l)
            }
            (t, _) => {
                return Err(Exit::Input(format!(
                    "--topic {t}: allowed frame, globals, control, goals, messages, lifecycle"
                )))
            }
        };
        // the run may have ended meanwhile: a failed send ends the rogue quietly
        if r.is_err() {
            break;
        }
        std::thread::sleep(Duration::from_millis(a.period_ms));
    }
    Ok(())
}
