//! `cordon-world`: owns simulated time; publishes frame(t), collects globals(t) and
//! every control(t), integrates, records, and writes the run directory.
//!
//! Faults (issue "nothing breaks it"): a control that does not arrive is waited for
//! in short slices; between slices the world checks the missing agents' processes
//! (pids from their ready announcements). A dead process is marked lost at once; a
//! live one that stays silent until `tick_deadline` is marked lost as hung. Lost
//! vehicles stop; the coordinator reassigns a lost UGV's guard point. A dead
//! coordinator ends the run with an error. SIGINT / SIGTERM end it cleanly at the
//! end of the tick (`"interrupted": true`). Every control is validated.

use crate::signals;
use crate::wire::{frame_to_wire, globals_from_wire, goals_from_wire};
use cordon_bus::{cleanup_dead_nodes, BusSpec, WorldPort};
use cordon_core::frame::{Globals, Kind};
use cordon_core::init::initial_state;
use cordon_core::model::Model;
use cordon_core::V2;
use cordon_record::output::{write_resolved, CsvLog, Latency, Recorder, Summary, TickView};
use cordon_world::{Controls, World};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Options of the world process.
#[derive(Debug, Clone)]
pub struct WorldOpts {
    /// The run directory.
    pub out: PathBuf,
    /// How long the world waits for a live but silent agent before it is lost as hung.
    pub tick_deadline: Duration,
    /// How long the world waits for every process to announce itself.
    pub ready_deadline: Duration,
}

/// Slice between liveness checks while controls are missing.
const SLICE: Duration = Duration::from_millis(100);

/// p50 / p99 / max of per-tick latencies, microseconds.
pub fn latency_stats(samples: &mut [Duration]) -> Latency {
    if samples.is_empty() {
        return Latency { p50: 0.0, p99: 0.0, max: 0.0 };
    }
    samples.sort_unstable();
    let q = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e6;
    Latency { p50: q(0.5), p99: q(0.99), max: q(1.0) }
}

/// (kind, per-kind id) of a bus id.
fn split(model: &Model, bus_id: usize) -> (Kind, usize) {
    if bus_id < model.n_ugv() {
        (Kind::Ugv, bus_id)
    } else {
        (Kind::Uav, bus_id - model.n_ugv())
    }
}

/// "agent ugv 3" / "agent uav 1" for a bus id.
pub fn agent_name(model: &Model, bus_id: u32) -> String {
    let (k, i) = split(model, bus_id as usize);
    format!("agent {} {i}", k.name())
}

/// One tick's answers, gathered over as many `collect` calls as the faults need.
struct Gathered {
    controls: Vec<Option<[f64; 2]>>,
    globals: Option<cordon_bus::Globals>,
    /// Agents lost during this tick, with the reason.
    lost: Vec<(usize, String)>,
    /// Controls from a publisher that is not the claimed agent's registered one.
    rogue: Vec<(u32, u128)>,
}

fn gather(
    port: &mut WorldPort,
    model: &Model,
    world: &World,
    tick: u64,
    pids: &[u32],
    coordinator_pid: u32,
    deadline: Duration,
) -> Result<Gathered, String> {
    let n = pids.len();
    let mut expected: Vec<bool> = (0..n)
        .map(|i| {
            let (k, id) = split(model, i);
            world.alive(k, id)
        })
        .collect();
    let mut g = Gathered { controls: vec![None; n], globals: None, lost: Vec::new(), rogue: Vec::new() };
    let hard = Instant::now() + deadline;
    loop {
        let need_globals = g.globals.is_none();
        let slice_end = (Instant::now() + SLICE).min(hard);
        let c = port.collect(tick, &expected, need_globals, slice_end).map_err(|e| format!("world: {e}"))?;
        g.rogue.extend(c.rogue.iter().copied());
        for (i, v) in c.controls.iter().enumerate() {
            if v.is_some() && expected[i] {
                g.controls[i] = *v;
                expected[i] = false;
            }
        }
        if g.globals.is_none() {
            g.globals = c.globals;
        }
        if c.complete() || (c.missing.is_empty() && g.globals.is_some()) {
            return Ok(g);
        }
        if g.globals.is_none() && !signals::alive(coordinator_pid) {
            return Err(format!("world: the coordinator (pid {coordinator_pid}) died; tick {tick} has no globals"));
        }
        let now = Instant::now();
        for &id in &c.missing {
            let id = id as usize;
            if !signals::alive(pids[id]) {
                g.lost.push((id, format!("process {} died", pids[id])));
                expected[id] = false;
            } else if now >= hard {
                g.lost.push((id, format!("no control within {} ms (hung)", deadline.as_millis())));
                expected[id] = false;
            }
        }
        if now >= hard && g.globals.is_none() {
            return Err(format!(
                "world: no globals from the coordinator within {} ms at tick {tick}",
                deadline.as_millis()
            ));
        }
        if expected.iter().all(|e| !e) && g.globals.is_some() {
            return Ok(g);
        }
    }
}

/// The whole life of the world process. Returns the summary it wrote.
pub fn run(model: &Model, spec: &BusSpec, opts: &WorldOpts) -> Result<Summary, String> {
    let started = Instant::now();
    signals::install();
    let mut port = WorldPort::new(spec).map_err(|e| format!("world: {e}"))?;
    port.announce_ready().map_err(|e| e.to_string())?;
    let report = port.wait_ready(true, Instant::now() + opts.ready_deadline).map_err(|e| format!("world: {e}"))?;
    if !report.all_ready() {
        let who: Vec<String> = report.missing_agents.iter().map(|&i| agent_name(model, i)).collect();
        let c = if report.coordinator_missing { " coordinator" } else { "" };
        return Err(format!(
            "world: not every process came up within {} s: missing {}{c}",
            opts.ready_deadline.as_secs(),
            who.join(", ")
        ));
    }
    let pids: Vec<u32> = report.agents.iter().map(|a| a.map_or(0, |l| l.pid)).collect();
    let coordinator_pid = report.coordinator.map_or(0, |l| l.pid);
    std::fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    write_resolved(&opts.out, model)?;
    let mut csv = CsvLog::create(&opts.out, model.scenario.run.log_every)?;
    let mut bin = cordon_record::RunBinWriter::create(&opts.out, model)?;
    let init = initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    let mut lat: Vec<Duration> = Vec::new();
    let mut interrupted = false;
    let result: Result<(), String> = loop {
        if signals::stop_requested() {
            interrupted = true;
            break Ok(());
        }
        let frame = world.frame();
        let tick = frame.tick;
        let (h, vs) = frame_to_wire(&frame);
        let t0 = Instant::now();
        if let Err(e) = port.publish_frame(&h, &vs) {
            break Err(format!("world: tick {tick}: {e}"));
        }
        // With ugv.assignment = "auction" tick 0 holds the whole decentralised auction.
        let auction = model.scenario.ugv.assignment == cordon_core::scenario::AssignmentKind::Auction;
        let deadline =
            if tick == 0 && auction { opts.tick_deadline.max(Duration::from_secs(30)) } else { opts.tick_deadline };
        let got = match gather(&mut port, model, &world, tick, &pids, coordinator_pid, deadline) {
            Ok(g) => g,
            Err(e) => break Err(e),
        };
        lat.push(t0.elapsed());
        for (id, from) in &got.rogue {
            world.metrics.rejected_controls += 1;
            tracing::warn!(
                "tick {tick}: control for {} from publisher {from:#x} rejected: not the agent's registered publisher",
                agent_name(model, *id)
            );
        }
        for (id, why) in &got.lost {
            let (k, i) = split(model, *id);
            tracing::warn!("tick {tick}: {} {i} lost: {why}", k.name());
            world.mark_lost(k, i, why);
        }
        if !got.lost.is_empty() {
            // iceoryx2's dead-node view: release what the dead process held.
            match cleanup_dead_nodes(&spec.run) {
                Ok(dead) => tracing::info!("cleaned {} dead iceoryx2 nodes", dead.len()),
                Err(e) => tracing::warn!("dead-node cleanup: {e}"),
            }
        }
        let g: Globals = match got.globals.as_ref().map(globals_from_wire) {
            Some(Ok(g)) => g,
            Some(Err(e)) => break Err(format!("world: {e}")),
            None => break Err("world: globals missing".into()),
        };
        if g.goal_generation != world.goals().generation {
            match port.wait_goals(g.goal_generation, Instant::now() + opts.tick_deadline) {
                Ok(goals) => {
                    let goals = goals_from_wire(goals);
                    world.set_goals(&goals);
                }
                Err(e) => break Err(format!("world: goals of generation {}: {e}", g.goal_generation)),
            }
        }
        for (i, v) in got.controls.iter().enumerate() {
            let (k, id) = split(model, i);
            let u = match v.map(|a| world.check_control(k, a)) {
                Some(Ok(u)) => u,
                Some(Err(why)) => {
                    world.metrics.rejected_controls += 1;
                    tracing::warn!("tick {tick}: control of {} {id} rejected: {why}", k.name());
                    V2::zeros()
                }
                None => V2::zeros(),
            };
            match k {
                Kind::Ugv => controls.ugv[id] = u,
                Kind::Uav => controls.uav[id] = u,
            }
        }
        let target = world.target_pos();
        let done = world.step(&g, &controls);
        let view = TickView {
            frame: &frame,
            globals: &g,
            goals: world.goals(),
            min_sep_m: world.metrics.current_min_sep_m,
            target,
        };
        if let Err(e) = csv.record(&view).and_then(|_| bin.record(&view)) {
            break Err(e);
        }
        if done {
            break Ok(());
        }
    };
    let _ = port.publish_stop(world.tick(), world.time());
    // Whatever happened, what was recorded so far is flushed and summarised.
    csv.finish()?;
    bin.finish(world.metrics.detection.as_ref())?;
    let mut s =
        Summary::new(model, &world.metrics, &world.fence_gaps(), "multiprocess", started.elapsed().as_secs_f64());
    s.processes = Some(2 + spec.n_agents() as usize);
    s.tick_latency_us = Some(latency_stats(&mut lat));
    s.interrupted = interrupted;
    s.write(&opts.out)?;
    result.map(|_| s)
}
