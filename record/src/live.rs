//! The run streamed live to Foxglove (`cordon run --live [ADDR]`): a Foxglove WebSocket
//! server on exactly the address given, serving the channels of run.mcap (`/scene`,
//! `/mission`, `/events`, `crate::mcap_export`) in simulated time as the ticks go.
//!
//! One server, every Foxglove client: the subprotocols `foxglove.sdk.v1` / `v1.1` (the
//! Foxglove SDK's, the app) and `foxglove.websocket.v1` (the same protocol under its
//! earlier name: `@foxglove/ws-protocol`, Lichtblick). The Foxglove server listens on
//! an internal loopback port; the listener on the address given ([`front`]) passes each
//! connection to it, renaming the earlier subprotocol on the way in and out.
//!
//! Rate-limited for the eye, on the wall clock: a scene update and a mission message at
//! most every [`LiveRecorder::MIN_INTERVAL`] (and at every phase change and new goal set),
//! every event as it happens. The wall clock decides only what is sent, never what is
//! simulated: a run's results are the same bits with and without `--live`. Logging never
//! blocks: each client has a bounded queue whose oldest messages are dropped when a
//! client stalls (foxglove's `message_backlog_size`), so a viewer never slows the run.

mod front;

use std::io;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use cordon_core::frame::Goals;
use cordon_core::model::Model;
use cordon_core::switching::Phase;
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, FoxgloveError, WebSocketServer, WebSocketServerHandle};
use tokio::runtime::Runtime;
use tokio::sync::watch;
use tokio::task::JoinHandle;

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

/// Why the live view could not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// Not `HOST:PORT`.
    #[error("{0}")]
    Address(String),
    /// The live view's tokio runtime could not be built.
    #[error("--live: the runtime of the live view: {0}")]
    Runtime(#[source] io::Error),
    /// The address given could not be listened on.
    #[error("--live {addr}: {source}")]
    Bind {
        addr: String,
        #[source]
        source: io::Error,
    },
    /// The channels or the internal Foxglove server could not be made.
    #[error("--live: {what}: {source}")]
    Foxglove {
        what: &'static str,
        #[source]
        source: FoxgloveError,
    },
}

/// Raised when a client subscribes to `/scene`: the next scene update carries the
/// entities that change rarely (columns, guard points, goals), which that client has
/// not seen.
struct SceneSubscribed(Arc<AtomicBool>);

impl ServerListener for SceneSubscribed {
    fn on_subscribe(&self, _client: Client, channel: ChannelView) {
        if channel.topic() == "/scene" {
            self.0.store(true, Ordering::Release);
        }
    }
}

/// The running server: its runtime, the Foxglove server behind, the front listener.
struct Serving {
    runtime: Runtime,
    server: WebSocketServerHandle,
    front: JoinHandle<()>,
    stop: watch::Sender<bool>,
    addr: SocketAddr,
}

/// Streams the ticks to the clients of its WebSocket server (a [`Recorder`]).
pub struct LiveRecorder {
    ch: Channels,
    serving: Option<Serving>,
    scene_subscribed: Arc<AtomicBool>,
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
    pub fn start(addr: &str, model: &Model) -> Result<Self, LiveError> {
        let (host, port) = parse_addr(addr).map_err(LiveError::Address)?;
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .thread_name("cordon-live")
            .enable_all()
            .build()
            .map_err(LiveError::Runtime)?;
        let ctx = Context::new();
        let ch = Channels::new(Arc::clone(&ctx)).map_err(|source| LiveError::Foxglove { what: "channels", source })?;
        let scene_subscribed = Arc::new(AtomicBool::new(false));
        let listener = Arc::new(SceneSubscribed(Arc::clone(&scene_subscribed)));
        let serving = runtime.block_on(async {
            let door = tokio::net::TcpListener::bind((host.as_str(), port))
                .await
                .map_err(|source| LiveError::Bind { addr: addr.to_string(), source })?;
            let at = door.local_addr().map_err(|source| LiveError::Bind { addr: addr.to_string(), source })?;
            let server = WebSocketServer::new()
                .name(format!("cordon {}-s{}", model.scenario.run.name, model.scenario.run.seed))
                .bind("127.0.0.1", 0)
                .context(&ctx)
                .message_backlog_size(Self::BACKLOG)
                .listener(listener)
                .start()
                .await
                .map_err(|source| LiveError::Foxglove { what: "the Foxglove server", source })?;
            let inner = SocketAddr::from(([127, 0, 0, 1], server.port()));
            let (stop, stopped) = watch::channel(false);
            let front = tokio::spawn(front::accept(door, inner, stopped));
            Ok::<_, LiveError>((server, front, stop, at))
        })?;
        let (server, front, stop, addr) = serving;
        Ok(LiveRecorder {
            ch,
            serving: Some(Serving { runtime, server, front, stop, addr }),
            scene_subscribed,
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
        self.serving.as_ref().map_or(0, |s| s.addr.port())
    }

    /// Stops the server: the Foxglove server closes its clients, the front listener
    /// gives their connections a moment to pass that on, then everything ends. A client
    /// that stopped reading can hold the server's shutdown for ever: it is waited for
    /// [`Self::STOP_WAIT`] at most, then left to the end of the process.
    pub fn stop(&mut self) {
        if let Some(s) = self.serving.take() {
            let shutdown = s.server.stop();
            let (done, stopped) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                shutdown.wait_blocking();
                let _ = done.send(());
            });
            let _ = stopped.recv_timeout(Self::STOP_WAIT);
            let _ = s.stop.send(true);
            let _ = s.runtime.block_on(s.front);
            s.runtime.shutdown_timeout(Duration::from_secs(1));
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
        if self.scene_subscribed.swap(false, Ordering::Acquire) {
            self.sent_goals = usize::MAX; // a new viewer: the rare entities again, now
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
