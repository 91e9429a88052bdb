//! What a run on the wall clock (`cordon run --clock real`, docs/realtime.md) records
//! beside the lockstep's files: `command_age.csv` (per tick and vehicle, how old the
//! frame was that the applied command was computed from) and summary.json `realtime`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use cordon_core::frame::AgentId;
use serde::{Deserialize, Serialize};

use crate::latency::Histogram;
use crate::output::Latency;
use crate::RecordError;

/// The file's name in the run directory.
pub const COMMAND_AGE_CSV: &str = "command_age.csv";
/// Its header. `frame_tick`: the frame the applied command was computed from (empty:
/// the vehicle has no command yet); `age_ticks` = tick - frame_tick; `age_us`: wall time
/// from that frame's publication to the command's application; `stale`: 1 when
/// `age_ticks` > `--stale-ticks` (the vehicle was stopped instead).
pub const COMMAND_AGE_HEADER: &str = "tick,id,kind,frame_tick,age_ticks,age_us,stale";

/// summary.json `realtime`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RealtimeSummary {
    /// `--speed`: simulated seconds per wall second.
    pub speed: f64,
    /// Wall time of one tick, dt / speed, us.
    pub period_us: f64,
    /// `--stale-ticks`.
    pub stale_after_ticks: u64,
    /// Ticks run on the wall clock (tick 0, the assignment, is waited for in lockstep).
    pub ticks: u64,
    /// Simulated time over wall time of those ticks (the schedule kept: = speed).
    pub achieved_speed: f64,
    /// Age of the applied commands (vehicle-ticks of live vehicles with a command), ticks.
    pub age_ticks: Latency,
    /// The same ages in wall time, us.
    pub age_us: Latency,
    /// Vehicle-ticks whose command was stale (the vehicle stopped).
    pub stale: u64,
    /// Vehicles stale at least once.
    pub stale_vehicles: u64,
    /// Ticks the world integrated more than a tenth of a period after their scheduled
    /// time (it never waits for anyone: only its own work or the machine makes it late).
    pub late_ticks: u64,
    /// The most the world was behind its schedule when it took a tick's commands, us.
    pub worst_lag_us: f64,
}

/// One vehicle's applied command on one tick, as the world saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Age {
    /// The frame the command was computed from (None: no command yet).
    pub frame_tick: Option<u64>,
    /// From that frame's publication to now.
    pub wall: Duration,
    /// Older than the stale limit: the vehicle was stopped.
    pub stale: bool,
}

/// Writes `command_age.csv` as the run goes and keeps the distributions in constant
/// memory.
pub struct AgeLog {
    out: BufWriter<File>,
    path: PathBuf,
    ticks: Histogram,
    wall: Histogram,
    stale: u64,
    ever_stale: Vec<bool>,
    late: u64,
    worst_lag: Duration,
    n_ticks: u64,
}

impl AgeLog {
    /// Creates `command_age.csv` in `dir` for a fleet of `n` vehicles.
    pub fn create(dir: &Path, n: usize) -> Result<Self, RecordError> {
        let path = dir.join(COMMAND_AGE_CSV);
        let mut out = BufWriter::new(File::create(&path).map_err(|e| RecordError::io(&path, e))?);
        writeln!(out, "{COMMAND_AGE_HEADER}").map_err(|e| RecordError::io(&path, e))?;
        Ok(AgeLog {
            out,
            path,
            ticks: Histogram::default(),
            wall: Histogram::default(),
            stale: 0,
            ever_stale: vec![false; n],
            late: 0,
            worst_lag: Duration::ZERO,
            n_ticks: 0,
        })
    }

    /// The world took a tick's commands `lag` behind its schedule of one tick every
    /// `period`.
    pub fn tick_began(&mut self, lag: Duration, period: Duration) {
        self.n_ticks += 1;
        if lag > period / 10 {
            self.late += 1;
        }
        self.worst_lag = self.worst_lag.max(lag);
    }

    /// Vehicle `a` (fleet number `number`) on `tick`.
    pub fn record(&mut self, tick: u64, a: AgentId, number: usize, age: &Age) -> Result<(), RecordError> {
        let e = |e| RecordError::io(&self.path, e);
        let Some(j) = age.frame_tick else {
            return writeln!(self.out, "{tick},{},{},,,,0", a.index, a.kind.name()).map_err(e);
        };
        let age_ticks = tick.saturating_sub(j);
        let us = age.wall.as_micros();
        writeln!(self.out, "{tick},{},{},{j},{age_ticks},{us},{}", a.index, a.kind.name(), u8::from(age.stale))
            .map_err(e)?;
        self.ticks.record(Duration::from_micros(age_ticks));
        self.wall.record(age.wall);
        if age.stale {
            self.stale += 1;
            if let Some(s) = self.ever_stale.get_mut(number) {
                *s = true;
            }
        }
        Ok(())
    }

    /// Flushes the file; the summary of what was recorded, for `speed` and its `period`,
    /// ticks of `dt` simulated seconds over `wall` of wall time.
    pub fn finish(
        mut self,
        speed: f64,
        period: Duration,
        stale_after_ticks: u64,
        dt: f64,
        wall: Duration,
    ) -> Result<RealtimeSummary, RecordError> {
        self.out.flush().map_err(|e| RecordError::io(&self.path, e))?;
        let sim = self.n_ticks as f64 * dt;
        Ok(RealtimeSummary {
            speed,
            period_us: period.as_secs_f64() * 1e6,
            stale_after_ticks,
            ticks: self.n_ticks,
            achieved_speed: if wall.is_zero() { 0.0 } else { sim / wall.as_secs_f64() },
            age_ticks: self.ticks.summary(),
            age_us: self.wall.summary(),
            stale: self.stale,
            stale_vehicles: self.ever_stale.iter().filter(|s| **s).count() as u64,
            late_ticks: self.late,
            worst_lag_us: self.worst_lag.as_secs_f64() * 1e6,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ages_written_and_summarised() {
        let dir = std::env::temp_dir().join(format!("cordon-agelog-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut log = AgeLog::create(&dir, 2).unwrap();
        let p = Duration::from_millis(50);
        log.tick_began(Duration::ZERO, p);
        log.tick_began(Duration::from_millis(20), p);
        let fresh = Age { frame_tick: Some(7), wall: Duration::from_micros(900), stale: false };
        let old = Age { frame_tick: Some(1), wall: Duration::from_micros(350_000), stale: true };
        log.record(7, AgentId::ugv(0), 0, &fresh).unwrap();
        log.record(7, AgentId::uav(0), 1, &old).unwrap();
        log.record(8, AgentId::ugv(0), 0, &Age { frame_tick: Some(8), ..fresh }).unwrap();
        log.record(8, AgentId::uav(0), 1, &Age { frame_tick: None, wall: Duration::ZERO, stale: false }).unwrap();
        let s = log.finish(4.0, Duration::from_micros(12_500), 5, 0.05, Duration::from_millis(25)).unwrap();
        assert_eq!((s.ticks, s.late_ticks, s.stale, s.stale_vehicles), (2, 1, 1, 1));
        assert_eq!(s.age_ticks.max, 6.0);
        assert_eq!(s.age_ticks.p50, 0.0);
        assert!((s.worst_lag_us - 20_000.0).abs() < 1e-6 && (s.achieved_speed - 4.0).abs() < 1e-9);
        let text = std::fs::read_to_string(dir.join(COMMAND_AGE_CSV)).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(
            rows,
            [COMMAND_AGE_HEADER, "7,0,ugv,7,0,900,0", "7,0,uav,1,6,350000,1", "8,0,ugv,8,0,900,0", "8,0,uav,,,,0"]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
