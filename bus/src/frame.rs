//! Receiving frames: the zero-copy [`FrameView`] and the newest-frame reader shared
//! by the coordinator and the agents.

use iceoryx2::prelude::ipc;
use iceoryx2::sample::Sample;

use crate::error::BusError;
use crate::services::FrameSubscriber;
use crate::wire::{FrameHeader, VehicleState};

/// A received frame, read in place in shared memory (no copy).
///
/// Hold at most one `FrameView` at a time (drop it before the second next
/// `wait_frame`): a receiver may borrow only two frame samples (one held by you,
/// one in transit); exceeding that makes `wait_frame` fail with an error.
#[derive(Debug)]
pub struct FrameView {
    sample: Sample<ipc::Service, [VehicleState], FrameHeader>,
}

impl FrameView {
    /// The frame header.
    pub fn header(&self) -> &FrameHeader {
        self.sample.user_header()
    }

    /// Every vehicle, ids `0..n_ugv+n_uav` (empty in the stop frame).
    pub fn vehicles(&self) -> &[VehicleState] {
        self.sample.payload()
    }

    /// `header().tick`.
    pub fn tick(&self) -> u64 {
        self.header().tick
    }

    /// True for the stop frame: the run is over.
    pub fn is_stop(&self) -> bool {
        self.header().is_stop()
    }
}

/// Drains the frame subscriber and keeps only the newest frame.
#[derive(Debug)]
pub(crate) struct FrameReader {
    sub: FrameSubscriber,
    stash: Option<FrameView>,
}

impl FrameReader {
    pub(crate) fn new(sub: FrameSubscriber) -> Self {
        FrameReader { sub, stash: None }
    }

    /// Moves every pending frame into the stash, keeping the newest. The previous
    /// stash is released *before* the next sample is borrowed, so at most one
    /// sample is borrowed here besides the caller's view.
    pub(crate) fn drain(&mut self) -> Result<(), BusError> {
        loop {
            let pending = self.sub.has_samples().map_err(|e| BusError::iox("frame subscriber has_samples", e))?;
            if !pending {
                return Ok(());
            }
            self.stash = None;
            match self.sub.receive().map_err(|e| BusError::iox("receive frame", e))? {
                Some(sample) => self.stash = Some(FrameView { sample }),
                None => return Ok(()),
            }
        }
    }

    /// Drains, then returns the stashed frame if it is the stop frame or newer
    /// than `after` (frames not newer are dropped).
    pub(crate) fn take_newer(&mut self, after: Option<u64>) -> Result<Option<FrameView>, BusError> {
        self.drain()?;
        match &self.stash {
            Some(f) if f.is_stop() || after.is_none_or(|a| f.tick() > a) => Ok(self.stash.take()),
            Some(_) => {
                self.stash = None;
                Ok(None)
            }
            None => Ok(None),
        }
    }

    /// Drains, then reports the newest stashed frame (kept for the next
    /// `take_newer`): `(tick, is_stop)`.
    pub(crate) fn peek(&mut self) -> Result<Option<(u64, bool)>, BusError> {
        self.drain()?;
        Ok(self.stash.as_ref().map(|f| (f.tick(), f.is_stop())))
    }
}
