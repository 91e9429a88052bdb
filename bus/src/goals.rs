//! Reading the coordinator's goal sets (agents and the world).

use std::time::{Duration, Instant};

use crate::error::BusError;
use crate::services::GoalsSubscriber;

/// A goal set as published by the coordinator.
#[derive(Debug, Clone, PartialEq)]
pub struct Goals {
    /// Generation number.
    pub generation: u32,
    /// One point per UGV.
    pub points: Vec<[f64; 2]>,
}

/// Keeps the newest goal set received on a goals subscriber.
#[derive(Debug)]
pub(crate) struct GoalsReader {
    sub: GoalsSubscriber,
    goals: Option<Goals>,
}

impl GoalsReader {
    pub(crate) fn new(sub: GoalsSubscriber) -> Self {
        GoalsReader { sub, goals: None }
    }

    fn drain(&mut self) -> Result<(), BusError> {
        while let Some(s) = self.sub.receive().map_err(|e| BusError::iox("receive goals", e))? {
            let h = *s.user_header();
            if self.goals.as_ref().is_none_or(|g| h.generation >= g.generation) {
                let pts = s.payload();
                let n = (h.n as usize).min(pts.len());
                self.goals = Some(Goals { generation: h.generation, points: pts[..n].to_vec() });
            }
        }
        Ok(())
    }

    /// The newest goal set received so far (non-blocking).
    pub(crate) fn latest(&mut self) -> Result<Option<&Goals>, BusError> {
        self.drain()?;
        Ok(self.goals.as_ref())
    }

    /// Polls every millisecond (meant for start-up and rare reassignments) until a goal
    /// set of generation >= `min_generation` arrived; `housekeep` runs between polls.
    pub(crate) fn wait(
        &mut self,
        min_generation: u32,
        deadline: Instant,
        housekeep: impl Fn(),
    ) -> Result<&Goals, BusError> {
        let start = Instant::now();
        loop {
            self.drain()?;
            if self.goals.as_ref().is_some_and(|g| g.generation >= min_generation) {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(BusError::Timeout { what: "goals", waited: now - start });
            }
            housekeep();
            std::thread::sleep(Duration::from_millis(1).min(deadline - now));
        }
        self.goals.as_ref().ok_or(BusError::Timeout { what: "goals", waited: start.elapsed() })
    }
}
