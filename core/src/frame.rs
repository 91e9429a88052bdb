//! The data that crosses the role boundaries each tick (DESIGN 3): what the world
//! publishes (frame), what the coordinator publishes (globals, goals) and what an agent
//! sends back (a control). The wire crate (`cordon-bus`) has the one `#[repr(C)]` shape
//! of each and the only conversions; run.bin encodes these very types.

use crate::geometry::V2;
use crate::switching::Phase;
use serde::{Deserialize, Serialize};

/// Vehicle kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Kind {
    Ugv,
    Uav,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Ugv => "ugv",
            Kind::Uav => "uav",
        }
    }
}

/// One vehicle: its kind and its index within the kind (UGV 0..n_ugv, UAV 0..n_uav).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct AgentId {
    pub kind: Kind,
    pub index: usize,
}

impl AgentId {
    pub fn ugv(index: usize) -> Self {
        AgentId { kind: Kind::Ugv, index }
    }

    pub fn uav(index: usize) -> Self {
        AgentId { kind: Kind::Uav, index }
    }
}

impl std::fmt::Display for AgentId {
    /// `ugv 3`, `uav 1` (as in summary.json and every message).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.kind.name(), self.index)
    }
}

/// The fleet and its one numbering of all vehicles: UGVs first (`0..n_ugv`), then UAVs
/// (`n_ugv..n_ugv + n_uav`). The number is what the wire and every per-run list use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fleet {
    pub n_ugv: usize,
    pub n_uav: usize,
}

impl Fleet {
    /// Vehicles in all.
    pub fn len(&self) -> usize {
        self.n_ugv + self.n_uav
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether `a` is one of this fleet's vehicles.
    pub fn contains(&self, a: AgentId) -> bool {
        a.index < self.count(a.kind)
    }

    /// Vehicles of one kind.
    pub fn count(&self, kind: Kind) -> usize {
        match kind {
            Kind::Ugv => self.n_ugv,
            Kind::Uav => self.n_uav,
        }
    }

    /// The fleet-wide number of `a` (its index in frames and lists).
    pub fn number(&self, a: AgentId) -> usize {
        match a.kind {
            Kind::Ugv => a.index,
            Kind::Uav => self.n_ugv + a.index,
        }
    }

    /// The vehicle with fleet-wide number `n`, None outside the fleet.
    pub fn agent(&self, n: usize) -> Option<AgentId> {
        if n < self.n_ugv {
            Some(AgentId::ugv(n))
        } else if n < self.len() {
            Some(AgentId::uav(n - self.n_ugv))
        } else {
            None
        }
    }

    /// Every vehicle in number order.
    pub fn iter(&self) -> impl Iterator<Item = AgentId> + '_ {
        (0..self.n_ugv).map(AgentId::ugv).chain((0..self.n_uav).map(AgentId::uav))
    }
}

/// One vehicle as the world publishes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    /// m.
    pub pos: V2,
    /// m/s: a UAV's velocity state; a UGV's last applied command (0 at tick 0).
    pub vel: V2,
    pub alive: bool,
}

/// The world's state at tick t.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    pub tick: u64,
    /// s = tick * dt.
    pub t: f64,
    /// The coordinator's phase decided on the previous tick (what `nav = "local"`
    /// agents act on; central agents use `Globals::phase` of this very tick).
    pub phase: Phase,
    pub ugvs: Vec<Vehicle>,
    pub uavs: Vec<Vehicle>,
}

impl Frame {
    /// The fleet this frame holds.
    pub fn fleet(&self) -> Fleet {
        Fleet { n_ugv: self.ugvs.len(), n_uav: self.uavs.len() }
    }

    /// One vehicle's state, None outside the frame.
    pub fn vehicle(&self, a: AgentId) -> Option<&Vehicle> {
        match a.kind {
            Kind::Ugv => self.ugvs.get(a.index),
            Kind::Uav => self.uavs.get(a.index),
        }
    }
}

/// What the coordinator publishes for tick t.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Globals {
    pub tick: u64,
    /// UGV gamma (scaled) and B = ln beta, and phi_g.
    pub gamma: f64,
    pub log_beta: f64,
    pub phi_g: f64,
    /// UAV formation gamma_a (scaled) and B_a.
    pub gamma_a: f64,
    pub log_beta_a: f64,
    /// The phase of this tick (decided on this tick's frame).
    pub phase: Phase,
    pub goal_generation: u32,
}

/// The goal of every UGV (guard point, or its own initial position for a spare).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Goals {
    pub generation: u32,
    pub points: Vec<V2>,
}

/// Words of one neighbour message (docs/laws.md "Messages").
pub const MSG_WORDS: usize = 8;
/// The words a law fills: `0..LAW_WORDS`.
pub const LAW_WORDS: usize = 6;
/// The word holding the law's estimate of phi_g (scaled frame; negative: none), which
/// the world compares with the coordinator's (`summary.decentralised.phi_error`).
pub const WORD_PHI: usize = 6;
/// The word of the go agreement: the newest tick at which the sender knew of a UGV not
/// yet ready (`crate::agreement`).
pub const WORD_NOT_YET: usize = 7;

/// What an agent sends its neighbours with its control of tick t: the world relays it
/// with frame(t + 1), and a receiver perceives it through the same delay, drops and
/// range as the sender's state (docs/laws.md "Messages"). Every word is finite.
pub type Msg = [f64; MSG_WORDS];

/// An agent's answer besides its command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Answer {
    /// Its message to its neighbours, if it sends one.
    pub msg: Option<Msg>,
    /// The phase it believes in (`run.decentralised`: the world's phase is the latest
    /// of its vehicles' announcements; otherwise unused).
    pub announce: Phase,
    /// Messages it perceived this tick (its neighbours', after the comm knobs).
    pub heard: u32,
    /// Samples from the coordinator that reached it after the assignment, so far.
    pub central: u32,
}

impl Default for Answer {
    fn default() -> Self {
        Answer { msg: None, announce: Phase::Assign, heard: 0, central: 0 }
    }
}

/// What one agent answers to frame(t): a UGV's velocity [m/s] or a UAV's acceleration
/// [m/s^2], and the rest of its [`Answer`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Control {
    pub tick: u64,
    pub agent: AgentId,
    pub value: V2,
    pub answer: Answer,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_numbering_ugvs_first() {
        let f = Fleet { n_ugv: 3, n_uav: 2 };
        let all: Vec<AgentId> = f.iter().collect();
        assert_eq!(all.len(), 5);
        for (n, a) in all.iter().enumerate() {
            assert_eq!(f.number(*a), n);
            assert_eq!(f.agent(n), Some(*a));
            assert!(f.contains(*a));
        }
        assert_eq!(f.agent(3), Some(AgentId::uav(0)));
        assert_eq!(f.agent(5), None);
        assert!(!f.contains(AgentId::uav(2)));
        assert_eq!(AgentId::uav(1).to_string(), "uav 1");
    }
}
