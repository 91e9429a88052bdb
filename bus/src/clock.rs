//! Which clock drives a multi-process run: the lockstep (the default: every tick waits
//! for every answer, so latency costs only wall time) or the wall clock (`--clock real`:
//! the world integrates one tick every `dt / speed` seconds and never waits; docs/realtime.md).

use std::time::Duration;

/// Largest `--speed`: a period below ~1 us is no schedule at all.
pub const MAX_SPEED: f64 = 1e5;
/// Largest `--stale-ticks`: the world keeps the publish time of this many frames.
pub const MAX_STALE_TICKS: u64 = 1000;

/// The clock of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clock {
    /// Every tick waits for every control (and the globals): bit-identical to one process.
    Lockstep,
    /// One tick every `dt / speed` s of wall time; each vehicle gets the newest command
    /// it sent, a command computed from a frame more than `stale_ticks` old stops it.
    Real {
        /// Simulated seconds per wall second.
        speed: f64,
        /// A command from a frame more than this many ticks old is stale.
        stale_ticks: u64,
    },
}

impl Clock {
    /// The wall time of one tick of `dt` simulated seconds (real clock), None in lockstep.
    pub fn period(&self, dt: f64) -> Option<Duration> {
        match self {
            Clock::Lockstep => None,
            Clock::Real { speed, .. } => Some(Duration::from_secs_f64(dt / speed)),
        }
    }
}

/// `--clock`, `--speed`, `--stale-ticks` (`cordon run`, `cordon-world`).
#[derive(Debug, Clone, clap::Args)]
pub struct ClockArgs {
    /// lockstep (every tick waits for every answer: the default, bit-identical to one
    /// process) or real (the world runs on the wall clock and never waits; docs/realtime.md).
    #[arg(long, default_value = "lockstep", value_name = "lockstep|real")]
    pub clock: String,
    /// With --clock real: simulated seconds per wall second (one tick every dt / SPEED s).
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub speed: f64,
    /// With --clock real: a command computed from a frame more than this many ticks old is
    /// stale: counted, and the vehicle stops.
    #[arg(long, default_value_t = 5, value_name = "TICKS")]
    pub stale_ticks: u64,
}

impl ClockArgs {
    /// The clock, or which flag is wrong and what it allows (exit code 2).
    pub fn clock(&self) -> Result<Clock, String> {
        let real = match self.clock.as_str() {
            "lockstep" => false,
            "real" => true,
            c => return Err(format!("--clock {c:?}: allowed lockstep or real")),
        };
        if !(self.speed > 0.0 && self.speed <= MAX_SPEED) {
            return Err(format!("--speed {}: allowed (0, {MAX_SPEED}]", self.speed));
        }
        if !(1..=MAX_STALE_TICKS).contains(&self.stale_ticks) {
            return Err(format!("--stale-ticks {}: allowed [1, {MAX_STALE_TICKS}]", self.stale_ticks));
        }
        if !real {
            if self.speed != 1.0 || self.stale_ticks != 5 {
                return Err("--speed and --stale-ticks: only with --clock real".into());
            }
            return Ok(Clock::Lockstep);
        }
        Ok(Clock::Real { speed: self.speed, stale_ticks: self.stale_ticks })
    }

    /// The same flags, to pass on to a `cordon-world` child (nothing in lockstep).
    pub fn to_args(&self) -> Vec<String> {
        if self.clock == "lockstep" {
            return Vec::new();
        }
        vec![
            "--clock".into(),
            self.clock.clone(),
            "--speed".into(),
            self.speed.to_string(),
            "--stale-ticks".into(),
            self.stale_ticks.to_string(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(clock: &str, speed: f64, stale_ticks: u64) -> ClockArgs {
        ClockArgs { clock: clock.into(), speed, stale_ticks }
    }

    #[test]
    fn flags_checked() {
        assert_eq!(args("lockstep", 1.0, 5).clock(), Ok(Clock::Lockstep));
        assert_eq!(args("real", 16.0, 3).clock(), Ok(Clock::Real { speed: 16.0, stale_ticks: 3 }));
        for bad in [args("wall", 1.0, 5), args("real", 0.0, 5), args("real", f64::NAN, 5), args("real", 1.0, 0)] {
            assert!(bad.clock().is_err(), "{bad:?}");
        }
        assert!(args("lockstep", 4.0, 5).clock().is_err(), "--speed without --clock real");
        let period = Clock::Real { speed: 4.0, stale_ticks: 5 }.period(0.05);
        assert_eq!(period, Some(Duration::from_micros(12_500)));
        assert_eq!(args("real", 2.5, 7).to_args().join(" "), "--clock real --speed 2.5 --stale-ticks 7");
        assert!(args("lockstep", 1.0, 5).to_args().is_empty());
    }
}
