//! The hop log of a gateway (`CORDON_HOP_LOG=DIR`, read by `cordon bench hosts`): when
//! each relayed frame, globals and batch of controls passed each point of the relay.
//!
//! One row per sample and point, `point,tag,tick,t_ns`, `t_ns` on `CLOCK_MONOTONIC`:
//! the two gateways' clocks compare only on one machine (scripts/two-hosts.sh makes
//! mount namespaces, not time namespaces). The points, in the order a tick passes them:
//!
//! ```text
//! home_in   the home gateway took the world's frame / the coordinator's globals
//! home_put  ... and handed it to Zenoh
//! away_recv the away gateway got it from Zenoh
//! away_pub  ... and re-published it to its agents (futex page / events woken)
//! away_in   the away gateway took a batch of its agents' controls
//! away_put  ... and handed it to Zenoh
//! home_recv the home gateway got it from Zenoh
//! home_pub  ... and published it to the world (futex page / world.ev counted)
//! ```
//! Off unless the variable is set: a run without it pays one branch per sample.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::codec::tag_and_tick;

/// The environment variable naming the directory of the hop logs.
pub const HOP_LOG_ENV: &str = "CORDON_HOP_LOG";

/// A point of the relay (see the module's table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Point {
    /// The home gateway took the world's frame / the coordinator's globals.
    HomeIn,
    /// ... and handed it to Zenoh.
    HomePut,
    /// The away gateway got it from Zenoh.
    AwayRecv,
    /// ... and re-published it to its agents.
    AwayPub,
    /// The away gateway took a batch of its agents' controls.
    AwayIn,
    /// ... and handed it to Zenoh.
    AwayPut,
    /// The home gateway got it from Zenoh.
    HomeRecv,
    /// ... and published it to the world.
    HomePub,
}

impl Point {
    /// Its name in the log.
    pub fn name(self) -> &'static str {
        match self {
            Point::HomeIn => "home_in",
            Point::HomePut => "home_put",
            Point::AwayRecv => "away_recv",
            Point::AwayPub => "away_pub",
            Point::AwayIn => "away_in",
            Point::AwayPut => "away_put",
            Point::HomeRecv => "home_recv",
            Point::HomePub => "home_pub",
        }
    }
}

/// Nanoseconds on `CLOCK_MONOTONIC` (the same clock in every process of one machine).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec we pass; CLOCK_MONOTONIC always exists.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// One gateway's hop log, shared by its relay threads.
#[derive(Debug)]
pub struct HopLog {
    out: Mutex<BufWriter<File>>,
    path: PathBuf,
}

impl HopLog {
    /// The log `DIR/hops-SIDE.csv` if `CORDON_HOP_LOG=DIR` is set (None otherwise).
    pub fn from_env(side: &str) -> Result<Option<HopLog>, std::io::Error> {
        match std::env::var_os(HOP_LOG_ENV) {
            Some(dir) if !dir.is_empty() => HopLog::create(&Path::new(&dir).join(format!("hops-{side}.csv"))).map(Some),
            _ => Ok(None),
        }
    }

    /// A new log at `path` (its header written).
    pub fn create(path: &Path) -> Result<HopLog, std::io::Error> {
        let mut w = BufWriter::new(File::create(path)?);
        writeln!(w, "point,tag,tick,t_ns")?;
        Ok(HopLog { out: Mutex::new(w), path: path.to_path_buf() })
    }

    /// Where it writes.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Logs `bytes` (relay bytes) passing `point` now; nothing for goals and lifecycle.
    pub fn stamp(&self, point: Point, bytes: &[u8]) {
        self.stamp_key(point, tag_and_tick(bytes));
    }

    /// Logs the sample of `key` ([`tag_and_tick`] of its bytes) passing `point` now.
    pub fn stamp_key(&self, point: Point, key: Option<(u32, u64)>) {
        let t = monotonic_ns();
        if let Some((tag, tick)) = key {
            if let Ok(mut w) = self.out.lock() {
                // a full disk loses hop rows, never the run
                let _ = writeln!(w, "{},{tag},{tick},{t}", point.name());
            }
        }
    }

    /// Writes what is buffered.
    pub fn flush(&self) {
        if let Ok(mut w) = self.out.lock() {
            let _ = w.flush();
        }
    }
}

impl Drop for HopLog {
    fn drop(&mut self) {
        self.flush();
    }
}

/// The key of `bytes` for a later [`stamp_key`], if there is a log (the bytes may be
/// gone by then: handed to Zenoh).
pub fn key_of(log: Option<&HopLog>, bytes: &[u8]) -> Option<(u32, u64)> {
    log.and_then(|_| tag_and_tick(bytes))
}

/// Stamps the sample of `key` at `point` if there is a log.
pub fn stamp_key(log: Option<&HopLog>, point: Point, key: Option<(u32, u64)>) {
    if let Some(l) = log {
        l.stamp_key(point, key);
    }
}

/// Stamps `bytes` at `point` if there is a log.
pub fn stamp(log: Option<&HopLog>, point: Point, bytes: &[u8]) {
    if let Some(l) = log {
        l.stamp(point, bytes);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::relay::codec::encode_controls;
    use crate::wire::Control;

    #[test]
    fn a_batch_is_logged_with_its_highest_tick_and_goals_not_at_all() {
        let dir = std::env::temp_dir().join(format!("cordon-hops-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("hops-away.csv");
        let log = HopLog::create(&path).unwrap();
        let c = |tick| Control { tick, ..Default::default() };
        stamp(Some(&log), Point::AwayIn, &encode_controls(&[c(7), c(9), c(8)]));
        stamp(Some(&log), Point::AwayPut, b"not a sample");
        drop(log);
        let text = std::fs::read_to_string(&path).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.len(), 2, "{text}");
        assert!(rows[1].starts_with(&format!("away_in,{},9,", crate::relay::codec::TAG_CONTROLS)), "{text}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
