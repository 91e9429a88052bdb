//! `cordon-world`: owns simulated time; publishes frame(t), collects globals(t) and
//! every control(t), integrates, records, and writes the run directory.

use crate::wire::{frame_to_wire, globals_from_wire, goals_from_wire};
use cordon_bus::{BusSpec, WorldPort};
use cordon_core::init::initial_state;
use cordon_core::model::Model;
use cordon_core::V2;
use cordon_world::output::{write_resolved, CsvLog, Latency, Recorder, Summary, TickView};
use cordon_world::{Controls, World};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Options of the world process.
#[derive(Debug, Clone)]
pub struct WorldOpts {
    /// The run directory.
    pub out: PathBuf,
    /// How long the world waits for a tick's controls and globals.
    pub tick_deadline: Duration,
    /// How long the world waits for every process to announce itself.
    pub ready_deadline: Duration,
}

/// p50 / p99 / max of per-tick latencies, microseconds.
pub fn latency_stats(samples: &mut [Duration]) -> Latency {
    if samples.is_empty() {
        return Latency { p50: 0.0, p99: 0.0, max: 0.0 };
    }
    samples.sort_unstable();
    let q = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e6;
    Latency { p50: q(0.5), p99: q(0.99), max: q(1.0) }
}

/// The whole life of the world process. Returns the summary it wrote.
pub fn run(model: &Model, spec: &BusSpec, opts: &WorldOpts) -> Result<Summary, String> {
    let started = Instant::now();
    let mut port = WorldPort::new(spec).map_err(|e| format!("world: {e}"))?;
    port.announce_ready().map_err(|e| e.to_string())?;
    let report = port.wait_ready(true, Instant::now() + opts.ready_deadline).map_err(|e| format!("world: {e}"))?;
    if !report.all_ready() {
        return Err(format!("world: not every process came up within {} s: {report}", opts.ready_deadline.as_secs()));
    }
    std::fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
    write_resolved(&opts.out, model)?;
    let mut csv = CsvLog::create(&opts.out, model.scenario.run.log_every)?;
    let init = initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let n = spec.n_agents() as usize;
    let expected = vec![true; n];
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    let mut lat: Vec<Duration> = Vec::new();
    let sim_start = Instant::now();
    loop {
        let frame = world.frame();
        let tick = frame.tick;
        let (h, vs) = frame_to_wire(&frame);
        let t0 = Instant::now();
        port.publish_frame(&h, &vs).map_err(|e| format!("world: tick {tick}: {e}"))?;
        let c = port
            .collect(tick, &expected, true, Instant::now() + opts.tick_deadline)
            .map_err(|e| format!("world: {e}"))?;
        lat.push(t0.elapsed());
        if !c.complete() {
            let who: Vec<String> = c.missing.iter().map(|&i| agent_name(model, i)).collect();
            let _ = port.publish_stop(tick, frame.t);
            return Err(format!(
                "world: tick {tick}: no answer within {} ms from {}{}",
                opts.tick_deadline.as_millis(),
                who.join(", "),
                if c.globals_missing { " and the coordinator" } else { "" }
            ));
        }
        let g = globals_from_wire(&c.globals.ok_or("world: globals missing")?)?;
        if g.goal_generation != world.goals().generation {
            let goals = port
                .wait_goals(g.goal_generation, Instant::now() + opts.tick_deadline)
                .map_err(|e| format!("world: goals of generation {}: {e}", g.goal_generation))?;
            world.set_goals(&goals_from_wire(goals));
        }
        for (i, v) in c.controls.iter().enumerate() {
            let u = v.map_or(V2::zeros(), |a| V2::new(a[0], a[1]));
            if i < model.n_ugv() {
                controls.ugv[i] = u;
            } else {
                controls.uav[i - model.n_ugv()] = u;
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
        csv.record(&view)?;
        if done {
            let _ = port.publish_stop(world.tick(), world.time());
            break;
        }
    }
    csv.finish()?;
    let _ = sim_start;
    let mut s = Summary::new(model, &world.metrics, "multiprocess", started.elapsed().as_secs_f64());
    s.processes = Some(2 + n);
    s.tick_latency_us = Some(latency_stats(&mut lat));
    s.write(&opts.out)?;
    Ok(s)
}

/// "ugv 3" / "uav 1" for a bus id.
pub fn agent_name(model: &Model, bus_id: u32) -> String {
    let i = bus_id as usize;
    if i < model.n_ugv() {
        format!("agent ugv {i}")
    } else {
        format!("agent uav {}", i - model.n_ugv())
    }
}
