//! Control laws as plug-ins (issue 11): a UGV control law ([`UgvLaw`]) and a UAV
//! guidance law ([`UavLaw`]) are each a trait over what the agent really has — its own
//! state and goal, the neighbours it perceived through the comm knobs
//! (`crate::perception`), the goal set in force, and the coordinator's globals only when
//! the law says it needs them ([`UgvLaw::needs_globals`]). Output: its command.
//!
//! A [`Registry`] maps names to laws; `ugv.controller` and `uav.controller` choose one
//! (default `"paper"`), and a law's own keys live in `[ugv.<name>]` / `[uav.<name>]`
//! (README "Write your own controller", docs/laws.md).
//!
//! Adding a built-in law is one file in this folder and its name in the [`builtin!`]
//! line below; a law outside this crate is added with [`Registry::register`].

mod registry;

pub use registry::{Keys, LawCtx, LawKey, Registry};

use cordon_core::frame::{Globals, Vehicle, LAW_WORDS};
use cordon_core::switching::Phase;
use cordon_core::V2;

use crate::perception::Seen;

/// What a UGV law is given on one tick (DESIGN 2.2).
#[derive(Debug, Clone, Copy)]
pub struct UgvInput<'a> {
    pub tick: u64,
    /// This UGV's number within the UGVs.
    pub id: usize,
    /// Its own state (exact), alive: a dead UGV's command is zero before any law runs.
    pub me: Vehicle,
    /// Its goal (metres): `goals[id]`.
    pub goal: V2,
    /// Every UGV's goal by number: the goal set in force, which every agent receives
    /// from the coordinator's goals message at the assignment (and at a reassignment).
    pub goals: &'a [V2],
    /// The UGVs it perceived (after delay, drops and range), ascending numbers; may
    /// include itself and UGVs farther than its sensing zone.
    pub seen: &'a [Seen],
    /// The coordinator's globals of this tick; `Some` whenever the law needs them.
    pub globals: Option<&'a Globals>,
}

/// What a UAV law is given on one tick (DESIGN 2.3).
#[derive(Debug, Clone, Copy)]
pub struct UavInput<'a> {
    pub tick: u64,
    /// This UAV's number within the UAVs.
    pub id: usize,
    /// Its own state (exact).
    pub me: Vehicle,
    /// frame(t)'s phase: the coordinator's decision of the previous tick; with
    /// `run.decentralised`, the phase this UAV decided (`cordon_core::agreement`).
    pub frame_phase: Phase,
    /// The UAVs it perceived, ascending numbers, itself included.
    pub seen: &'a [Seen],
    /// The coordinator's globals of this tick; `Some` whenever the law needs them.
    pub globals: Option<&'a Globals>,
}

/// A UGV control law: one velocity command a tick.
pub trait UgvLaw: Send + std::fmt::Debug {
    /// Whether the agent must wait for the coordinator's globals of each tick.
    fn needs_globals(&self) -> bool;
    /// The velocity command u_i, m/s (the world saturates nothing for it).
    fn velocity(&mut self, input: &UgvInput) -> V2;
    /// The words it sends its neighbours with this tick's command (called after
    /// [`UgvLaw::velocity`]; a law whose [`Spec::messages`] is set). Default: zeros.
    fn message(&self) -> [f64; LAW_WORDS] {
        [0.0; LAW_WORDS]
    }
    /// Its estimate of phi_g on this tick (scaled frame), if it makes one: the world
    /// compares it with the coordinator's (`summary.decentralised.phi_error`).
    fn phi_estimate(&self) -> Option<f64> {
        None
    }
}

/// A UAV guidance law: one acceleration command a tick.
pub trait UavLaw: Send + std::fmt::Debug {
    /// Whether the agent must wait for the coordinator's globals of each tick.
    fn needs_globals(&self) -> bool;
    /// The acceleration command w_i, m/s^2.
    fn accel(&mut self, input: &UavInput) -> V2;
    /// The words it sends the other UAVs with this tick's command (after
    /// [`UavLaw::accel`]; a law whose [`Spec::messages`] is set). Default: zeros.
    fn message(&self) -> [f64; LAW_WORDS] {
        [0.0; LAW_WORDS]
    }
}

/// Builds a UGV law for one agent.
pub type MakeUgv = fn(&LawCtx) -> Box<dyn UgvLaw>;
/// Builds a UAV law for one agent.
pub type MakeUav = fn(&LawCtx) -> Box<dyn UavLaw>;

/// One law as the registry holds it: its name, its own keys and its constructor.
#[derive(Debug, Clone, Copy)]
pub struct Spec<M> {
    /// The name `ugv.controller` / `uav.controller` selects (`[a-z0-9_-]{1,40}`).
    pub name: &'static str,
    /// Its own keys, `[ugv.<name>]` / `[uav.<name>]`.
    pub keys: &'static [LawKey],
    /// It exchanges messages with its neighbours: choosing it sets `comm.messages`.
    pub messages: bool,
    pub make: M,
}

/// A law for one kind of vehicle.
#[derive(Debug, Clone, Copy)]
pub enum Law {
    Ugv(Spec<MakeUgv>),
    Uav(Spec<MakeUav>),
}

/// Declares the built-in law files and lists them for [`Registry::builtin`].
macro_rules! builtin {
    ($($law:ident),* $(,)?) => {
        $(pub mod $law;)*
        /// Every built-in law, file by file.
        pub(crate) fn builtin_laws() -> Vec<Law> {
            [$($law::LAWS),*].concat()
        }
    };
}

// The registry line: one name per law file.
builtin!(paper, local, dnf, consensus);
