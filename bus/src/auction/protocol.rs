//! `ugv.assignment = "auction"` across processes: the UGV agents assign the guard
//! points among themselves, no coordinator in the loop (`cordon_core::auction` has the
//! algorithm and its bound; [`super::port::AuctionPort`] the transport).
//!
//! ```text
//! every UGV agent, on frame 0:  cost = distance_matrix(guard points, frame-0 UGV positions)
//!   round r: my bid (bid() at the prices after r - 1) or "no bid" ─► publish
//!            collect round r from every UGV agent ─► check digests ─► resolve_round
//!   done:    goal of every UGV; publish my result (the point I hold, the final digest)
//! coordinator, on frame 0:      collect every UGV's result ─► check they agree
//!                               ─► Coordinator::adopt ─► goals generation 1 (relayed)
//! ```
//!
//! Every agent replicates the whole auction state and applies the same deterministic
//! round function to the same bits (every bid's f64 travels verbatim), so all replicas
//! are identical after every round — each message carries the digest of its sender's
//! state, and a mismatch is an error, never a guess — and the in-process run
//! (`Coordinator::assign` → `cordon_core::auction::auction`, the same two functions)
//! yields the same goals bit for bit.

use super::port::{AuctionPort, AuctionRound};
use crate::deadlines::Deadlines;
use crate::error::BusError;
use crate::process::alive;
use crate::spec::BusSpec;
use crate::wire::{AuctionMsg, AUCTION_BID, AUCTION_NONE, AUCTION_NO_BID, AUCTION_RESULT};
use cordon_core::assignment::distance_matrix;
use cordon_core::auction::{bid, finish, resolve_round, Bid, Problem, EPS_M};
use cordon_core::frame::{AgentId, Frame, Goals, Kind};
use cordon_core::model::Model;
use cordon_core::scenario::AssignmentKind;
use cordon_core::V2;
use std::time::{Duration, Instant};

/// The auction of the initial assignment is for goal generation 1.
pub const GENERATION: u32 = 1;

/// Why an auction across processes failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AuctionError {
    /// The bus failed during `what`.
    #[error("{what}: {source}")]
    Bus {
        /// The round or step.
        what: String,
        /// The bus error.
        source: BusError,
    },
    /// Two processes claim one UGV agent's id.
    #[error("{what}: two processes speak for UGV agent(s) {agents:?}")]
    Conflict {
        /// The round or step.
        what: String,
        /// The agents claimed twice.
        agents: Vec<u32>,
    },
    /// The world's process is gone.
    #[error("{what}: the world is gone")]
    WorldGone {
        /// The round or step.
        what: String,
    },
    /// Some UGV agents did not answer within [`Deadlines::auction_round`].
    #[error("{what}: no answer within {} s from UGV agent(s) {missing:?}", .waited.as_secs())]
    Silent {
        /// The round or step.
        what: String,
        /// How long it waited.
        waited: Duration,
        /// Who did not answer.
        missing: Vec<u32>,
    },
    /// A peer broke the protocol (a diverged replica, a wrong message kind, results
    /// that are not a matching, ...).
    #[error("{what}: {why}")]
    Protocol {
        /// The round or step.
        what: String,
        /// What was wrong.
        why: String,
    },
    /// The auction algorithm rejected the problem or a round (`cordon_core::auction`).
    #[error("auction: {0}")]
    Algorithm(String),
}

fn protocol(what: impl Into<String>, why: impl Into<String>) -> AuctionError {
    AuctionError::Protocol { what: what.into(), why: why.into() }
}

/// What one agent's auction cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AuctionStats {
    /// Rounds of all eps-scaling phases.
    pub rounds: u32,
    /// Bids of all agents (the other round messages were "no bid"s).
    pub bids: u64,
    /// Every round message of every agent (bids and "no bid"s) plus the results.
    pub messages: u64,
    /// Wall time of this agent's auction.
    pub wall: Duration,
    /// Digest of the final state (equal in every replica).
    pub digest: u64,
}

/// Waits for `collect` in liveness slices until it is complete, the round deadline
/// passed, or the world (pid known) is gone.
fn wait_round(
    mut collect: impl FnMut(Instant) -> Result<AuctionRound, BusError>,
    world_pid: Option<u32>,
    what: &str,
) -> Result<AuctionRound, AuctionError> {
    let d = Deadlines::default();
    let end = Instant::now() + d.auction_round;
    loop {
        let r = collect((Instant::now() + d.liveness).min(end))
            .map_err(|source| AuctionError::Bus { what: what.to_string(), source })?;
        if !r.conflicting.is_empty() {
            return Err(AuctionError::Conflict { what: what.to_string(), agents: r.conflicting });
        }
        if r.complete() {
            return Ok(r);
        }
        if world_pid.is_some_and(|pid| !alive(pid)) {
            return Err(AuctionError::WorldGone { what: what.to_string() });
        }
        if Instant::now() >= end {
            return Err(AuctionError::Silent { what: what.to_string(), waited: d.auction_round, missing: r.missing });
        }
    }
}

/// Runs the whole auction as UGV agent `my_id` from the frame-0 positions `initial`
/// of every UGV; returns the goal of every UGV (its guard point, or its own initial
/// position for a spare) and what it cost. Publishes this agent's result for the
/// coordinator at the end. `world_pid`: give up as soon as the world is gone.
pub fn run_auction(
    port: &mut AuctionPort,
    model: &Model,
    my_id: u32,
    initial: &[V2],
    world_pid: Option<u32>,
) -> Result<(Vec<V2>, AuctionStats), AuctionError> {
    let started = Instant::now();
    let me = my_id as usize;
    let n = model.n_ugv();
    if initial.len() != n || me >= n {
        return Err(protocol("auction", format!("UGV {me} of {} positions, the scenario has {n} UGVs", initial.len())));
    }
    let points = &model.partition.guard_points;
    let p =
        Problem::new(&distance_matrix(points, initial), EPS_M).map_err(|e| AuctionError::Algorithm(e.to_string()))?;
    let expected = vec![true; n];
    let max = p.max_rounds();
    let mut s = p.initial_state();
    let mut messages = 0u64;
    while !s.is_done() {
        if s.round >= max {
            return Err(AuctionError::Algorithm(format!("no end after {} rounds", s.round)));
        }
        let round = s.round + 1;
        let digest = s.digest();
        let mut msg = AuctionMsg {
            generation: GENERATION,
            round,
            agent: my_id,
            kind: AUCTION_NO_BID,
            digest,
            ..Default::default()
        };
        if let Some(b) = s.is_bidding(me).then(|| bid(me, p.row(me), &s.prices, s.eps)).flatten() {
            (msg.kind, msg.object, msg.amount) = (AUCTION_BID, b.object as u32, b.amount);
        }
        port.publish_bid(&msg)
            .map_err(|source| AuctionError::Bus { what: format!("auction round {round}"), source })?;
        let what = format!("auction round {round}");
        let got = wait_round(|d| port.collect(GENERATION, round, &expected, d), world_pid, &what)?;
        messages += got.messages.len() as u64;
        let mut bids = Vec::new();
        for m in &got.messages {
            if m.digest != digest {
                return Err(protocol(
                    what,
                    format!("UGV agent {}'s state differs from ours (diverged replica)", m.agent),
                ));
            }
            match m.kind {
                AUCTION_BID => bids.push(Bid { bidder: m.agent as usize, object: m.object as usize, amount: m.amount }),
                AUCTION_NO_BID => {}
                k => return Err(protocol(what, format!("UGV agent {} sent message kind {k}", m.agent))),
            }
        }
        // resolve_round also checks that exactly the free bidders bid.
        s = resolve_round(&s, &bids).map_err(|e| AuctionError::Algorithm(e.to_string()))?;
    }
    let outcome = finish(&p, &s).map_err(|e| AuctionError::Algorithm(e.to_string()))?;
    let mut goals = initial.to_vec();
    let mut held = AUCTION_NONE;
    for (pt, &v) in outcome.assignment.vehicle_of_point.iter().enumerate() {
        goals[v] = points[pt];
        if v == me {
            held = pt as u32;
        }
    }
    let result = AuctionMsg {
        generation: GENERATION,
        round: s.round,
        agent: my_id,
        kind: AUCTION_RESULT,
        object: held,
        digest: outcome.digest,
        bids: s.bids,
        ..Default::default()
    };
    port.publish_result(&result).map_err(|source| AuctionError::Bus { what: "auction result".into(), source })?;
    let stats = AuctionStats {
        rounds: s.round,
        bids: s.bids,
        messages: messages + n as u64,
        wall: started.elapsed(),
        digest: outcome.digest,
    };
    Ok((goals, stats))
}

/// The coordinator's side: waits for every UGV agent's result, checks that they all
/// ended in the same state and that the points they claim form a matching, and returns
/// `vehicle_of_point` for `Coordinator::adopt` (the coordinator computes nothing).
pub fn collect_result(
    port: &mut AuctionPort,
    model: &Model,
    world_pid: Option<u32>,
) -> Result<(Vec<usize>, AuctionStats), AuctionError> {
    let started = Instant::now();
    let n = model.n_ugv();
    let n_points = model.partition.guard_points.len();
    let expected = vec![true; n];
    let got = wait_round(|d| port.collect_results(GENERATION, &expected, d), world_pid, "auction results")?;
    let first = got.messages.first().copied().unwrap_or_default();
    let mut of_point: Vec<Option<usize>> = vec![None; n_points];
    for m in &got.messages {
        if (m.digest, m.round, m.bids) != (first.digest, first.round, first.bids) {
            return Err(protocol(
                "auction results",
                format!("UGV agents {} and {} ended in different states", first.agent, m.agent),
            ));
        }
        if m.object == AUCTION_NONE {
            continue;
        }
        match of_point.get_mut(m.object as usize) {
            Some(slot @ None) => *slot = Some(m.agent as usize),
            Some(Some(other)) => {
                return Err(protocol(
                    "auction results",
                    format!("UGV agents {other} and {} both claim point {}", m.agent, m.object),
                ))
            }
            None => {
                return Err(protocol("auction results", format!("UGV agent {} claims point {}", m.agent, m.object)))
            }
        }
    }
    let of_point: Option<Vec<usize>> = of_point.into_iter().collect();
    let of_point = of_point.ok_or_else(|| protocol("auction results", "a guard point is held by no UGV"))?;
    let stats = AuctionStats {
        rounds: first.round,
        bids: first.bids,
        messages: u64::from(first.round) * n as u64 + n as u64,
        wall: started.elapsed(),
        digest: first.digest,
    };
    Ok((of_point, stats))
}

fn auction_mode(model: &Model) -> bool {
    model.scenario.ugv.assignment == AssignmentKind::Auction
}

/// The agent process's auction port: UGV agents in auction mode only. Create it before
/// announcing ready (every subscriber must exist before the first bid).
pub fn agent_port(model: &Model, spec: &BusSpec, agent: AgentId) -> Result<Option<AuctionPort>, BusError> {
    if agent.kind != Kind::Ugv || !auction_mode(model) {
        return Ok(None);
    }
    AuctionPort::agent(spec, agent.index as u32).map(Some)
}

/// The coordinator process's auction port (an observer), in auction mode only.
pub fn observer_port(model: &Model, spec: &BusSpec) -> Result<Option<AuctionPort>, BusError> {
    if !auction_mode(model) {
        return Ok(None);
    }
    AuctionPort::observer(spec).map(Some)
}

/// UGV agent, on frame 0: run the auction with every other UGV agent; the goals of
/// generation [`GENERATION`] (the coordinator relays the very same set).
pub fn agree_on_goals(
    port: &mut AuctionPort,
    model: &Model,
    frame0: &Frame,
    bus_id: u32,
    world_pid: Option<u32>,
) -> Result<Goals, AuctionError> {
    if frame0.tick != 0 {
        return Err(protocol("auction", format!("the first frame seen is tick {}, not 0", frame0.tick)));
    }
    let pos: Vec<V2> = frame0.ugvs.iter().map(|v| v.pos).collect();
    let (points, st) = run_auction(port, model, bus_id, &pos, world_pid)?;
    tracing::debug!(
        "ugv {bus_id}: auction done: {} rounds, {} bids, {} messages, {:.1} ms",
        st.rounds,
        st.bids,
        st.messages,
        st.wall.as_secs_f64() * 1e3
    );
    Ok(Goals { generation: GENERATION, points })
}

/// Coordinator, on frame 0: the UGV agents' result as `vehicle_of_point` for
/// `Coordinator::adopt`.
pub fn relay(port: &mut AuctionPort, model: &Model, world_pid: Option<u32>) -> Result<Vec<usize>, AuctionError> {
    let (of_point, st) = collect_result(port, model, world_pid)?;
    tracing::info!(
        "auction by the {} UGV agents: {} rounds, {} bids, {} messages (with the no-bids and results); \
         results in {:.1} ms after frame 0",
        model.n_ugv(),
        st.rounds,
        st.bids,
        st.messages,
        st.wall.as_secs_f64() * 1e3
    );
    Ok(of_point)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{remove_run, WakeStrategy};

    /// 17 UGV agents (threads, each with its own port) and the coordinator's relay
    /// reproduce the in-process auction exactly, with spares.
    #[test]
    fn threads_over_shared_memory_equal_the_in_process_auction() {
        let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/paper.toml")).unwrap();
        let set = ["ugv.count=17".to_string(), "area.columns=1".to_string(), "run.seed=4".to_string()];
        let scenario = cordon_core::scenario::parse(&src, "paper.toml", "paper", &set).unwrap();
        let model = Model::new(&scenario).unwrap();
        let init = cordon_core::init::initial_state(&scenario).unwrap();
        let n_points = model.partition.guard_points.len();
        assert!(n_points < 17, "spares: {n_points} points");
        let cost = distance_matrix(&model.partition.guard_points, &init.ugv_pos);
        let want = cordon_core::auction::run(&Problem::new(&cost, EPS_M).unwrap()).unwrap();
        let spec = BusSpec::for_model(&format!("tra{}", std::process::id()), &model, WakeStrategy::Futex).unwrap();
        let ready = std::sync::Arc::new(std::sync::Barrier::new(18));
        let coordinator = {
            let (spec, model, ready) = (spec.clone(), model.clone(), ready.clone());
            std::thread::spawn(move || {
                let mut port = AuctionPort::observer(&spec).unwrap();
                ready.wait();
                collect_result(&mut port, &model, None)
            })
        };
        let agents: Vec<_> = (0..17u32)
            .map(|i| {
                let (spec, model, ready, pos) = (spec.clone(), model.clone(), ready.clone(), init.ugv_pos.clone());
                std::thread::spawn(move || {
                    let mut port = AuctionPort::agent(&spec, i).unwrap();
                    ready.wait();
                    let r = run_auction(&mut port, &model, i, &pos, None);
                    std::thread::sleep(Duration::from_millis(300));
                    r
                })
            })
            .collect();
        let results: Vec<_> = agents.into_iter().map(|h| h.join().unwrap().unwrap()).collect();
        let (of_point, cstats) = coordinator.join().unwrap().unwrap();
        assert_eq!(of_point, want.assignment.vehicle_of_point);
        let mut goals = init.ugv_pos.clone();
        for (p, &v) in of_point.iter().enumerate() {
            goals[v] = model.partition.guard_points[p];
        }
        for (g, st) in &results {
            assert_eq!(*g, goals);
            assert_eq!((st.rounds, st.bids, st.digest), (want.rounds, want.bids, want.digest));
            assert_eq!(st.messages, u64::from(want.rounds) * 17 + 17);
        }
        assert_eq!((cstats.rounds, cstats.bids), (want.rounds, want.bids));
        println!(
            "17 UGVs, {n_points} points: {} rounds, {} bids, {} messages, {:?} per agent",
            want.rounds, want.bids, results[0].1.messages, results[0].1.wall
        );
        let _ = remove_run(&spec.run);
    }
}
