//! The `cordon-world` process: owns simulated time; publishes frame(t), collects
//! globals(t) and every control(t), integrates, records, writes the run directory.
//!
//! ```text
//! ports -> announce ready -> wait until every process is ready (names who is not)
//!       -> (roster published) -> run directory
//! loop { stop asked? end | publish frame(t) -> gather globals(t) + every control(t)
//!        (faults: a dead agent is lost at once, a silent live one after the tick
//!        deadline; a dead coordinator ends the run) -> validate controls
//!        -> World::step -> record }
//! stop frame -> files flushed -> summary.json
//! ```
//! With `--clock real` every tick after tick 0 goes through `world/src/realtime.rs` instead
//! of the gather: the same publish and the same apply (`Ticking::apply`), on the wall
//! clock's schedule.
//! The step is [`crate::World::step`], the very function the in-process runner calls.
//! SIGINT / SIGTERM end the run cleanly at the end of the tick (`"interrupted": true`).

use cordon_core::index::ugv_index;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cordon_bus::clock::Clock;
use cordon_bus::process::{alive, install_signal_handlers, stop_requested};
use cordon_bus::wire::STATE_ASSIGNING;
use cordon_bus::{cleanup_dead_nodes, BusError, BusSpec, Deadlines, WorldPort};
use cordon_core::frame::{AgentId, Answer, Fleet, Globals};
use cordon_core::init::{initial_state, InitError};
use cordon_core::model::Model;
use cordon_core::V2;
use cordon_record::latency::Histogram;
use cordon_record::live::LiveRecorder;
use cordon_record::output::{write_resolved, CsvLog, Recorder, Summary, TickView};
use cordon_record::{Event, FigureRecorder, Progress, RecordError, RunBinWriter, RunDir};

use crate::{Controls, World};

/// Why the world stopped before the mission ended.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NodeError {
    #[error("world: {0}")]
    Bus(#[from] BusError),
    #[error("world: not every process came up within {} s: missing {missing}", .waited.as_secs())]
    NotReady { waited: Duration, missing: String },
    #[error("world: the coordinator (pid {pid}) died; tick {tick} has no globals")]
    CoordinatorDied { pid: u32, tick: u64 },
    #[error("world: no globals from the coordinator within {} ms at tick {tick}", .waited.as_millis())]
    NoGlobals { waited: Duration, tick: u64 },
    #[error("world: goals of generation {generation}: {source}")]
    Goals { generation: u32, source: BusError },
    #[error("world: {0}")]
    Record(#[from] RecordError),
    #[error("world: {0}")]
    Init(#[from] InitError),
    /// The live view did not start (`LiveError`, as text: this error is `Clone`).
    #[error("world: {0}")]
    Live(String),
    #[error("world: interrupted (SIGINT / SIGTERM) before every process came up")]
    Interrupted,
}

/// Options of the world process.
#[derive(Debug, Clone)]
pub struct Options {
    /// The run directory (written through a temporary sibling, renamed at the end).
    pub out: PathBuf,
    /// Replace an earlier run there.
    pub force: bool,
    pub deadlines: Deadlines,
    /// Lockstep (the default) or the wall clock (docs/realtime.md).
    pub clock: Clock,
    /// Serve the run live to Foxglove on this address (`HOST:PORT`, README "Watching a
    /// run live").
    pub live: Option<String>,
}

/// One tick's answers, gathered over as many `collect` calls as the faults need.
pub(crate) struct Gathered {
    pub(crate) controls: Vec<Option<cordon_bus::wire::Control>>,
    pub(crate) globals: Option<Globals>,
    /// Agents (by fleet number) lost during this tick, with the reason.
    pub(crate) lost: Vec<(usize, String)>,
    /// Controls from a publisher that is not the claimed agent's registered one.
    pub(crate) rogue: Vec<(u32, u128)>,
    /// Real clock: `stale[id]`, the agent's newest command is too old, it is stopped
    /// (empty in lockstep).
    pub(crate) stale: Vec<bool>,
}

/// Everything the world knows of its peers' processes.
pub(crate) struct Peers {
    pub(crate) fleet: Fleet,
    pub(crate) pids: Vec<u32>,
    pub(crate) coordinator: u32,
}

fn gather(port: &mut WorldPort, world: &World, tick: u64, peers: &Peers, d: &Deadlines) -> Result<Gathered, NodeError> {
    let n = peers.pids.len();
    let mut expected: Vec<bool> = peers.fleet.iter().map(|a| world.alive(a)).collect();
    let mut g =
        Gathered { controls: vec![None; n], globals: None, lost: Vec::new(), rogue: Vec::new(), stale: Vec::new() };
    // Tick 0 holds the assignment (or the agents' auction): the deadline counts from the
    // coordinator's globals, which come when it is done; until then it only has to live.
    let mut hard = (tick > 0).then(|| Instant::now() + d.tick);
    let mut told = false;
    loop {
        let need_globals = g.globals.is_none();
        let slice_end = (Instant::now() + d.world_slice).min(hard.unwrap_or(Instant::now() + d.world_slice));
        let c = port.collect(tick, &expected, need_globals, slice_end)?;
        g.rogue.extend(c.rogue.iter().copied());
        for (i, v) in c.controls.iter().enumerate() {
            if v.is_some() && expected[i] {
                g.controls[i] = *v;
                expected[i] = false;
            }
        }
        if g.globals.is_none() {
            g.globals = c.globals;
            if g.globals.is_some() && hard.is_none() {
                hard = Some(Instant::now() + d.tick);
            }
        }
        if c.complete() || (c.missing.is_empty() && g.globals.is_some()) {
            return Ok(g);
        }
        if g.globals.is_none() && !alive(peers.coordinator) {
            return Err(NodeError::CoordinatorDied { pid: peers.coordinator, tick });
        }
        if !told && hard.is_none() && port.coordinator_state()? == Some(STATE_ASSIGNING) {
            tracing::info!("tick 0: the coordinator is assigning the guard points; waiting while it lives");
            told = true;
        }
        let now = Instant::now();
        let past = hard.is_some_and(|h| now >= h);
        for &id in &c.missing {
            let id = id as usize;
            if !alive(peers.pids[id]) {
                g.lost.push((id, format!("process {} died", peers.pids[id])));
                expected[id] = false;
            } else if past {
                g.lost.push((id, format!("no control within {} ms (hung)", d.tick.as_millis())));
                expected[id] = false;
            }
        }
        if past && g.globals.is_none() {
            return Err(NodeError::NoGlobals { waited: d.tick, tick });
        }
        if expected.iter().all(|e| !e) && g.globals.is_some() {
            return Ok(g);
        }
    }
}

/// The whole life of the world process. Returns the summary it wrote.
pub fn run(model: &Model, spec: &BusSpec, opts: &Options) -> Result<Summary, NodeError> {
    let started = Instant::now();
    let d = opts.deadlines;
    let fleet = model.fleet();
    install_signal_handlers();
    // the viewer's server first: a client may connect while the processes come up
    let mut live = opts
        .live
        .as_deref()
        .map(|addr| LiveRecorder::start(addr, model))
        .transpose()
        .map_err(|e| NodeError::Live(e.to_string()))?;
    let mut port = WorldPort::new(spec)?;
    port.announce_ready()?;
    let report = port.wait_ready(true, Instant::now() + d.ready)?;
    if !report.all_ready() && stop_requested() {
        let _ = port.publish_stop(0, 0.0);
        return Err(NodeError::Interrupted);
    }
    if !report.all_ready() {
        let mut who: Vec<String> = report
            .missing_agents
            .iter()
            .filter_map(|&i| fleet.agent(i as usize))
            .map(|a| format!("agent {a}"))
            .collect();
        if report.coordinator_missing {
            who.push("coordinator".into());
        }
        // the ones that did come up leave at once
        let _ = port.publish_stop(0, 0.0);
        return Err(NodeError::NotReady { waited: d.ready, missing: who.join(", ") });
    }
    let peers = Peers {
        fleet,
        pids: report.agents.iter().map(|a| a.map_or(0, |l| l.pid)).collect(),
        coordinator: report.coordinator.map_or(0, |l| l.pid),
    };
    let rd = RunDir::create(&opts.out, opts.force)?;
    let out = rd.path().to_path_buf();
    write_resolved(&out, model)?;
    let mut csv = CsvLog::create(&out, model.scenario.run.log_every, &model.switching)?;
    let mut bin = RunBinWriter::create(&out, model)?;
    let mut fig = FigureRecorder::new(model, false);
    let init = initial_state(&model.scenario)?;
    let mut world = World::new(model, &init);
    let mut controls = Controls::zeros(model.n_ugv(), model.n_uav());
    let mut lat = Histogram::default();
    let mut interrupted = false;
    let sc = &model.scenario;
    let max_ticks = (sc.run.max_time / sc.run.dt).ceil() as u64;
    let mut progress = Progress::new(spec.run.as_str(), max_ticks, sc.run.dt);
    let mut tick_run = Ticking {
        model,
        spec,
        fleet,
        world: &mut world,
        controls: &mut controls,
        csv: &mut csv,
        bin: &mut bin,
        fig: &mut fig,
        live: live.as_mut(),
    };
    let mut real = match opts.clock {
        Clock::Real { speed, stale_ticks } => {
            Some(crate::realtime::RealTime::new(speed, stale_ticks, sc.run.dt, &out, fleet.len())?)
        }
        Clock::Lockstep => None,
    };
    let result: Result<(), NodeError> = loop {
        if stop_requested() {
            interrupted = true;
            break Ok(());
        }
        let frame = tick_run.world.frame();
        let tick = frame.tick;
        if let Some(rt) = real.as_mut().filter(|_| tick > 0) {
            match rt.tick(&mut port, &mut tick_run, &frame, &peers, &d) {
                Ok(true) => break Ok(()),
                Ok(false) => {
                    progress.tick(tick);
                    continue;
                }
                Err(e) => break Err(e),
            }
        }
        let t0 = Instant::now();
        // the messages first, so that an agent that sees the frame finds them; the frame
        // goes out in index order: each agent reads only the cells around it
        if let Err(e) = port.publish_messages(tick, tick_run.world.messages()) {
            break Err(e.into());
        }
        let grid = ugv_index(model, &frame);
        if let Err(e) = port.publish_frame(&frame, &grid) {
            break Err(e.into());
        }
        let got = match gather(&mut port, tick_run.world, tick, &peers, &d) {
            Ok(g) => g,
            Err(e) => break Err(e),
        };
        lat.record(t0.elapsed());
        if let Some(rt) = real.as_mut() {
            // tick 0 (the assignment) in lockstep; the wall clock starts after it
            rt.start(&mut port, &got, t0);
        }
        match tick_run.apply(&mut port, &frame, got, &d) {
            Ok(true) => break Ok(()),
            Ok(false) => progress.tick(tick),
            Err(e) => break Err(e),
        }
    };
    let realtime = real.map(crate::realtime::RealTime::finish);
    progress.finish();
    let _ = port.publish_stop(world.tick(), world.time());
    note_dropped(&port, &mut world, fleet);
    // Whatever happened, what was recorded so far is flushed and summarised.
    csv.finish()?;
    bin.finish(world.metrics.detection.as_ref())?;
    let gaps = world.fence_gaps();
    let mut s = Summary::new(model, world.final_metrics(), &gaps, "multiprocess", started.elapsed().as_secs_f64());
    s.processes = Some(2 + spec.n_agents() as usize);
    match realtime {
        Some(r) => s.realtime = Some(r?),
        None => s.tick_latency_us = Some(lat.summary()),
    }
    s.interrupted = interrupted;
    s.write(&out)?;
    fig.set_detection(world.metrics.detection.clone());
    if let Err(e) = fig.draw(model, &out.join(cordon_record::figures::FIGURES_DIR)) {
        tracing::warn!("figures: {e}");
    }
    rd.finish()?;
    result.map(|_| s)
}

/// Every receiver that dropped samples (malformed, or from an unregistered publisher)
/// gets a fault in the summary: the world itself, the coordinator, each agent.
fn note_dropped(port: &WorldPort, world: &mut World, fleet: Fleet) {
    let action = "dropped and counted; the run went on";
    let own = port.dropped();
    if own.total() > 0 {
        world.note_fault("world", &format!("dropped {} samples ({})", own.total(), own.describe()), action);
    }
    let (agents, coordinator) = port.peer_dropped();
    if coordinator > 0 {
        world.note_fault("coordinator", &format!("dropped {coordinator} samples"), action);
    }
    for (i, &n) in agents.iter().enumerate().filter(|(_, n)| **n > 0) {
        let who = fleet.agent(i).map_or_else(|| format!("agent {i}"), |a: AgentId| a.to_string());
        world.note_fault(&who, &format!("dropped {n} samples"), action);
    }
}

/// What one tick's answers are applied to: the world, its controls, the recorders.
pub(crate) struct Ticking<'a> {
    pub(crate) model: &'a Model,
    spec: &'a BusSpec,
    fleet: Fleet,
    pub(crate) world: &'a mut World,
    controls: &'a mut Controls,
    csv: &'a mut CsvLog,
    bin: &'a mut RunBinWriter,
    fig: &'a mut FigureRecorder,
    live: Option<&'a mut LiveRecorder>,
}

impl Ticking<'_> {
    /// Applies one tick's answers to frame(`frame.tick`): rejected and lost agents
    /// noted, a new goal set taken, every control checked (a stale one replaced by the
    /// vehicle's stop), the step, the records. Returns whether the mission is over.
    pub(crate) fn apply(
        &mut self,
        port: &mut WorldPort,
        frame: &cordon_core::frame::Frame,
        got: Gathered,
        d: &Deadlines,
    ) -> Result<bool, NodeError> {
        let (fleet, world, tick) = (self.fleet, &mut *self.world, frame.tick);
        for (id, from) in &got.rogue {
            world.metrics.rejected_controls += 1;
            let who = fleet.agent(*id as usize).map_or_else(|| format!("id {id}"), |a| a.to_string());
            tracing::warn!(
                "tick {tick}: control for {who} from publisher {from:#x} rejected: not its registered publisher"
            );
        }
        for (id, why) in &got.lost {
            let Some(a) = fleet.agent(*id) else { continue };
            tracing::warn!("tick {tick}: {a} lost: {why}");
            world.mark_lost(a, why);
            self.bin.event(Event::Lost { agent: a, why: why.clone() });
        }
        if !got.lost.is_empty() {
            // iceoryx2's dead-node view: release what the dead process held.
            match cleanup_dead_nodes(&self.spec.run) {
                Ok(dead) => tracing::info!("cleaned {} dead iceoryx2 nodes", dead.len()),
                Err(e) => tracing::warn!("dead-node cleanup: {e}"),
            }
        }
        let Some(g) = got.globals else { return Err(NodeError::NoGlobals { waited: d.tick, tick }) };
        if g.goal_generation != world.goals().generation {
            match port.wait_goals(g.goal_generation, Instant::now() + d.tick) {
                Ok(goals) => {
                    let goals = goals.clone();
                    world.set_goals(&goals);
                }
                Err(source) => return Err(NodeError::Goals { generation: g.goal_generation, source }),
            }
        }
        for (i, v) in got.controls.iter().enumerate() {
            let Some(a) = fleet.agent(i) else { continue };
            if got.stale.get(i) == Some(&true) {
                self.controls.set(a, world.stop_command(a), Answer::default());
                continue;
            }
            let checked = v.map(|c| {
                let answer = c.answer(&self.spec.shape).map_err(|e| e.to_string());
                world.check_control(a.kind, c.value).and_then(|u| answer.map(|answer| (u, answer)))
            });
            let (u, answer) = match checked {
                Some(Ok(ua)) => ua,
                Some(Err(why)) => {
                    world.metrics.rejected_controls += 1;
                    tracing::warn!("tick {tick}: control of {a} rejected: {why}");
                    self.bin.event(Event::Rejected { agent: a, why });
                    (V2::zeros(), Answer::default())
                }
                None => (V2::zeros(), Answer::default()),
            };
            self.controls.set(a, u, answer);
        }
        let target = world.target_pos();
        let done = world.step(&g, self.controls);
        let applied = world.applied().copied().unwrap_or(g);
        let view = TickView {
            frame,
            globals: &applied,
            goals: world.goals(),
            min_sep_m: world.metrics.current_min_sep_m,
            target,
        };
        self.csv.record(&view)?;
        self.bin.record(&view)?;
        self.fig.record(&view)?;
        if let Some(l) = self.live.as_deref_mut() {
            l.record(&view)?;
        }
        Ok(done)
    }
}
