//! Reading the coordinator's goal sets (agents and the world): only from the registered
//! goals publisher, checked against the run's shape, newest generation kept.

use std::time::{Duration, Instant};

use cordon_core::frame::Goals;

use crate::dropped::{Dropped, Why};
use crate::error::BusError;
use crate::names::Topic;
use crate::services::GoalsSubscriber;
use crate::wire::{goals_from_wire, Shape};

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

    /// With the publisher not known yet (`from` None) samples wait in the subscriber.
    pub(crate) fn drain(&mut self, from: Option<u128>, shape: &Shape, dropped: &mut Dropped) -> Result<(), BusError> {
        let Some(registered) = from else { return Ok(()) };
        while let Some(s) = self.sub.receive().map_err(|e| BusError::iox("receive goals", e))? {
            let g = match goals_from_wire(s.user_header(), s.payload(), shape) {
                Ok(g) => g,
                Err(e) => {
                    dropped.note(Topic::Goals, Why::Malformed, &e);
                    continue;
                }
            };
            let p = s.header().publisher_id().value();
            if p != registered {
                dropped.note(Topic::Goals, Why::Unregistered, &format_args!("publisher {p:#x}"));
                continue;
            }
            if self.goals.as_ref().is_none_or(|have| g.generation >= have.generation) {
                self.goals = Some(g);
            }
        }
        Ok(())
    }

    /// The newest goal set received so far.
    pub(crate) fn latest(&self) -> Option<&Goals> {
        self.goals.as_ref()
    }

    /// Polls every millisecond (meant for start-up and rare reassignments) until a goal
    /// set of generation >= `min_generation` arrived; `poll` drains (it also does the
    /// caller's housekeeping).
    pub(crate) fn wait(
        &mut self,
        min_generation: u32,
        deadline: Instant,
        mut poll: impl FnMut(&mut Self) -> Result<(), BusError>,
    ) -> Result<&Goals, BusError> {
        let start = Instant::now();
        loop {
            poll(self)?;
            if self.goals.as_ref().is_some_and(|g| g.generation >= min_generation) {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(BusError::Timeout { what: "goals", waited: now - start });
            }
            std::thread::sleep(Duration::from_millis(1).min(deadline - now));
        }
        self.goals.as_ref().ok_or(BusError::Timeout { what: "goals", waited: start.elapsed() })
    }
}
