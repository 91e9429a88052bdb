//! The progress line of a long run on stderr, in both modes (the in-process runner and
//! the world process): tick, simulated time, ticks per second and the time left at that
//! rate, redrawn at most four times a second, only when stderr is a terminal. It reads
//! the wall clock for the rate only; simulated time never does.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// How often the line is redrawn.
const EVERY: Duration = Duration::from_millis(250);

/// A progress line (hidden when stderr is not a terminal).
#[derive(Debug)]
pub struct Progress {
    shown: bool,
    what: String,
    max_ticks: u64,
    dt: f64,
    start: Instant,
    last: Instant,
}

impl Progress {
    /// Progress of a run of at most `max_ticks` ticks of `dt` seconds.
    pub fn new(what: &str, max_ticks: u64, dt: f64) -> Self {
        let now = Instant::now();
        Progress {
            shown: std::io::stderr().is_terminal(),
            what: what.to_string(),
            max_ticks,
            dt,
            start: now,
            last: now,
        }
    }

    /// Tick `tick` is done; redraws the line when it is due.
    pub fn tick(&mut self, tick: u64) {
        if !self.shown || self.last.elapsed() < EVERY {
            return;
        }
        self.last = Instant::now();
        let line = self.line(tick + 1, self.start.elapsed());
        let mut err = std::io::stderr().lock();
        let _ = write!(err, "\r{line}\x1b[K");
        let _ = err.flush();
    }

    /// The line for `done` ticks after `elapsed`.
    pub fn line(&self, done: u64, elapsed: Duration) -> String {
        let rate = done as f64 / elapsed.as_secs_f64().max(1e-9);
        let left = self.max_ticks.saturating_sub(done) as f64 / rate.max(1e-9);
        format!(
            "{}: tick {done}/{}  t {:.1} s  {:.0} ticks/s  {} left at most",
            self.what,
            self.max_ticks,
            done as f64 * self.dt,
            rate,
            clock(left)
        )
    }

    /// Clears the line (call once at the end).
    pub fn finish(&mut self) {
        if self.shown {
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\r\x1b[K");
            let _ = err.flush();
            self.shown = false;
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}

/// `1:02:03`, `2:03` or `4.5 s`.
fn clock(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    if s < 60.0 {
        return format!("{s:.1} s");
    }
    let t = s.round() as u64;
    let (h, m, sec) = (t / 3600, t / 60 % 60, t % 60);
    if h > 0 {
        format!("{h}:{m:02}:{sec:02}")
    } else {
        format!("{m}:{sec:02}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_says_tick_time_rate_and_time_left() {
        let p = Progress::new("paper-s1", 24_000, 0.05);
        let l = p.line(6_000, Duration::from_secs(2));
        assert_eq!(l, "paper-s1: tick 6000/24000  t 300.0 s  3000 ticks/s  6.0 s left at most");
        assert!(p.line(10, Duration::from_secs(10)).ends_with("6:39:50 left at most"));
        assert_eq!(clock(3725.0), "1:02:05");
    }
}
