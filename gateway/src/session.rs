//! The Zenoh session of a gateway: one TCP endpoint, no scouting, and the run's keys.

use std::time::{Duration, Instant};

use zenoh::{Config, Session, Wait};

/// How a gateway reaches its peer.
#[derive(Debug, Clone)]
pub enum Endpoint {
    /// The first host: listen on this endpoint only (`tcp/IP:PORT`).
    Listen(String),
    /// Another host: connect to this endpoint only.
    Connect(String),
}

impl Endpoint {
    /// The endpoint as given.
    pub fn as_str(&self) -> &str {
        match self {
            Endpoint::Listen(e) | Endpoint::Connect(e) => e,
        }
    }
}

/// Checks `tcp/HOST:PORT` (the only transport this build has).
pub fn check_endpoint(e: &str) -> Result<(), String> {
    let rest = e.strip_prefix("tcp/").ok_or_else(|| format!("{e:?}: expected tcp/HOST:PORT"))?;
    let (host, port) = rest.rsplit_once(':').ok_or_else(|| format!("{e:?}: expected tcp/HOST:PORT"))?;
    if host.is_empty() || port.parse::<u16>().is_err() {
        return Err(format!("{e:?}: expected tcp/HOST:PORT with a port 0..=65535"));
    }
    Ok(())
}

/// The Zenoh configuration: peer mode, exactly one listener (first host) or one
/// connection (other host), multicast and gossip scouting off.
pub fn config(ep: &Endpoint) -> Result<Config, String> {
    let mut c = Config::default();
    let q = |s: &str| format!("[{:?}]", s);
    let (listen, connect) = match ep {
        Endpoint::Listen(e) => (q(e), "[]".to_string()),
        Endpoint::Connect(e) => ("[]".to_string(), q(e)),
    };
    let set = |c: &mut Config, k: &str, v: &str| c.insert_json5(k, v).map_err(|e| format!("zenoh config {k}: {e}"));
    set(&mut c, "mode", "\"peer\"")?;
    set(&mut c, "listen/endpoints", &listen)?;
    set(&mut c, "connect/endpoints", &connect)?;
    // a connection that cannot be made is retried in the background; the gateway
    // itself gives up after its own timeout, naming the endpoint
    set(&mut c, "connect/exit_on_failure", "false")?;
    set(&mut c, "listen/exit_on_failure", "true")?;
    set(&mut c, "scouting/multicast/enabled", "false")?;
    set(&mut c, "scouting/gossip/enabled", "false")?;
    set(&mut c, "timestamping/enabled", "false")?;
    set(&mut c, "adminspace/enabled", "false")?;
    Ok(c)
}

/// Opens the session.
pub fn open(ep: &Endpoint) -> Result<Session, String> {
    zenoh::open(config(ep)?).wait().map_err(|e| format!("zenoh session on {}: {e}", ep.as_str()))
}

/// `cordon/RUN/<what>`: the run id is part of every key.
pub fn key(run: &str, what: &str) -> String {
    format!("cordon/{run}/{what}")
}

/// Watches whether the peer is still connected (polled, at most every 100 ms).
#[derive(Debug)]
pub struct PeerWatch {
    seen: bool,
    last_check: Instant,
    gone_since: Option<Instant>,
}

/// How long a peer may be missing before the gateway gives up.
pub const PEER_GRACE: Duration = Duration::from_secs(1);

impl Default for PeerWatch {
    fn default() -> Self {
        PeerWatch { seen: false, last_check: Instant::now(), gone_since: None }
    }
}

impl PeerWatch {
    /// True once the peer, seen connected before, has been gone for [`PEER_GRACE`].
    pub fn lost(&mut self, s: &Session) -> bool {
        if self.last_check.elapsed() < Duration::from_millis(100) {
            return false;
        }
        self.last_check = Instant::now();
        let connected = s.info().peers_zid().wait().next().is_some();
        if connected {
            self.seen = true;
            self.gone_since = None;
            return false;
        }
        if !self.seen {
            return false;
        }
        let since = *self.gone_since.get_or_insert_with(Instant::now);
        since.elapsed() >= PEER_GRACE
    }
}
