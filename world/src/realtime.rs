//! The world on the wall clock (`--clock real`, docs/realtime.md): one tick every
//! `dt / speed` seconds, never waiting for anyone. Each vehicle gets the newest command
//! it has sent (computed from whichever frame it last read); a vehicle whose newest
//! command comes from a frame more than `--stale-ticks` old is stopped and counted
//! stale; every applied command's age is recorded (`command_age.csv`).
//!
//! ```text
//! tick 0 in lockstep (the assignment may take long) -> the clock starts
//! loop { publish frame(t) -> sleep to the tick's scheduled end (no sleep if the world
//!        is behind: a late tick) -> take the newest control of every agent
//!        and the newest globals -> ages, stale, lost (dead pid, or silent for the
//!        tick deadline) -> the same apply as the lockstep (`Ticking::apply`) }
//! ```

use std::collections::VecDeque;
use std::path::Path;
use std::time::{Duration, Instant};

use cordon_bus::clock::{Clock, MAX_STALE_TICKS};
use cordon_bus::process::alive;
use cordon_bus::wire::Control;
use cordon_bus::{Deadlines, WorldPort};
use cordon_core::frame::{Frame, Globals};
use cordon_core::index::ugv_index;
use cordon_record::realtime::{Age, AgeLog, RealtimeSummary};
use cordon_record::RecordError;

use crate::node::{Gathered, NodeError, Peers, Ticking};

/// Publication times of the last frames, by tick.
#[derive(Debug, Default)]
struct Published {
    times: VecDeque<(u64, Instant)>,
}

impl Published {
    /// Enough to date any command that is not yet stale.
    const KEEP: usize = MAX_STALE_TICKS as usize + 24;

    fn push(&mut self, tick: u64, at: Instant) {
        self.times.push_back((tick, at));
        if self.times.len() > Self::KEEP {
            self.times.pop_front();
        }
    }

    /// When frame `tick` went out; older than the ones kept: the oldest kept (a lower
    /// bound of the age; such a command is stale anyway). Ticks are pushed in order.
    fn at(&self, tick: u64) -> Option<Instant> {
        let &(first, oldest) = self.times.front()?;
        let &(last, _) = self.times.back()?;
        if tick > last {
            return None;
        }
        if tick < first {
            return Some(oldest);
        }
        self.times.get(usize::try_from(tick - first).ok()?).map(|t| t.1)
    }
}

/// The wall clock's state over the run.
pub(crate) struct RealTime {
    speed: f64,
    period: Duration,
    stale_ticks: u64,
    /// The scheduled start of tick `first` (set on the first tick after tick 0).
    base: Option<(Instant, u64)>,
    newest: Vec<Option<Control>>,
    globals: Option<Globals>,
    /// When each agent's newest control (and the newest globals) last changed.
    heard: Vec<Instant>,
    globals_heard: Instant,
    published: Published,
    ages: AgeLog,
    dt: f64,
}

impl RealTime {
    /// A run at `speed` (simulated seconds per wall second) with ticks of `dt` s, stale
    /// after `stale_ticks`, for `n` agents; `command_age.csv` is created in `dir`.
    pub(crate) fn new(speed: f64, stale_ticks: u64, dt: f64, dir: &Path, n: usize) -> Result<Self, NodeError> {
        let period = Clock::Real { speed, stale_ticks }.period(dt).unwrap_or_default();
        let now = Instant::now();
        Ok(RealTime {
            speed,
            period,
            stale_ticks,
            base: None,
            newest: vec![None; n],
            globals: None,
            heard: vec![now; n],
            globals_heard: now,
            published: Published::default(),
            ages: AgeLog::create(dir, n)?,
            dt,
        })
    }

    /// Tick 0 was gathered in lockstep: its answers are everyone's first commands.
    pub(crate) fn start(&mut self, port: &mut WorldPort, got: &Gathered, published: Instant) {
        port.set_real_time();
        self.newest.clone_from(&got.controls);
        self.globals = got.globals;
        let now = Instant::now();
        self.heard.fill(now);
        self.globals_heard = now;
        self.published.push(0, published);
    }

    /// One tick on the wall clock. Returns whether the mission is over.
    pub(crate) fn tick(
        &mut self,
        port: &mut WorldPort,
        run: &mut Ticking,
        frame: &Frame,
        peers: &Peers,
        d: &Deadlines,
    ) -> Result<bool, NodeError> {
        let k = frame.tick;
        // tick k is integrated at base + (k - first + 1) periods: its frame goes out as
        // soon as tick k - 1 is integrated, its commands are taken at that moment
        let (base, first) = *self.base.get_or_insert((Instant::now(), k));
        let ticks = u32::try_from(k - first + 1).unwrap_or(u32::MAX);
        let scheduled = base + self.period.saturating_mul(ticks);
        port.publish_messages(k, run.world.messages())?;
        port.publish_frame(frame, &ugv_index(run.model, frame))?;
        self.published.push(k, Instant::now());
        let fleet = peers.fleet;
        let expected: Vec<bool> = fleet.iter().map(|a| run.world.alive(a)).collect();
        let before: Vec<Option<u64>> = self.newest.iter().map(|c| c.map(|c| c.tick)).collect();
        let globals_before = self.globals.map(|g| g.tick);
        let rogue = port.collect_newest(k, &expected, scheduled, &mut self.newest, &mut self.globals)?;
        let now = Instant::now();
        self.ages.tick_began(now.saturating_duration_since(scheduled), self.period);
        let n = expected.len();
        let mut got =
            Gathered { controls: vec![None; n], globals: self.globals, lost: Vec::new(), rogue, stale: vec![false; n] };
        for (i, a) in fleet.iter().enumerate() {
            if !expected[i] {
                continue;
            }
            let j = self.newest[i].map(|c| c.tick);
            if j != before[i] {
                self.heard[i] = now;
            } else if !alive(peers.pids[i]) {
                got.lost.push((i, format!("process {} died", peers.pids[i])));
                continue;
            } else if now - self.heard[i] > d.tick {
                got.lost.push((i, format!("no control within {} ms (hung)", d.tick.as_millis())));
                continue;
            }
            let sent = j.and_then(|j| self.published.at(j));
            let wall = sent.map_or(Duration::ZERO, |t| now.saturating_duration_since(t));
            let stale = j.is_none_or(|j| k - j > self.stale_ticks);
            got.stale[i] = stale;
            if !stale {
                got.controls[i] = self.newest[i];
            }
            self.ages.record(k, a, i, &Age { frame_tick: j, wall, stale })?;
        }
        if self.globals.map(|g| g.tick) != globals_before {
            self.globals_heard = now;
        } else if !alive(peers.coordinator) {
            return Err(NodeError::CoordinatorDied { pid: peers.coordinator, tick: k });
        } else if now - self.globals_heard > d.tick {
            return Err(NodeError::NoGlobals { waited: d.tick, tick: k });
        }
        run.apply(port, frame, got, d)
    }

    /// The summary of the run's wall-clock ticks.
    pub(crate) fn finish(self) -> Result<RealtimeSummary, RecordError> {
        let wall = self.base.map_or(Duration::ZERO, |(b, _)| b.elapsed());
        let stale = self.stale_ticks;
        let (speed, period, dt) = (self.speed, self.period, self.dt);
        self.ages.finish(speed, period, stale, dt, wall)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn publication_times_by_tick() {
        let mut p = Published::default();
        assert_eq!(p.at(0), None);
        let t0 = Instant::now();
        for k in 0..(Published::KEEP as u64 + 10) {
            p.push(k, t0 + Duration::from_millis(k));
        }
        let first = 10;
        assert_eq!(p.at(first + 5), Some(t0 + Duration::from_millis(first + 5)));
        assert_eq!(p.at(3), Some(t0 + Duration::from_millis(first)), "older: the oldest kept");
        assert_eq!(p.at(Published::KEEP as u64 + 10), None, "not yet published");
    }
}
