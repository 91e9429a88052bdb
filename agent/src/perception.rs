//! What an agent sees of its neighbours (`comm.delay_ticks`, `comm.drop_prob`,
//! `comm.range`, DESIGN 4): stale, dropped and range-limited copies of the other
//! vehicles of its own kind. Its own state is always exact. Seeded per agent
//! (`Stream::Comm` + the agent's bus id), so a run is deterministic in one process or
//! in many.

use cordon_core::frame::Vehicle;
use cordon_core::rng::{Rng, Stream};
use cordon_core::scenario::Comm;
use cordon_core::V2;
use std::collections::VecDeque;

/// One other vehicle as perceived: position, velocity, visible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seen {
    pub pos: V2,
    pub vel: V2,
    pub visible: bool,
}

/// The perception filter of one agent.
#[derive(Debug, Clone)]
pub struct Perception {
    delay: usize,
    drop_prob: f64,
    range: f64,
    history: VecDeque<Vec<Vehicle>>,
    last: Vec<Option<Vehicle>>,
    rng: Rng,
}

impl Perception {
    pub fn new(comm: &Comm, seed: u64, bus_id: u32) -> Self {
        Perception {
            delay: comm.delay_ticks as usize,
            drop_prob: comm.drop_prob,
            range: comm.range,
            history: VecDeque::new(),
            last: Vec::new(),
            rng: Rng::new(seed, Stream::Comm, bus_id as u64),
        }
    }

    /// True when the filter is the identity (the defaults): the fast path.
    pub fn is_perfect(&self) -> bool {
        self.delay == 0 && self.drop_prob == 0.0 && self.range == f64::INFINITY
    }

    /// Perceive `group` (this tick's true states of the agent's own kind) as agent `me`.
    pub fn perceive(&mut self, me: usize, group: &[Vehicle]) -> Vec<Seen> {
        if self.is_perfect() {
            return group.iter().map(|v| Seen { pos: v.pos, vel: v.vel, visible: true }).collect();
        }
        self.history.push_back(group.to_vec());
        while self.history.len() > self.delay + 1 {
            self.history.pop_front();
        }
        // the oldest kept frame is `delay` ticks old (or the first frame, early on)
        let delayed = &self.history[0];
        if self.last.len() != group.len() {
            self.last = vec![None; group.len()];
        }
        let own = group[me].pos;
        let mut out = Vec::with_capacity(group.len());
        for (j, truth) in group.iter().enumerate() {
            if j == me {
                out.push(Seen { pos: truth.pos, vel: truth.vel, visible: true });
                continue;
            }
            let dropped = self.drop_prob > 0.0 && self.rng.uniform() < self.drop_prob;
            if !dropped {
                self.last[j] = delayed.get(j).copied();
            }
            match self.last[j] {
                Some(v) if (v.pos - own).norm() <= self.range => {
                    out.push(Seen { pos: v.pos, vel: v.vel, visible: true })
                }
                Some(v) => out.push(Seen { pos: v.pos, vel: v.vel, visible: false }),
                None => out.push(Seen { pos: truth.pos, vel: truth.vel, visible: false }),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::scenario::Nav;

    fn comm(delay: u32, drop: f64, range: f64) -> Comm {
        Comm { nav: Nav::Central, delay_ticks: delay, drop_prob: drop, range }
    }

    fn group(x: f64) -> Vec<Vehicle> {
        vec![
            Vehicle { pos: V2::new(0.0, 0.0), vel: V2::zeros(), alive: true },
            Vehicle { pos: V2::new(x, 0.0), vel: V2::zeros(), alive: true },
        ]
    }

    #[test]
    fn delay_shows_old_positions_and_range_hides_far_ones() {
        let mut p = Perception::new(&comm(2, 0.0, f64::INFINITY), 1, 0);
        assert_eq!(p.perceive(0, &group(1.0))[1].pos.x, 1.0);
        assert_eq!(p.perceive(0, &group(2.0))[1].pos.x, 1.0);
        assert_eq!(p.perceive(0, &group(3.0))[1].pos.x, 1.0);
        assert_eq!(p.perceive(0, &group(4.0))[1].pos.x, 2.0);
        let mut r = Perception::new(&comm(0, 0.0, 10.0), 1, 0);
        assert!(r.perceive(0, &group(5.0))[1].visible);
        assert!(!r.perceive(0, &group(15.0))[1].visible);
    }

    #[test]
    fn drops_keep_the_last_value_and_are_seeded() {
        let run = |seed| {
            let mut p = Perception::new(&comm(0, 0.5, f64::INFINITY), seed, 3);
            (0..200).map(|i| p.perceive(0, &group(i as f64))[1].pos.x).collect::<Vec<f64>>()
        };
        let a = run(1);
        assert_eq!(a, run(1));
        assert_ne!(a, run(2));
        let stale = a.iter().enumerate().filter(|(i, x)| **x != *i as f64).count();
        assert!(stale > 50 && stale < 150, "{stale}");
    }
}
