//! Receiving frames (coordinator and agents): the newest valid frame of the registered
//! world, converted to the model's [`Frame`].

use cordon_core::frame::Frame;
use iceoryx2::prelude::ipc;
use iceoryx2::sample::Sample;

use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::names::Topic;
use crate::services::FrameSubscriber;
use crate::wire::{frame_from_wire, FrameHeader, Shape, VehicleState, WireError};

/// What the world sent: a frame, or the stop (the run is over).
#[derive(Debug, Clone, PartialEq)]
pub enum FrameMsg {
    /// frame(t), checked against the run's shape.
    Frame(Frame),
    /// The run is over.
    Stop {
        /// The tick the run stopped at.
        tick: u64,
    },
}

type FrameSample = Sample<ipc::Service, [VehicleState], FrameHeader>;

/// Drains the frame subscriber and keeps only the newest sample of the registered
/// world; everything else is dropped and counted as it arrives.
#[derive(Debug)]
pub(crate) struct FrameReader {
    sub: FrameSubscriber,
    stash: Option<FrameSample>,
}

/// A frame header (and slice) that can be a message of this run at all.
fn check_shape(h: &FrameHeader, len: usize, shape: &Shape) -> Result<(), WireError> {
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

impl FrameReader {
    pub(crate) fn new(sub: FrameSubscriber) -> Self {
        FrameReader { sub, stash: None }
    }

    /// Moves every pending sample of the registered world into the stash, keeping the
    /// newest (the previous stash is released before the next sample is borrowed). With
    /// the roster not known yet (`world` None) samples wait in the subscriber.
    pub(crate) fn drain(&mut self, world: Option<u128>, shape: &Shape, dropped: &mut Dropped) -> Result<(), BusError> {
        let Some(world) = world else { return Ok(()) };
        loop {
            let Some(sample) = self.sub.receive().map_err(|e| BusError::iox("receive frame", e))? else {
                return Ok(());
            };
            let h = *sample.user_header();
            if let Err(e) = check_shape(&h, sample.payload().len(), shape) {
                dropped.note(Topic::Frame, Why::Malformed, &e);
                continue;
            }
            let from = sample.header().publisher_id().value();
            if from != world {
                dropped.note(Topic::Frame, Why::Unregistered, &format_args!("publisher {from:#x}"));
                continue;
            }
            self.stash = None;
            self.stash = Some(sample);
        }
    }

    /// The stashed frame if it is the stop or newer than `after` (older ones are
    /// dropped), converted; a frame that fails the conversion is dropped and counted.
    pub(crate) fn take_newer(&mut self, after: Option<u64>, shape: &Shape, dropped: &mut Dropped) -> Option<FrameMsg> {
        let s = self.stash.take()?;
        let h = *s.user_header();
        if h.is_stop() {
            return Some(FrameMsg::Stop { tick: h.tick });
        }
        if after.is_some_and(|a| h.tick <= a) {
            return None;
        }
        match frame_from_wire(&h, s.payload(), shape) {
            Ok(f) => Some(FrameMsg::Frame(f)),
            Err(e) => {
                dropped.note(Topic::Frame, Why::Malformed, &e);
                None
            }
        }
    }

    /// The newest stashed frame's `(tick, is_stop)` (kept for the next `take_newer`).
    pub(crate) fn peek(&self) -> Option<(u64, bool)> {
        self.stash.as_ref().map(|s| (s.user_header().tick, s.user_header().is_stop()))
    }
}
