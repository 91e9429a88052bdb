//! What an agent sees of the other vehicles of its kind (`comm.delay_ticks`,
//! `comm.drop_prob`, `comm.range`, DESIGN 4), from the vehicles *around it* only: stale,
//! dropped and range-limited copies. Its own state is always exact.
//!
//! - delay d: vehicle j is seen where it was d ticks ago;
//! - drop p: each tick, agent i's update of j is lost with probability p, decided by a
//!   pure hash of (seed, i, j, tick) (`cordon_core::rng::hashed_uniform`), so the
//!   decision never depends on which other vehicles were looked at or in what order;
//!   the last update received is kept: the newest tick t' <= t whose update arrived,
//!   looked back at most [`LOOKBACK`] ticks (beyond that j is not seen);
//! - range: j is seen only within `range` of the agent's own (exact) position.
//!
//! A neighbour's message (`comm.messages`) is part of its update: it is seen, dropped
//! and delayed together with the state it came with (the message j sent with its
//! control of tick t - 1, relayed with frame(t)).
//!
//! The agent keeps the vehicles around it of the last `d + LOOKBACK` ticks (only with
//! a delay or drops): memory O(neighbours x (d + LOOKBACK)), work O(neighbours) a tick
//! (plus one id comparison per neighbour and tick, and a merge when the ids around change).
//! The caller must pass every vehicle within [`Perception::radius`] of the agent.

use cordon_core::frame::{Msg, Vehicle};
use cordon_core::rng::{hashed_uniform, Stream};
use cordon_core::scenario::Comm;
use std::collections::VecDeque;

/// How far back a dropped update is replaced by an earlier one, ticks.
pub const LOOKBACK: usize = 32;

/// One other vehicle as perceived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    /// The vehicle's number within its kind.
    pub id: usize,
    pub vehicle: Vehicle,
    /// Its message that came with this state (None: it sent none, or it is the agent
    /// itself).
    pub msg: Option<Msg>,
}

/// Where an agent looks up the messages of the vehicles around it, by number within
/// its kind.
pub type Messages<'a> = Option<&'a dyn Fn(usize) -> Option<Msg>>;

/// The perception filter of one agent.
#[derive(Debug, Clone)]
pub struct Perception {
    delay: usize,
    drop_prob: f64,
    range: f64,
    seed: u64,
    /// The agent's fleet number (the drop hash's key).
    me: u64,
    /// The vehicles around the agent on the latest ticks, newest last (ascending ids).
    /// The vehicles around on each kept tick (ascending ids), each with whether its ids
    /// are those of the tick before.
    history: VecDeque<(Vec<Entry>, bool)>,
}

impl Perception {
    pub fn new(comm: &Comm, seed: u64, number: u32) -> Self {
        Perception {
            delay: comm.delay_ticks as usize,
            drop_prob: comm.drop_prob,
            range: comm.range,
            seed,
            me: u64::from(number),
            history: VecDeque::new(),
        }
    }

    /// True when the filter is the identity (the defaults): the fast path.
    pub fn is_perfect(&self) -> bool {
        self.delay == 0 && self.drop_prob == 0.0 && self.range == f64::INFINITY
    }

    /// How far around itself (metres) the agent must be given the other vehicles so that
    /// every one it can see is among them: the law's own reach `reach`, and — with a
    /// delay or drops — as far as a vehicle at top speed `speed` (m/s) could have moved
    /// over the ticks it may look back (`dt` s each).
    pub fn radius(&self, reach: f64, speed: f64, dt: f64) -> f64 {
        let back = if self.delay == 0 && self.drop_prob == 0.0 { 0 } else { self.delay + LOOKBACK };
        reach.min(self.range) + 2.0 * speed * dt * back as f64
    }

    /// Perceive, on `tick`, the vehicles `around` the agent (its kind, ascending ids,
    /// itself included or not) as the agent at `own` (exact position), with their
    /// messages from `msgs`. Returns the ones it sees, ascending ids.
    pub fn perceive(
        &mut self,
        tick: u64,
        own: Vehicle,
        me: usize,
        around: &[(usize, Vehicle)],
        msgs: Messages,
    ) -> Vec<Seen> {
        let visible = |v: &Vehicle| (v.pos - own.pos).norm() <= self.range;
        let msg_of = |j: usize| if j == me { None } else { msgs.and_then(|m| m(j)) };
        if self.delay == 0 && self.drop_prob == 0.0 {
            return around
                .iter()
                .filter(|(j, v)| *j == me || visible(v))
                .map(|&(id, vehicle)| Seen { id, vehicle: if id == me { own } else { vehicle }, msg: msg_of(id) })
                .collect();
        }
        let list: Vec<_> = around.iter().map(|&(j, v)| (j, v, msg_of(j))).collect();
        let same_ids = self
            .history
            .back()
            .is_some_and(|(p, _)| p.len() == list.len() && p.iter().zip(&list).all(|(a, b)| a.0 == b.0));
        self.history.push_back((list, same_ids));
        while self.history.len() > self.delay + LOOKBACK + 1 {
            self.history.pop_front();
        }
        // history[newest - k] holds the vehicles around on tick - k
        let newest = self.history.len() - 1;
        let at = |k: usize| -> Option<&Vec<Entry>> { newest.checked_sub(k).map(|i| &self.history[i].0) };
        let lookup =
            |list: &Vec<Entry>, j: usize| list.binary_search_by_key(&j, |e| e.0).ok().map(|i| (list[i].1, list[i].2));
        let mut out = Vec::new();
        // candidates: every vehicle around on a tick whose state an update may carry
        // (the union of the kept ticks' ids; consecutive ticks mostly hold the same ids,
        // so a tick with the ids of the one before is skipped, the others merged in order)
        let mut ids: Vec<usize> = Vec::new();
        for (i, (list, same_ids)) in self.history.iter().enumerate() {
            if i == 0 || !same_ids {
                ids = union_sorted(&ids, list.iter().map(|e| e.0));
            }
        }
        for j in ids {
            if j == me {
                out.push(Seen { id: j, vehicle: own, msg: None });
                continue;
            }
            // the newest tick whose update of j arrived, looking back at most LOOKBACK ticks
            let received = (0..=LOOKBACK).find(|&k| {
                let t = tick.checked_sub(k as u64);
                t.is_some_and(|t| {
                    !(self.drop_prob > 0.0
                        && hashed_uniform(self.seed, Stream::Drop, self.me, j as u64, t) < self.drop_prob)
                })
            });
            // that update carries j's state `delay` ticks before it was sent (the oldest
            // kept tick early in the run)
            let Some(k) = received else { continue };
            let Some(list) = at((k + self.delay).min(newest)) else { continue };
            if let Some((v, msg)) = lookup(list, j).filter(|(v, _)| visible(v)) {
                out.push(Seen { id: j, vehicle: v, msg });
            }
        }
        out
    }
}

/// One vehicle around the agent on a kept tick: its id, its state, its message.
type Entry = (usize, Vehicle, Option<Msg>);

/// The sorted, duplicate-free union of `a` (sorted, no duplicates) and `b` (ascending).
fn union_sorted(a: &[usize], b: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut out = Vec::with_capacity(a.len());
    let mut a = a.iter().copied().peekable();
    for x in b {
        while let Some(y) = a.next_if(|&y| y < x) {
            out.push(y);
        }
        a.next_if_eq(&x);
        if out.last() != Some(&x) {
            out.push(x);
        }
    }
    out.extend(a);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::scenario::Nav;
    use cordon_core::V2;

    fn comm(delay: u32, drop: f64, range: f64) -> Comm {
        Comm {
            nav: Nav::Central,
            delay_ticks: delay,
            drop_prob: drop,
            range,
            uav_range: range,
            messages: false,
            compute_delay_us: 0,
        }
    }

    fn v(x: f64) -> Vehicle {
        Vehicle { pos: V2::new(x, 0.0), vel: V2::zeros(), alive: true }
    }

    fn around(x: f64) -> Vec<(usize, Vehicle)> {
        vec![(0, v(0.0)), (1, v(x))]
    }

    fn seen_x(s: &[Seen]) -> Option<f64> {
        s.iter().find(|s| s.id == 1).map(|s| s.vehicle.pos.x)
    }

    #[test]
    fn union_sorted_merges_without_duplicates() {
        assert_eq!(union_sorted(&[1, 4, 7], [0, 4, 5, 9].into_iter()), vec![0, 1, 4, 5, 7, 9]);
        assert_eq!(union_sorted(&[], [2, 3].into_iter()), vec![2, 3]);
        assert_eq!(union_sorted(&[2, 3], std::iter::empty()), vec![2, 3]);
        assert_eq!(union_sorted(&[2, 3], [2, 3].into_iter()), vec![2, 3]);
    }

    #[test]
    fn delay_shows_old_positions_and_range_hides_far_ones() {
        let mut p = Perception::new(&comm(2, 0.0, f64::INFINITY), 1, 0);
        let xs: Vec<Option<f64>> =
            (0..4).map(|t| seen_x(&p.perceive(t, v(0.0), 0, &around(t as f64 + 1.0), None))).collect();
        assert_eq!(xs, vec![Some(1.0), Some(1.0), Some(1.0), Some(2.0)]);
        let mut r = Perception::new(&comm(0, 0.0, 10.0), 1, 0);
        assert!(seen_x(&r.perceive(0, v(0.0), 0, &around(5.0), None)).is_some());
        assert!(seen_x(&r.perceive(1, v(0.0), 0, &around(15.0), None)).is_none());
        let perfect = Perception::new(&comm(0, 0.0, f64::INFINITY), 1, 0);
        assert!(perfect.is_perfect());
        assert_eq!(perfect.radius(200.0, 11.0, 0.05), 200.0);
        assert!(p.radius(200.0, 11.0, 0.05) > 200.0 + 2.0 * 11.0 * 0.05 * 30.0);
    }

    #[test]
    fn drops_keep_the_last_update_and_do_not_depend_on_the_order_of_looking() {
        let run = |seed, with_third: bool| {
            let mut p = Perception::new(&comm(0, 0.5, f64::INFINITY), seed, 3);
            (0..200u64)
                .map(|t| {
                    let mut a = around(t as f64);
                    if with_third {
                        a.push((2, v(-(t as f64))));
                    }
                    seen_x(&p.perceive(t, v(0.0), 0, &a, None))
                })
                .collect::<Vec<Option<f64>>>()
        };
        let a = run(1, false);
        assert_eq!(a, run(1, false));
        assert_eq!(a, run(1, true), "another vehicle in view changes nothing about vehicle 1");
        assert_ne!(a, run(2, false));
        let stale = a.iter().enumerate().filter(|(t, x)| **x != Some(*t as f64)).count();
        assert!(stale > 50 && stale < 150, "{stale}");
        assert!(a.iter().all(|x| x.is_some()), "0.5^33: never lost for good here");
    }
}
