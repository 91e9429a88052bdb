//! The data that crosses the role boundaries each tick (DESIGN 3): what the world
//! publishes (frame), what the coordinator publishes (globals, goals) and what an agent
//! sends back (control). The wire crate mirrors these field for field.

use crate::geometry::V2;
use crate::switching::Phase;

/// Vehicle kind; ids are per kind (UGV 0..n_ugv, UAV 0..n_uav).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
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

/// One vehicle as the world publishes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// m.
    pub pos: V2,
    /// m/s: a UAV's velocity state; a UGV's last applied command (0 at tick 0).
    pub vel: V2,
    pub alive: bool,
}

/// The world's state at tick t.
#[derive(Debug, Clone, PartialEq)]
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

/// What the coordinator publishes for tick t.
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, PartialEq)]
pub struct Goals {
    pub generation: u32,
    pub points: Vec<V2>,
}
