//! The Zenoh session of a gateway: one endpoint (tcp/ or tls/), no scouting, the TLS
//! files and credentials of its flags, and the run's keys.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use cordon_bus::relay::ListenSecurity;

use zenoh::{Config, Session, Wait};

/// How a gateway reaches its peer.
#[derive(Debug, Clone)]
pub enum Endpoint {
    /// The first host: listen on this endpoint only (`tcp/IP:PORT` or `tls/IP:PORT`).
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

/// What secures the session (docs/hosts.md "Security"); every file checked before.
#[derive(Debug, Clone, Default)]
pub struct Security {
    /// The first host: its certificate and key (tls/), its user dictionary.
    pub listen: ListenSecurity,
    /// Another host: the authority's certificate (tls/).
    pub tls_ca: Option<PathBuf>,
    /// Another host: user and password.
    pub credentials: Option<(String, String)>,
}

/// A JSON string (Zenoh's config takes JSON5 values).
fn json(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

fn path_json(p: &std::path::Path) -> String {
    json(&p.to_string_lossy())
}

/// The Zenoh configuration: peer mode, exactly one listener (first host) or one
/// connection (other host), multicast and gossip scouting off, and the TLS files and
/// credentials of `sec`.
pub fn config(ep: &Endpoint, sec: &Security) -> Result<Config, String> {
    let mut c = Config::default();
    let q = |s: &str| format!("[{}]", json(s));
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
    let tls = "transport/link/tls";
    if let Some(p) = &sec.listen.tls_cert {
        set(&mut c, &format!("{tls}/listen_certificate"), &path_json(p))?;
    }
    if let Some(p) = &sec.listen.tls_key {
        set(&mut c, &format!("{tls}/listen_private_key"), &path_json(p))?;
    }
    if let Some(p) = &sec.tls_ca {
        set(&mut c, &format!("{tls}/root_ca_certificate"), &path_json(p))?;
    }
    if let Some(p) = &sec.listen.auth_file {
        set(&mut c, "transport/auth/usrpwd/dictionary_file", &path_json(p))?;
    }
    if let Some((user, password)) = &sec.credentials {
        set(&mut c, "transport/auth/usrpwd/user", &json(user))?;
        set(&mut c, "transport/auth/usrpwd/password", &json(password))?;
    }
    Ok(c)
}

/// Opens the session.
pub fn open(ep: &Endpoint, sec: &Security) -> Result<Session, String> {
    zenoh::open(config(ep, sec)?).wait().map_err(|e| format!("zenoh session on {}: {e}", ep.as_str()))
}

/// Why a connection to `ep` cannot be made now: one attempt, without retries, whose
/// error Zenoh returns (the background retries of [`open`] only log theirs); given up
/// after `budget` (a TCP connect to a silent address can take minutes).
pub fn diagnose(ep: &Endpoint, sec: &Security, budget: Duration) -> String {
    let Ok(mut c) = config(ep, sec) else { return "no diagnosis (bad configuration)".into() };
    let one_try =
        c.insert_json5("connect/timeout_ms", "0").and_then(|()| c.insert_json5("connect/exit_on_failure", "true"));
    if one_try.is_err() {
        return "no diagnosis (bad configuration)".into();
    }
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let why = match zenoh::open(c).wait() {
            Ok(s) => {
                let _ = s.close().wait();
                "a session opened only now".to_string()
            }
            Err(e) => tidy(&e.to_string()),
        };
        let _ = tx.send(why);
    });
    rx.recv_timeout(budget)
        .unwrap_or_else(|_| format!("one more attempt had no answer within {} s", budget.as_secs_f32()))
}

/// A Zenoh error without its link details (` on: ...`) and source locations
/// (` at /path/file.rs:N.`).
fn tidy(e: &str) -> String {
    let e = e.split(" on: ").next().unwrap_or(e);
    let mut out = String::with_capacity(e.len());
    let mut rest = e;
    while let Some(i) = rest.find(" at /") {
        out.push_str(&rest[..i]);
        let tail = &rest[i + 5..];
        // skip to the end of `path.rs:LINE` and an optional '.'
        let end = tail.find(".rs:").map(|j| {
            let digits = tail[j + 4..].chars().take_while(char::is_ascii_digit).count();
            j + 4 + digits + usize::from(tail[j + 4 + digits..].starts_with('.'))
        });
        match end {
            Some(end) => rest = &tail[end..],
            None => {
                out.push_str(" at /");
                rest = tail;
            }
        }
    }
    out.push_str(rest);
    out.trim_end_matches(['.', ' ']).to_string()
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
    /// True once the peer (`only`: the one of this Zenoh id; None: any), seen connected
    /// before, has been gone for [`PEER_GRACE`].
    pub fn lost(&mut self, s: &Session, only: Option<&str>) -> bool {
        if self.last_check.elapsed() < Duration::from_millis(100) {
            return false;
        }
        self.last_check = Instant::now();
        let connected = s.info().peers_zid().wait().any(|z| only.is_none_or(|o| z.to_string() == o));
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

#[cfg(test)]
mod tests {
    #[test]
    fn tidy_drops_locations_and_link_details() {
        let e = "Can not create a new TCP link bound to tcp/127.0.0.1:1: [127.0.0.1:1: Connection refused \
                 (os error 111) at /r/zenoh-link-commons-1.10.2/src/tcp.rs:105.] at /r/src/tcp.rs:133. at /r/u.rs:287.";
        assert_eq!(
            super::tidy(e),
            "Can not create a new TCP link bound to tcp/127.0.0.1:1: [127.0.0.1:1: Connection refused (os error 111)]"
        );
        let e = "Received a close message (reason GENERIC) in response to an OpenSyn on: TransportLinkUnicast { .. }";
        assert_eq!(super::tidy(e), "Received a close message (reason GENERIC) in response to an OpenSyn");
    }
}
