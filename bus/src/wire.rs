//! Wire types: the bytes that travel over iceoryx2 shared memory.
//!
//! Every type is `#[repr(C)]`, made only of `f64`/`u64`/`u32` (and arrays of them),
//! and derives [`ZeroCopySend`] with an explicit `type_name`, so that the type
//! check iceoryx2 performs when a process opens a service (name, size, alignment)
//! is independent of the crate path. Padding is explicit (`_pad`) so that no
//! uninitialised byte is ever shared.
//!
//! | service      | payload                | user header     |
//! |--------------|------------------------|-----------------|
//! | `frame`      | `[VehicleState]` slice, in index order | [`FrameHeader`] |
//! | `globals`    | [`Globals`]            | –               |
//! | `control`    | [`Control`]            | –               |
//! | `messages`   | `[[f64; 8]]` slice, in fleet order | [`MessagesHeader`] |
//! | `goals`      | `[[f64; 2]]` slice     | [`GoalsHeader`] |
//! | `lifecycle`  | [`Lifecycle`]          | –               |
//! | `roster`     | [`Roster`]             | –               |
//! | `auction`    | [`AuctionMsg`]         | –               |
//!
//! These are the only shapes of the tick's data on the wire, and the functions at the
//! end of this file the only conversions to and from the model (`cordon_core::frame`).
//! A conversion from the wire validates against the run's [`Shape`] (fleet, columns):
//! counts, slice lengths, ids, kinds, phase and column, finite numbers. A sample that
//! fails is a [`WireError`]; the receiver drops and counts it, never indexes with it.

use cordon_core::frame::{
    AgentId, Answer, Control as ModelControl, Fleet, Frame, Globals as ModelGlobals, Goals, Msg, Vehicle, MSG_WORDS,
};
#[cfg(doc)]
use cordon_core::index::ugv_index;
use cordon_core::index::Grid;
use cordon_core::model::Model;
use cordon_core::switching::Phase;
use cordon_core::V2;
use iceoryx2::prelude::ZeroCopySend;

/// Bit 0 of [`VehicleState::flags`]: the vehicle is alive (not destroyed).
pub const FLAG_ALIVE: u32 = 1 << 0;
/// Bit 1 of [`VehicleState::flags`]: the vehicle is active (participates this tick).
pub const FLAG_ACTIVE: u32 = 1 << 1;

/// State of one vehicle inside a frame. 40 bytes.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::VehicleState")]
pub struct VehicleState {
    /// Position (m).
    pub pos: [f64; 2],
    /// Velocity (m/s).
    pub vel: [f64; 2],
    /// [`FLAG_ALIVE`] | [`FLAG_ACTIVE`].
    pub flags: u32,
    /// The vehicle's number within its kind (UGV `0..n_ugv`, UAV `0..n_uav`): a frame's
    /// slots are in index order, not in id order (see [`FrameHeader`]).
    pub id: u32,
}

impl VehicleState {
    /// True if [`FLAG_ALIVE`] is set.
    pub fn is_alive(&self) -> bool {
        self.flags & FLAG_ALIVE != 0
    }
    /// True if [`FLAG_ACTIVE`] is set.
    pub fn is_active(&self) -> bool {
        self.flags & FLAG_ACTIVE != 0
    }
}

/// User header of a frame sample. Slots `0..n_ugv` are the UGVs in the order of the
/// world's spatial index (`cordon_core::index::ugv_index`): sorted by (row, column) of
/// the cell of side `cell` from `origin` ([`cordon_core::index::cell_key`]), then by id;
/// slots `n_ugv..n_ugv+n_uav` are the UAVs in id order. An agent thereby reads only
/// the cells around it (`crate::FrameView`), never the whole frame.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::FrameHeader")]
pub struct FrameHeader {
    /// Tick index of this frame.
    pub tick: u64,
    /// Simulated time (s).
    pub t: f64,
    /// The index's origin (m): the lower-left corner of cell (0, 0).
    pub origin: [f64; 2],
    /// The index's cell side (m, already padded: `Grid::cell`).
    pub cell: f64,
    /// Number of UGVs.
    pub n_ugv: u32,
    /// Number of UAVs.
    pub n_uav: u32,
    /// Mission phase.
    pub phase: u32,
    /// Current column.
    pub column: u32,
    /// 1: the run is over, every receiver exits. The stop frame may carry no vehicles.
    pub stop: u32,
    /// Explicit padding, always 0.
    pub _pad: u32,
}

impl FrameHeader {
    /// True for the stop frame.
    pub fn is_stop(&self) -> bool {
        self.stop != 0
    }
}

/// Per-tick global values published by the coordinator.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::Globals")]
pub struct Globals {
    /// Tick these values belong to.
    pub tick: u64,
    /// Global gamma (UGVs).
    pub gamma: f64,
    /// log of global beta (UGVs).
    pub log_beta: f64,
    /// Global phi_g.
    pub phi_g: f64,
    /// Global gamma (UAVs).
    pub gamma_a: f64,
    /// log of global beta (UAVs).
    pub log_beta_a: f64,
    /// Mission phase.
    pub phase: u32,
    /// Current column.
    pub column: u32,
    /// Generation of the goals these values were computed with.
    pub goal_generation: u32,
    /// Samples the coordinator has dropped so far (malformed, or not from a registered
    /// publisher); the world reports them in `summary.faults`.
    pub dropped: u32,
}

/// The control an agent computed for one tick, or (`state` not 0) the agent's
/// lifecycle announcement: an agent announces `ready` and `exiting` on its control
/// service, and the publisher of its ready sample is its registration (see
/// `crate::roster`). So the world holds no lifecycle connection per agent: three open
/// files a vehicle, not five (docs/protocol.md, "Lifecycle").
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::Control")]
pub struct Control {
    /// Tick of the frame this control answers.
    pub tick: u64,
    /// Agent id (`0..n_ugv+n_uav`, UGVs first: `cordon_core::frame::Fleet`).
    pub id: u32,
    /// Samples this agent has dropped so far (malformed, or not from a registered
    /// publisher); the world reports them in `summary.faults`.
    pub dropped: u32,
    /// Control value (UGV: velocity, UAV: acceleration).
    pub value: [f64; 2],
    /// Its message to its neighbours (`cordon_core::frame::Msg`), every word finite;
    /// every word NaN: it sends none ([`NO_MESSAGE`]).
    pub msg: [f64; MSG_WORDS],
    /// The phase it announces, coded as in [`FrameHeader`] (`run.decentralised`).
    pub phase: u32,
    /// The column of that phase.
    pub column: u32,
    /// Messages it perceived this tick.
    pub heard: u32,
    /// Samples from the coordinator that reached it after the assignment, so far.
    pub central: u32,
    /// 0: a control for `tick`. [`STATE_READY`] or [`STATE_EXITING`]: an announcement
    /// (`tick`, `value`, `msg`, `phase`, `column`, `heard` and `central` mean nothing).
    pub state: u32,
    /// The announcing process's OS pid (announcements; 0 in a control).
    pub pid: u32,
}

/// The words of "no message" on the wire.
pub const NO_MESSAGE: [f64; MSG_WORDS] = [f64::NAN; MSG_WORDS];

/// User header of a messages sample: what every agent sent with its control of tick
/// `tick - 1`, relayed by the world with frame(`tick`). The payload is `n` messages,
/// one per vehicle in fleet order ([`NO_MESSAGE`] where none came).
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::MessagesHeader")]
pub struct MessagesHeader {
    /// The frame these messages go with.
    pub tick: u64,
    /// Number of messages in the payload (the fleet's size).
    pub n: u32,
    /// Explicit padding, always 0.
    pub _pad: u32,
}

/// One message from the wire: None for [`NO_MESSAGE`] or any non-finite word (a
/// receiver never acts on one).
pub fn msg_from_wire(w: &[f64; MSG_WORDS]) -> Option<Msg> {
    w.iter().all(|x| x.is_finite()).then_some(*w)
}

/// The wire form of one message.
pub fn msg_to_wire(m: Option<&Msg>) -> [f64; MSG_WORDS] {
    m.copied().unwrap_or(NO_MESSAGE)
}

/// User header of a goals sample; the payload is `n` points `[f64; 2]`, one per UGV.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::GoalsHeader")]
pub struct GoalsHeader {
    /// Monotonic goal generation (starts at 0 or 1, the coordinator decides).
    pub generation: u32,
    /// Number of points in the payload.
    pub n: u32,
}

/// [`Lifecycle::kind`] of a UGV agent.
pub const KIND_UGV: u32 = 0;
/// [`Lifecycle::kind`] of a UAV agent.
pub const KIND_UAV: u32 = 1;
/// [`Lifecycle::kind`] of the coordinator.
pub const KIND_COORDINATOR: u32 = 2;
/// [`Lifecycle::kind`] of the world.
pub const KIND_WORLD: u32 = 3;

/// The [`Lifecycle::kind`] of a vehicle.
pub fn lifecycle_kind(kind: cordon_core::frame::Kind) -> u32 {
    match kind {
        cordon_core::frame::Kind::Ugv => KIND_UGV,
        cordon_core::frame::Kind::Uav => KIND_UAV,
    }
}
/// [`Lifecycle::state`]: the process has all its ports and waits for the first frame.
pub const STATE_READY: u32 = 1;
/// [`Lifecycle::state`]: the process is leaving.
pub const STATE_EXITING: u32 = 2;
/// [`Lifecycle::state`]: the coordinator is computing the assignment (tick 0 may take
/// long; the world waits as long as the coordinator lives, see `crate::deadlines`).
pub const STATE_ASSIGNING: u32 = 3;

/// Announcement of a process (ready / assigning / exiting) and its registration: the
/// publishers it speaks through. Receivers accept samples from registered publishers
/// only (the world learns them here, everyone else from the [`Roster`]).
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[type_name("cordon_bus::Lifecycle")]
pub struct Lifecycle {
    /// Agent id for agents, 0 for coordinator and world.
    pub id: u32,
    /// [`KIND_UGV`], [`KIND_UAV`], [`KIND_COORDINATOR`] or [`KIND_WORLD`].
    pub kind: u32,
    /// OS process id.
    pub pid: u32,
    /// [`STATE_READY`], [`STATE_ASSIGNING`] or [`STATE_EXITING`].
    pub state: u32,
    /// The iceoryx2 ids (u128, low word first; [`split_id`]) of the publishers this
    /// process speaks through: agent `[control, 0]`, coordinator `[globals, goals]`,
    /// world `[frame, 0]`.
    pub publishers: [[u64; 2]; 2],
}

/// The world's registry of who may publish the run's frames, messages, globals and goals,
/// published once on `roster` before frame 0 (a service with exactly one publisher
/// that only the world creates, so it cannot be forged). Ids as [`split_id`].
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[type_name("cordon_bus::Roster")]
pub struct Roster {
    /// The world's frame publisher.
    pub frame: [u64; 2],
    /// The coordinator's globals publisher.
    pub globals: [u64; 2],
    /// The coordinator's goals publisher.
    pub goals: [u64; 2],
    /// The world's messages publisher (`comm.messages`; 0 in a run without messages).
    pub messages: [u64; 2],
}

/// A u128 iceoryx2 port id as two words (low first) and back.
pub fn split_id(v: u128) -> [u64; 2] {
    [v as u64, (v >> 64) as u64]
}

/// Inverse of [`split_id`].
pub fn join_id(w: [u64; 2]) -> u128 {
    (w[0] as u128) | ((w[1] as u128) << 64)
}

/// [`AuctionMsg::kind`]: a bid for `object` at `amount` in `round`.
pub const AUCTION_BID: u32 = 1;
/// [`AuctionMsg::kind`]: the agent has nothing to bid in `round` (it holds an object).
pub const AUCTION_NO_BID: u32 = 2;
/// [`AuctionMsg::kind`]: the agent's final result: it holds guard point `object`
/// ([`AUCTION_NONE`]: it is a spare) after `round` rounds and `bids` bids.
pub const AUCTION_RESULT: u32 = 3;
/// [`AuctionMsg::object`] of a result: no guard point (a spare).
pub const AUCTION_NONE: u32 = u32::MAX;

/// One message of the UGV agents' auction (`cordon_core::auction`). 48 bytes.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::AuctionMsg")]
pub struct AuctionMsg {
    /// The goal generation the auction is for (1: the initial assignment).
    pub generation: u32,
    /// Bids: the round (1-based). Result: the number of rounds.
    pub round: u32,
    /// Publishing UGV agent (`0..n_ugv`).
    pub agent: u32,
    /// [`AUCTION_BID`], [`AUCTION_NO_BID`] or [`AUCTION_RESULT`].
    pub kind: u32,
    /// Bid: the object bid for. Result: the guard point held, or [`AUCTION_NONE`].
    pub object: u32,
    /// Explicit padding, always 0.
    pub _pad: u32,
    /// Bid: the price offered (0 otherwise).
    pub amount: f64,
    /// Digest of the sender's replicated state the message was computed from (bids:
    /// after round - 1; result: the final state). Equal in every replica.
    pub digest: u64,
    /// Result: the number of bids of the whole auction (0 otherwise).
    pub bids: u64,
}

/// What every sample of a run must fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape {
    /// The vehicles and their numbering.
    pub fleet: Fleet,
    /// Number of columns: `Sweep(k)` needs `1 <= k <= columns`.
    pub columns: u32,
}

impl Shape {
    /// The shape of a run of `model`.
    pub fn of(model: &Model) -> Self {
        Shape { fleet: model.fleet(), columns: model.partition.columns.len() as u32 }
    }
}

/// Why a received sample is not a valid message of this run (the fields name what was
/// checked, what came and what the run expects).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[allow(missing_docs)]
pub enum WireError {
    #[error("{what}: {len} entries, the run has {expected}")]
    Length { what: &'static str, len: usize, expected: usize },
    #[error("frame for {n_ugv} UGVs and {n_uav} UAVs, the run has {} and {}", .expected.n_ugv, .expected.n_uav)]
    Fleet { n_ugv: u32, n_uav: u32, expected: Fleet },
    #[error("{what}: phase code ({phase}, {column}) is impossible with {columns} columns")]
    Phase { what: &'static str, phase: u32, column: u32, columns: u32 },
    #[error("{what}: a non-finite number (entry {index})")]
    NonFinite { what: &'static str, index: usize },
    #[error("{what}: agent id {id} is not in 0..{n}")]
    AgentId { what: &'static str, id: u32, n: usize },
    #[error("frame: unknown vehicle flags {flags:#x} (entry {index})")]
    Flags { flags: u32, index: usize },
    #[error("frame: the index (origin, cell {cell}) is not finite and positive")]
    Index { cell: f64 },
    #[error("frame: slot {index} holds vehicle {id}, which an earlier slot already held or the slot cannot hold")]
    Slot { index: usize, id: u32 },
}

fn v2(a: [f64; 2]) -> V2 {
    V2::new(a[0], a[1])
}

fn finite(what: &'static str, index: usize, xs: &[f64]) -> Result<(), WireError> {
    if xs.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(WireError::NonFinite { what, index })
    }
}

fn phase(what: &'static str, shape: &Shape, code: u32, column: u32) -> Result<Phase, WireError> {
    let bad = || WireError::Phase { what, phase: code, column, columns: shape.columns };
    let p = Phase::from_code(code, column).ok_or_else(bad)?;
    let ok = match p {
        Phase::Transit(k) | Phase::Sweep(k) => (1..=shape.columns).contains(&k),
        _ => column == 0,
    };
    if ok {
        Ok(p)
    } else {
        Err(bad())
    }
}

impl VehicleState {
    /// The wire form of one vehicle; `active`: it participates this tick.
    pub fn of(v: &Vehicle, active: bool) -> Self {
        VehicleState {
            pos: [v.pos.x, v.pos.y],
            vel: [v.vel.x, v.vel.y],
            flags: if v.alive { FLAG_ALIVE } else { 0 } | if active { FLAG_ACTIVE } else { 0 },
            id: 0,
        }
    }

    /// [`VehicleState::of`] for vehicle number `id` of its kind.
    pub fn with_id(v: &Vehicle, active: bool, id: usize) -> Self {
        VehicleState { id: id as u32, ..Self::of(v, active) }
    }

    /// The model's vehicle, checked (entry `index` of a frame).
    pub fn to_model(&self, index: usize) -> Result<Vehicle, WireError> {
        if self.flags & !(FLAG_ALIVE | FLAG_ACTIVE) != 0 {
            return Err(WireError::Flags { flags: self.flags, index });
        }
        finite("frame", index, &[self.pos[0], self.pos[1], self.vel[0], self.vel[1]])?;
        Ok(Vehicle { pos: v2(self.pos), vel: v2(self.vel), alive: self.is_alive() })
    }
}

impl FrameHeader {
    /// The header of frame(t), whose UGVs are indexed by `grid` ([`ugv_index`]).
    pub fn of(f: &Frame, grid: &Grid) -> Self {
        let (phase, column) = f.phase.code();
        FrameHeader {
            tick: f.tick,
            t: f.t,
            origin: [grid.origin().x, grid.origin().y],
            cell: grid.cell(),
            n_ugv: f.ugvs.len() as u32,
            n_uav: f.uavs.len() as u32,
            phase,
            column,
            stop: 0,
            _pad: 0,
        }
    }
}

/// Every vehicle of frame(t) in slot order: the UGVs in `grid`'s order
/// ([`ugv_index`] of `f`), then the UAVs by id; UAVs are active from the go on. `None`
/// if `grid` is not an index of every UGV of `f` with a finite position (the world's
/// frames always are).
pub fn frame_vehicles<'a>(f: &'a Frame, grid: &'a Grid) -> Option<impl Iterator<Item = VehicleState> + 'a> {
    if grid.entries().len() != f.ugvs.len() || grid.entries().iter().any(|e| e.id as usize >= f.ugvs.len()) {
        return None;
    }
    let active = f.phase.uavs_active();
    let ugvs = grid.entries().iter().map(|e| VehicleState::with_id(&f.ugvs[e.id as usize], true, e.id as usize));
    Some(ugvs.chain(f.uavs.iter().enumerate().map(move |(j, v)| VehicleState::with_id(v, active, j))))
}

/// A frame header and slice of `len` vehicles that can be a message of this run at all:
/// the run's fleet, and every vehicle (none in the stop frame).
pub fn check_frame_shape(h: &FrameHeader, len: usize, shape: &Shape) -> Result<(), WireError> {
    let f = shape.fleet;
    if (h.n_ugv as usize, h.n_uav as usize) != (f.n_ugv, f.n_uav) {
        return Err(WireError::Fleet { n_ugv: h.n_ugv, n_uav: h.n_uav, expected: f });
    }
    let expected = if h.is_stop() { 0 } else { f.len() };
    if len != expected {
        return Err(WireError::Length { what: "frame", len, expected });
    }
    Ok(())
}

/// The header's tick, time and phase, and its index, checked against the run's shape
/// and a slice of `len` vehicles.
pub fn check_frame_header(h: &FrameHeader, len: usize, shape: &Shape) -> Result<Phase, WireError> {
    check_frame_shape(h, len, shape)?;
    if h.is_stop() {
        // the stop frame carries no vehicles: never a frame to read
        return Err(WireError::Length { what: "frame", len, expected: shape.fleet.len() });
    }
    finite("frame header", 0, &[h.t])?;
    if !(h.origin.iter().all(|x| x.is_finite()) && h.cell > 0.0 && h.cell.is_finite()) {
        return Err(WireError::Index { cell: h.cell });
    }
    phase("frame", shape, h.phase, h.column)
}

/// frame(t) back from the wire, whole (the coordinator's view), checked against the
/// run's shape: each kind's slots hold every id of the kind exactly once.
pub fn frame_from_wire(h: &FrameHeader, vs: &[VehicleState], shape: &Shape) -> Result<Frame, WireError> {
    let phase = check_frame_header(h, vs.len(), shape)?;
    let n_ugv = shape.fleet.n_ugv;
    let (ugv_slots, uav_slots) = vs.split_at(n_ugv);
    let none = Vehicle { pos: V2::zeros(), vel: V2::zeros(), alive: false };
    let mut ugvs = vec![none; n_ugv];
    let mut uavs = vec![none; shape.fleet.n_uav];
    for (out, slots, first) in [(&mut ugvs, ugv_slots, 0), (&mut uavs, uav_slots, n_ugv)] {
        let mut seen = vec![false; out.len()];
        for (k, s) in slots.iter().enumerate() {
            let index = first + k;
            let v = s.to_model(index)?;
            let id = s.id as usize;
            match seen.get_mut(id) {
                Some(b) if !*b => *b = true,
                _ => return Err(WireError::Slot { index, id: s.id }),
            }
            out[id] = v;
        }
    }
    Ok(Frame { tick: h.tick, t: h.t, phase, ugvs, uavs })
}

impl Globals {
    /// The wire form of globals(t), with the coordinator's count of dropped samples.
    pub fn of(g: &ModelGlobals, dropped: u32) -> Self {
        let (phase, column) = g.phase.code();
        Globals {
            tick: g.tick,
            gamma: g.gamma,
            log_beta: g.log_beta,
            phi_g: g.phi_g,
            gamma_a: g.gamma_a,
            log_beta_a: g.log_beta_a,
            phase,
            column,
            goal_generation: g.goal_generation,
            dropped,
        }
    }

    /// The model's globals, checked against the run's shape.
    pub fn to_model(&self, shape: &Shape) -> Result<ModelGlobals, WireError> {
        finite("globals", 0, &[self.gamma, self.log_beta, self.phi_g, self.gamma_a, self.log_beta_a])?;
        Ok(ModelGlobals {
            tick: self.tick,
            gamma: self.gamma,
            log_beta: self.log_beta,
            phi_g: self.phi_g,
            gamma_a: self.gamma_a,
            log_beta_a: self.log_beta_a,
            phase: phase("globals", shape, self.phase, self.column)?,
            goal_generation: self.goal_generation,
        })
    }
}

impl Control {
    /// The wire form of one agent's control, with its count of dropped samples.
    pub fn of(c: &ModelControl, fleet: &Fleet, dropped: u32) -> Self {
        let a = &c.answer;
        let (phase, column) = a.announce.code();
        Control {
            tick: c.tick,
            id: fleet.number(c.agent) as u32,
            dropped,
            value: [c.value.x, c.value.y],
            msg: msg_to_wire(a.msg.as_ref()),
            phase,
            column,
            heard: a.heard,
            central: a.central,
            state: 0,
            pid: 0,
        }
    }

    /// Agent `id`'s announcement of `state` ([`STATE_READY`] or [`STATE_EXITING`]) from
    /// process `pid`, with its count of dropped samples.
    pub fn announcement(id: u32, pid: u32, state: u32, dropped: u32) -> Self {
        Control { id, pid, state, dropped, msg: NO_MESSAGE, ..Default::default() }
    }

    /// True for an announcement, false for a control.
    pub fn is_announcement(&self) -> bool {
        self.state != 0
    }

    /// The rest of the answer, checked: a known phase and column, a message whose
    /// words are all finite or all NaN (none).
    pub fn answer(&self, shape: &Shape) -> Result<Answer, WireError> {
        let announce = phase("control", shape, self.phase, self.column)?;
        let msg = msg_from_wire(&self.msg);
        if msg.is_none() && !self.msg.iter().all(|x| x.is_nan()) {
            return Err(WireError::NonFinite { what: "control message", index: self.id as usize });
        }
        Ok(Answer { msg, announce, heard: self.heard, central: self.central })
    }

    /// The agent this control claims to come from, checked against the fleet. The value
    /// itself is the world's to judge (`World::check_control`: finite, within the limit).
    pub fn agent(&self, fleet: &Fleet) -> Result<AgentId, WireError> {
        fleet.agent(self.id as usize).ok_or(WireError::AgentId { what: "control", id: self.id, n: fleet.len() })
    }
}

/// A goal set back from the wire: one finite point per UGV.
pub fn goals_from_wire(h: &GoalsHeader, pts: &[[f64; 2]], shape: &Shape) -> Result<Goals, WireError> {
    let n = shape.fleet.n_ugv;
    if h.n as usize != n || pts.len() != n {
        return Err(WireError::Length { what: "goals", len: pts.len().min(h.n as usize), expected: n });
    }
    for (i, p) in pts.iter().enumerate() {
        finite("goals", i, p)?;
    }
    Ok(Goals { generation: h.generation, points: pts.iter().copied().map(v2).collect() })
}

/// The wire form of a goal set.
pub fn goals_to_wire(g: &Goals) -> (GoalsHeader, Vec<[f64; 2]>) {
    (GoalsHeader { generation: g.generation, n: g.points.len() as u32 }, g.points.iter().map(|p| [p.x, p.y]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_padded_explicitly() {
        assert_eq!(core::mem::size_of::<VehicleState>(), 40);
        assert_eq!(core::mem::size_of::<FrameHeader>(), 64);
        assert_eq!(core::mem::size_of::<Globals>(), 64);
        assert_eq!(core::mem::size_of::<Control>(), 120);
        assert_eq!(core::mem::size_of::<MessagesHeader>(), 16);
        assert_eq!(core::mem::size_of::<GoalsHeader>(), 8);
        assert_eq!(core::mem::size_of::<Lifecycle>(), 48);
        assert_eq!(core::mem::size_of::<Roster>(), 64);
        assert_eq!(core::mem::size_of::<AuctionMsg>(), 48);
        assert_eq!(join_id(split_id(u128::MAX - 7)), u128::MAX - 7);
    }

    #[test]
    fn flags() {
        let v = VehicleState { flags: FLAG_ALIVE, ..Default::default() };
        assert!(v.is_alive());
        assert!(!v.is_active());
    }

    fn shape() -> Shape {
        Shape { fleet: Fleet { n_ugv: 2, n_uav: 1 }, columns: 4 }
    }

    fn frame() -> Frame {
        let v = |x: f64, alive| Vehicle { pos: V2::new(x, -x / 3.0), vel: V2::new(0.1 * x, 1e-300), alive };
        Frame {
            tick: 7,
            t: 0.35,
            phase: Phase::Sweep(2),
            ugvs: vec![v(1.5, true), v(-2.0, false)],
            uavs: vec![v(9.0, true)],
        }
    }

    fn grid(f: &Frame) -> Grid {
        let pos: Vec<V2> = f.ugvs.iter().map(|v| v.pos).collect();
        Grid::build(&pos, |_| true, 1.0)
    }

    #[test]
    fn the_model_round_trips_bit_for_bit() {
        let f = frame();
        let g = grid(&f);
        let vs: Vec<VehicleState> = frame_vehicles(&f, &g).into_iter().flatten().collect();
        assert!(vs[2].is_active(), "UAVs are active in the sweep");
        // slots in index order, rows (y) first: UGV 0 (y = -0.5) is in row 0, UGV 1 in row 1
        assert_eq!(vs.iter().map(|v| v.id).collect::<Vec<_>>(), [0, 1, 0]);
        let back = frame_from_wire(&FrameHeader::of(&f, &g), &vs, &shape()).unwrap();
        assert_eq!(back, f);
        // a grid that is not of this frame's UGVs is refused, not published
        assert!(frame_vehicles(&f, &Grid::build(&[V2::zeros()], |_| true, 1.0)).is_none());
        let g = ModelGlobals {
            tick: 7,
            gamma: 0.1,
            log_beta: -3.25,
            phi_g: 1e-4,
            gamma_a: 2.0,
            log_beta_a: 0.0,
            phase: Phase::Converge,
            goal_generation: 2,
        };
        let w = Globals::of(&g, 5);
        assert_eq!((w.to_model(&shape()).unwrap(), w.dropped), (g, 5));
        let fleet = shape().fleet;
        let answer = Answer {
            msg: Some([1.0, -2.0, 0.0, 1e-300, 5.0, 0.0, -1.0, 7.0]),
            announce: Phase::Sweep(3),
            heard: 4,
            central: 9,
        };
        let c = ModelControl { tick: 7, agent: AgentId::uav(0), value: V2::new(0.5, -0.25), answer };
        let wc = Control::of(&c, &fleet, 3);
        assert_eq!((wc.id, wc.dropped, wc.agent(&fleet)), (2, 3, Ok(AgentId::uav(0))));
        assert_eq!(wc.answer(&shape()).unwrap(), answer);
        // no message is NaN on the wire; a message with one non-finite word is refused
        let none = Control::of(&ModelControl { answer: Answer::default(), ..c }, &fleet, 0);
        assert_eq!(none.answer(&shape()).unwrap().msg, None);
        let mut bad = wc;
        bad.msg[3] = f64::INFINITY;
        assert!(bad.answer(&shape()).is_err());
        bad.msg = NO_MESSAGE;
        bad.column = 9;
        assert!(bad.answer(&shape()).is_err(), "column 9 of 4");
        let goals = Goals { generation: 3, points: vec![V2::new(1.0, 2.0), V2::new(-3.0, 4.5)] };
        let (h, pts) = goals_to_wire(&goals);
        assert_eq!(goals_from_wire(&h, &pts, &shape()).unwrap(), goals);
    }

    #[test]
    fn malformed_samples_are_errors_never_panics() {
        let f = frame();
        let g = grid(&f);
        let vs: Vec<VehicleState> = frame_vehicles(&f, &g).into_iter().flatten().collect();
        let h = FrameHeader::of(&f, &g);
        let s = shape();
        // an id twice (so another missing), an id out of range, a UAV id out of range
        for (slot, id) in [(0, 1), (1, 2), (2, 1)] {
            let mut bad = vs.clone();
            bad[slot].id = id;
            assert!(matches!(frame_from_wire(&h, &bad, &s), Err(WireError::Slot { .. })), "slot {slot} id {id}");
        }
        // the index itself
        for cell in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(frame_from_wire(&FrameHeader { cell, ..h }, &vs, &s), Err(WireError::Index { .. })));
        }
        // a stop header over no vehicles is no frame to convert (and no panic)
        assert!(matches!(frame_from_wire(&FrameHeader { stop: 1, ..h }, &[], &s), Err(WireError::Length { .. })));
        let nan_origin = FrameHeader { origin: [f64::NAN, 0.0], ..h };
        assert!(matches!(frame_from_wire(&nan_origin, &vs, &s), Err(WireError::Index { .. })));
        // wrong slice length, wrong fleet
        assert!(matches!(frame_from_wire(&h, &vs[..2], &s), Err(WireError::Length { .. })));
        let other = FrameHeader { n_ugv: 3, ..h };
        assert!(matches!(frame_from_wire(&other, &vs, &s), Err(WireError::Fleet { .. })));
        // impossible phase and columns
        for (phase, column) in [(2, 0), (2, 5), (9, 0), (1, 3)] {
            let bad = FrameHeader { phase, column, ..h };
            assert!(matches!(frame_from_wire(&bad, &vs, &s), Err(WireError::Phase { .. })), "({phase}, {column})");
        }
        // NaN and unknown flags
        let mut nan = vs.clone();
        nan[1].pos[0] = f64::NAN;
        assert!(matches!(frame_from_wire(&h, &nan, &s), Err(WireError::NonFinite { index: 1, .. })));
        let mut flags = vs.clone();
        flags[0].flags = 0x80;
        assert!(matches!(frame_from_wire(&h, &flags, &s), Err(WireError::Flags { .. })));
        let inf = Globals { gamma: f64::INFINITY, ..Globals::default() };
        assert!(inf.to_model(&s).is_err());
        assert!(Globals { phase: 2, column: 9, ..Globals::default() }.to_model(&s).is_err());
        // control ids out of range
        assert!(Control { id: 3, ..Control::default() }.agent(&s.fleet).is_err());
        // goals: count, slice length, NaN
        let g = GoalsHeader { generation: 1, n: 2 };
        assert!(goals_from_wire(&g, &[[0.0, 0.0]], &s).is_err());
        assert!(goals_from_wire(&GoalsHeader { n: 3, ..g }, &[[0.0; 2]; 3], &s).is_err());
        assert!(goals_from_wire(&g, &[[0.0, f64::NAN], [0.0, 0.0]], &s).is_err());
    }
}
