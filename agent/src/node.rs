//! The `cordon-agent` process: one vehicle's control every tick, over the bus.
//!
//! ```text
//! ports (+ the auction port for a UGV in auction mode) -> announce ready
//! loop { wait frame(t) (a dead or silent world ends it) -> stop? exit
//!        [tick 0, auction: agree on every goal with the other UGV agents]
//!        [a law that needs them: wait globals(t)] -> goal set in force -> Agent::step
//!        -> publish control(t) }
//! ```
//! The step is [`crate::Agent::step`], the very function the in-process runner calls.

use std::time::Instant;

use cordon_bus::auction::{agent_port, agree_on_goals, AuctionError};
use cordon_bus::process::{wait_for_world, PeerError};
use cordon_bus::{AgentPort, BusError, BusSpec, Deadlines, FrameMsg};
use cordon_core::frame::{AgentId, Control, Goals, Kind};
use cordon_core::model::Model;
use cordon_core::V2;

use crate::faults::Fault;
use crate::{Agent, Observation};
use cordon_core::frame::Vehicle;

/// Why an agent process stopped before the stop frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NodeError {
    #[error("agent {agent}: {source}")]
    Bus { agent: AgentId, source: BusError },
    #[error("agent {agent}: {source}")]
    World { agent: AgentId, source: PeerError },
    #[error("agent {agent}: {source}")]
    Auction { agent: AgentId, source: AuctionError },
    #[error("agent {agent}: no goal in goal set {generation}")]
    NoGoal { agent: AgentId, generation: u32 },
    #[error("agent {agent}: {source}")]
    Law { agent: AgentId, source: cordon_core::scenario::ScenarioError },
}

/// How the process was started.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The world's pid: exit as soon as it is gone.
    pub world_pid: Option<u32>,
    /// A fault to inject (fault tests only).
    pub fault: Option<Fault>,
}

/// Runs until the stop frame.
pub fn run(model: &Model, spec: &BusSpec, agent: AgentId, opts: &Options) -> Result<(), NodeError> {
    let bus = |source| NodeError::Bus { agent, source };
    let world = |source| NodeError::World { agent, source };
    let d = Deadlines::default();
    let mut me =
        Agent::new(&std::sync::Arc::new(model.clone()), agent).map_err(|source| NodeError::Law { agent, source })?;
    let mut port = AgentPort::new(spec, agent, me.needs_globals()).map_err(bus)?;
    // the auction port exists before we are ready: every subscriber before the first bid
    let mut auction = agent_port(model, spec, agent).map_err(bus)?;
    let rogue = match opts.fault {
        Some(Fault::OtherId(n)) => model.fleet().agent(n as usize).map(|a| AgentPort::new(spec, a, false)).transpose(),
        _ => Ok(None),
    }
    .map_err(bus)?;
    port.announce_ready().map_err(bus)?;
    if opts.fault == Some(Fault::Hang) {
        loop {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        }
    }
    let mut rogue = rogue;
    let mut goals: Option<Goals> = None;
    let mut last: Option<u64> = None;
    // where this UGV was last tick: its slot is looked for around there first
    let mut hint: Option<V2> = None;
    let mut around: Vec<(usize, Vehicle)> = Vec::new();
    loop {
        let frame = match wait_for_world(|dl| port.wait_frame(last, dl), opts.world_pid, d.world_silence) {
            Ok(Some(FrameMsg::Frame(f))) => f,
            Ok(Some(FrameMsg::Stop { .. }) | None) => return Ok(()),
            Err(e) => return Err(world(e)),
        };
        let tick = frame.tick();
        if matches!(opts.fault, Some(Fault::CrashAt(n)) if tick >= n) {
            // SAFETY: killing ourselves, as a crash would.
            unsafe {
                libc::kill(std::process::id() as i32, libc::SIGKILL);
            }
        }
        // auction assignment: on frame 0 the UGVs agree on every goal before control 0
        if let Some(a) = auction.as_mut().filter(|_| goals.is_none()) {
            let whole = match frame.to_frame() {
                Ok(f) => f,
                Err(e) => {
                    port.drop_malformed_frame(&e);
                    continue;
                }
            };
            let g = agree_on_goals(a, model, &whole, agent.index as u32, opts.world_pid);
            goals = Some(g.map_err(|source| NodeError::Auction { agent, source })?);
        }
        let globals = if me.needs_globals() {
            match port.wait_globals(tick, Instant::now() + d.world_silence) {
                Ok(g) => Some(g),
                Err(BusError::Stopped) => return Ok(()),
                Err(BusError::Superseded { .. }) => {
                    // fell behind: skip to the newest frame
                    last = Some(tick);
                    continue;
                }
                Err(e) => return Err(bus(e)),
            }
        } else {
            None
        };
        let mut generation = 0;
        let points: &[V2] = if agent.kind == Kind::Ugv {
            // Take whatever newer goal set has arrived (a reassignment after a loss);
            // central: the globals name the generation in force, wait for it if need be.
            let need = globals.map_or(1, |g| g.goal_generation.max(1));
            if let Some(g) = port.latest_goals().map_err(bus)? {
                let newer = goals.as_ref().is_none_or(|have| g.generation > have.generation);
                // central: never ahead of the generation the globals name
                if newer && globals.is_none_or(|gl| g.generation <= gl.goal_generation) {
                    goals = Some(g.clone());
                }
            }
            if goals.as_ref().is_none_or(|g| g.generation < need) {
                goals = Some(port.wait_goals(need, Instant::now() + d.world_silence).map_err(bus)?.clone());
            }
            let g = goals.as_ref().ok_or(NodeError::NoGoal { agent, generation: need })?;
            if g.points.get(agent.index).is_none() {
                return Err(NodeError::NoGoal { agent, generation: g.generation });
            }
            generation = g.generation;
            // every UGV's goal: the law may weigh its neighbours' (ugv.controller = "dnf")
            &g.points
        } else {
            &[]
        };
        // own state and the vehicles around it, read from the frame's slots: the cells
        // around this UGV only (the very set `Grid::near` gives the in-process runner)
        let own = match agent.kind {
            Kind::Ugv => frame.ugv_around(agent.index, hint, me.radius().unwrap_or(f64::INFINITY), &mut around),
            Kind::Uav => frame.uavs(&mut around).and_then(|()| {
                around.get(agent.index).map(|e| e.1).ok_or(cordon_bus::wire::WireError::AgentId {
                    what: "frame (own slot)",
                    id: agent.index as u32,
                    n: around.len(),
                })
            }),
        };
        let own = match own {
            Ok(v) => v,
            Err(e) => {
                port.drop_malformed_frame(&e);
                continue;
            }
        };
        hint = Some(own.pos);
        // the neighbours' messages relayed with this frame, read in place
        let wire = port.messages(tick).map_err(bus)?;
        let base = match agent.kind {
            Kind::Ugv => 0,
            Kind::Uav => model.n_ugv(),
        };
        let lookup = |j: usize| wire.and_then(|w| w.get(base + j)).and_then(cordon_bus::wire::msg_from_wire);
        let msgs: crate::perception::Messages = if wire.is_some() { Some(&lookup) } else { None };
        let obs = Observation {
            tick,
            frame_phase: frame.phase(),
            me: own,
            around: &around,
            msgs,
            goal_generation: generation,
        };
        let (mut u, answer) = me.step(&obs, globals.as_ref(), points);
        let delay_us = u64::from(model.scenario.comm.compute_delay_us)
            + if let Some(Fault::Slow(us)) = opts.fault { us } else { 0 };
        if delay_us > 0 {
            std::thread::sleep(std::time::Duration::from_micros(delay_us));
        }
        match opts.fault {
            Some(Fault::Nan(n)) if tick >= n => u = V2::new(f64::NAN, f64::NAN),
            Some(Fault::TooFast(n)) if tick >= n => u *= 1000.0,
            _ => {}
        }
        port.publish_control(&Control { tick, agent, value: u, answer }).map_err(bus)?;
        if let Some(r) = rogue.as_mut() {
            let other = r.agent();
            // a second publisher speaking for another agent: the world must reject it
            let value = V2::new(1e3, 1e3);
            let _ = r.publish_control(&Control { tick, agent: other, value, answer: Default::default() });
        }
        last = Some(tick);
    }
}
