//! The run streamed live to Foxglove (`cordon run --live [ADDR]`): a Foxglove WebSocket
//! server on exactly the address given, serving the channels of run.mcap (`/scene`,
//! `/mission`, `/events`, `crate::mcap_export`) in simulated time as the ticks go.
//!
//! Rate-limited for the eye, on the wall clock: a scene update and a mission message at
//! most every [`LiveRecorder::MIN_INTERVAL`] (and at every phase change and new goal set),
//! every event as it happens. The wall clock decides only what is sent, never what is
//! simulated: a run's results are the same bits with and without `--live`. Logging never
//! blocks: each client has a bounded queue whose oldest messages are dropped when a
//! client stalls (foxglove's `message_backlog_size`), so a viewer never slows the run.

use std::sync::Arc;
use std::time::{Duration, Instant};

use cordon_core::frame::Goals;
use cordon_core::model::Model;
use cordon_core::switching::Phase;
use foxglove::{Context, WebSocketServer, WebSocketServerHandle};

use crate::detection::Tracker;
use crate::error::RecordError;
use crate::mcap_export::{phase_message, static_entities, tick_entities, Channels, Pending};
use crate::output::{Recorder, TickView};

/// The default address of `--live`.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// `HOST:PORT` (the port may be 0: any free one), or what is wrong with it.
pub fn parse_addr(addr: &str) -> Result<(String, u16), String> {
    let (host, port) = addr.rsplit_once(':').ok_or_else(|| format!("--live {addr:?}: expected HOST:PORT"))?;
    let port = port.parse::<u16>().map_err(|_| format!("--live {addr:?}: the port must be 0..=65535"))?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() {
        return Err(format!("--live {addr:?}: no host (e.g. 127.0.0.1:8765)"));
    }
    Ok((host.to_string(), port))
}

/// Streams the ticks to the clients of its WebSocket server (a [`Recorder`]).
pub struct LiveRecorder {
    ch: Channels,
    server: Option<WebSocketServerHandle>,
    model: Model,
    goals: Goals,
    goal_sets: usize,
    sent_goals: usize,
    last_phase: Option<Phase>,
    last_sent: Option<Instant>,
    tracker: Tracker,
    detected: bool,
}

impl LiveRecorder {
    /// At most this often a scene update and a mission message (20 per wall second).
    pub const MIN_INTERVAL: Duration = Duration::from_millis(50);
    /// Messages queued per client before the oldest are dropped (a stalled client).
    const BACKLOG: usize = 256;
    /// The longest wait for the server's shutdown at the end of a run.
    const STOP_WAIT: Duration = Duration::from_secs(2);

    /// Starts the server on `addr` (`HOST:PORT`) for a run of `model`.
    pub fn start(addr: &str, model: &Model) -> Result<Self, RecordError> {
        let (host, port) = parse_addr(addr).map_err(|why| RecordError::Encode { what: "--live".into(), why })?;
        let ctx = Context::new();
        let ch = Channels::new(Arc::clone(&ctx))
            .map_err(|e| RecordError::Encode { what: "live channels".into(), why: e.to_string() })?;
        let server = WebSocketServer::new()
            .name(format!("cordon {}-s{}", model.scenario.run.name, model.scenario.run.seed))
            .bind(host, port)
            .context(&ctx)
            .message_backlog_size(Self::BACKLOG)
            .start_blocking()
            .map_err(|e| RecordError::Encode { what: format!("--live {addr}"), why: e.to_string() })?;
        Ok(LiveRecorder {
            ch,
            server: Some(server),
            model: model.clone(),
            goals: Goals { generation: 0, points: Vec::new() },
            goal_sets: 0,
            sent_goals: usize::MAX,
            last_phase: None,
            last_sent: None,
            tracker: Tracker::new(model),
            detected: false,
        })
    }

    /// The port the server listens on (the one given, or the one chosen for port 0).
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, WebSocketServerHandle::port)
    }

    /// Stops the server (the clients are disconnected). A client that stopped reading can
    /// hold the server's shutdown for ever: it is waited for [`Self::STOP_WAIT`] at most, then
    /// left to the end of the process.
    pub fn stop(&mut self) {
        if let Some(s) = self.server.take() {
            let shutdown = s.stop();
            let (done, stopped) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                shutdown.wait_blocking();
                let _ = done.send(());
            });
            let _ = stopped.recv_timeout(Self::STOP_WAIT);
        }
    }
}

impl Drop for LiveRecorder {
    fn drop(&mut self) {
        self.stop();
    }
}

impl Recorder for LiveRecorder {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        if self.goals != *v.goals {
            self.goals = v.goals.clone();
            self.goal_sets += 1;
        }
        if let Some(d) = self.tracker.push(v.frame, v.globals, v.target).cloned() {
            if !self.detected {
                self.detected = true;
                self.ch.detection(&d);
            }
        }
        let changed = self.last_phase != Some(v.globals.phase);
        if changed {
            if let Some(m) = phase_message(v.globals.phase, &self.model.switching) {
                self.ch.event(v.frame.t, m);
            }
            self.last_phase = Some(v.globals.phase);
        }
        let now = Instant::now();
        let due = self.last_sent.is_none_or(|t| now.duration_since(t) >= Self::MIN_INTERVAL);
        if !(due || changed || self.goal_sets != self.sent_goals) {
            return Ok(());
        }
        self.last_sent = Some(now);
        let k = Pending {
            frame: v.frame.clone(),
            globals: *v.globals,
            min_sep_m: v.min_sep_m,
            target: v.target,
            goals: self.goal_sets,
        };
        self.ch.mission(&k);
        let mut entities = tick_entities(&k, &self.model);
        if self.goal_sets != self.sent_goals {
            entities.extend(static_entities(&self.goals, &k, &self.model));
            self.sent_goals = self.goal_sets;
        }
        self.ch.scene(v.frame.t, entities);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses() {
        assert_eq!(parse_addr("127.0.0.1:8765"), Ok(("127.0.0.1".into(), 8765)));
        assert_eq!(parse_addr("[::1]:0"), Ok(("::1".into(), 0)));
        for bad in ["8765", "127.0.0.1:", "127.0.0.1:70000", ":80", "host:x"] {
            assert!(parse_addr(bad).is_err(), "{bad}");
        }
    }
}
