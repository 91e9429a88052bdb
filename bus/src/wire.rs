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
//! | `frame`      | `[VehicleState]` slice | [`FrameHeader`] |
//! | `globals`    | [`Globals`]            | –               |
//! | `control`    | [`Control`]            | –               |
//! | `goals`      | `[[f64; 2]]` slice     | [`GoalsHeader`] |
//! | `lifecycle`  | [`Lifecycle`]          | –               |
//! | `auction`    | [`AuctionMsg`]         | –               |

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
    /// Explicit padding, always 0.
    pub _pad: u32,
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

/// User header of a frame sample. Vehicles `0..n_ugv` are UGVs, `n_ugv..n_ugv+n_uav` UAVs.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::FrameHeader")]
pub struct FrameHeader {
    /// Tick index of this frame.
    pub tick: u64,
    /// Simulated time (s).
    pub t: f64,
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
    /// Explicit padding, always 0.
    pub _pad: u32,
}

/// The control an agent computed for one tick.
#[repr(C)]
#[derive(ZeroCopySend, Debug, Clone, Copy, Default, PartialEq)]
#[type_name("cordon_bus::Control")]
pub struct Control {
    /// Tick of the frame this control answers.
    pub tick: u64,
    /// Agent id (`0..n_ugv+n_uav`).
    pub id: u32,
    /// Explicit padding, always 0.
    pub _pad: u32,
    /// Control value (UGV: velocity, UAV: acceleration).
    pub value: [f64; 2],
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
/// [`Lifecycle::state`]: the process has all its ports and waits for the first frame.
pub const STATE_READY: u32 = 1;
/// [`Lifecycle::state`]: the process is leaving.
pub const STATE_EXITING: u32 = 2;

/// Announcement of a process (ready / exiting).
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
    /// [`STATE_READY`] or [`STATE_EXITING`].
    pub state: u32,
    /// Agents: the iceoryx2 id (u128, low word first) of the one control publisher
    /// allowed to speak for this id; the world rejects controls from any other.
    pub control_publisher: [u64; 2],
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_padded_explicitly() {
        assert_eq!(core::mem::size_of::<VehicleState>(), 40);
        assert_eq!(core::mem::size_of::<FrameHeader>(), 40);
        assert_eq!(core::mem::size_of::<Globals>(), 64);
        assert_eq!(core::mem::size_of::<Control>(), 32);
        assert_eq!(core::mem::size_of::<GoalsHeader>(), 8);
        assert_eq!(core::mem::size_of::<Lifecycle>(), 32);
        assert_eq!(core::mem::size_of::<AuctionMsg>(), 48);
        assert_eq!(join_id(split_id(u128::MAX - 7)), u128::MAX - 7);
    }

    #[test]
    fn flags() {
        let v = VehicleState { flags: FLAG_ALIVE, ..Default::default() };
        assert!(v.is_alive());
        assert!(!v.is_active());
    }
}
