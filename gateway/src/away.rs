//! `cordon-gateway join`: another host's gateway. Asks the first host for the run,
//! writes its scenario here, re-publishes the first host's samples in this host's
//! iceoryx2 domain and relays the local agents' controls and lifecycle back
//! (`cordon_bus::relay::away`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use cordon_bus::process::stop_requested;
use cordon_bus::relay::hops::{key_of, stamp, stamp_key, HopLog, Point};
use cordon_bus::relay::{fingerprint, AgentSet, AwayReader, AwayWriter, Relayed};
use cordon_bus::wire::STATE_EXITING;
use cordon_bus::BusSpec;
use zenoh::bytes::ZBytes;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::{Session, Wait};

use crate::hello::{Hello, Request};
use crate::session::{key, Endpoint, PeerWatch, Security};
use crate::token::{Foreign, Token};

const SLICE: Duration = Duration::from_millis(20);
/// After the stop frame: how long the local agents may take to leave.
const LINGER: Duration = Duration::from_secs(3);

/// Why joining failed.
#[derive(Debug)]
pub enum JoinError {
    /// Bad input or a refused handshake (exit 2).
    Input(String),
    /// Anything else (exit 1).
    Run(String),
}

/// What `join` was given.
pub struct Join {
    pub endpoint: Endpoint,
    pub security: Security,
    pub agents: String,
    pub timeout: Duration,
}

/// Asks for the run until `timeout`; the error names the endpoint.
fn handshake(session: &Session, j: &Join) -> Result<Hello, JoinError> {
    // the diagnosis of a failure comes out of the timeout too
    let deadline = Instant::now() + j.timeout - diagnosis_budget(j.timeout);
    let (fp, zid) = (fingerprint(), session.zid().to_string());
    let req = Request { fingerprint: &fp, agents: &j.agents, zid: &zid }.encode();
    let ep = j.endpoint.as_str();
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(JoinError::Run(unreachable(session, j)));
        }
        let replies = session
            .get("cordon/*/hello")
            .payload(req.clone())
            .timeout(left.min(Duration::from_millis(500)))
            .wait()
            .map_err(|e| JoinError::Run(format!("zenoh: hello: {e}")))?;
        if let Ok(r) = replies.recv() {
            match r.result() {
                Ok(s) => {
                    let text = String::from_utf8_lossy(&s.payload().to_bytes()).into_owned();
                    return Hello::parse(&text).map_err(|e| JoinError::Run(format!("gateway: from {ep}: {e}")));
                }
                Err(e) => {
                    let why = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
                    return Err(JoinError::Input(format!("gateway: the first host at {ep} refused: {why}")));
                }
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// How long the diagnosis of an unreachable first host may take: a quarter of the
/// timeout, at most 0.5 s.
fn diagnosis_budget(timeout: Duration) -> Duration {
    (timeout / 4).min(Duration::from_millis(500))
}

/// Why the first host did not answer within the timeout, as far as one more attempt
/// tells (Zenoh's background retries only log theirs).
fn unreachable(session: &Session, j: &Join) -> String {
    let ep = j.endpoint.as_str();
    let secs = j.timeout.as_secs_f32();
    let peer = session.info().peers_zid().wait().next().is_some();
    let why = crate::session::diagnose(&j.endpoint, &j.security, diagnosis_budget(j.timeout));
    let told = if why.contains("close message") {
        "the first host refused the session: authentication failed (check --user and --password-file against \
         its --auth-file)"
    } else if why.contains("Connection refused") {
        "nothing answers there"
    } else if why.contains("early eof") {
        "the first host closed the connection at once (does it listen on tls/? then join tls/ with --tls-ca)"
    } else if why.contains("certificate") || why.contains("TLS") {
        "the TLS handshake failed (check --tls-ca, the name in the first host's certificate, tls/ on both sides)"
    } else if peer {
        "a Zenoh session opened but nobody answered the handshake"
    } else {
        "nothing answers there"
    };
    format!("gateway: cannot reach the first host at {ep} within {secs} s: {told} (zenoh: {why})")
}

/// Joins the run at `j.endpoint`; prints `joined RUN STRATEGY SCENARIO_FILE` on stdout
/// once this host's side is up (the launcher starts the agents then), and runs until
/// the stop frame and the agents' exit.
pub fn run(j: Join) -> Result<(), JoinError> {
    let session = crate::session::open(&j.endpoint, &j.security).map_err(JoinError::Run)?;
    let hello = handshake(&session, &j)?;
    let file = std::env::temp_dir().join(format!("cordon-join-{}.toml", hello.run_id));
    let r = serve(&session, &j, &hello, &file);
    let _ = std::fs::remove_file(&file);
    let _ = session.close().wait();
    r
}

fn serve(session: &Session, j: &Join, hello: &Hello, file: &PathBuf) -> Result<(), JoinError> {
    std::fs::write(file, &hello.scenario)
        .map_err(|e| JoinError::Run(format!("gateway: cannot write {}: {e}", file.display())))?;
    let model = cordon_bus::args::load_model(file, &[]).map_err(|e| JoinError::Run(format!("gateway: {e}")))?;
    let strategy = hello.strategy.parse().map_err(|e| JoinError::Run(format!("gateway: strategy: {e}")))?;
    let spec = BusSpec::for_model(&hello.run_id, &model, strategy).map_err(|e| JoinError::Run(format!("{e}")))?;
    let local = AgentSet::parse(&hello.agents, &spec.shape.fleet).map_err(JoinError::Run)?;
    let token = Arc::new(Token::parse(&hello.token).map_err(|e| JoinError::Run(format!("gateway: hello: {e}")))?);
    let foreign = Arc::new(Foreign::default());
    let hops = Arc::new(HopLog::from_env("away").map_err(|e| JoinError::Run(format!("gateway: hop log: {e}")))?);
    let r = relay(session, j.endpoint.as_str(), hello, file, (&spec, &local), (&token, &foreign, &hops));
    let n = foreign.count();
    if n > 0 {
        eprintln!("gateway: dropped {n} samples from Zenoh peers other than the first host's gateway");
    }
    r
}

/// The two relay threads, until the stop frame and the agents' exit.
fn relay(
    session: &Session,
    ep: &str,
    hello: &Hello,
    file: &Path,
    (spec, local): (&BusSpec, &AgentSet),
    (token, foreign, hops): (&Arc<Token>, &Arc<Foreign>, &Arc<Option<HopLog>>),
) -> Result<(), JoinError> {
    let stop = Arc::new(AtomicBool::new(false));
    let finished = Arc::new(AtomicBool::new(false));
    let (ready_tx, ready_rx) = mpsc::channel::<Result<(), String>>();
    let ep = ep.to_string();
    let t_down = {
        let (token, foreign, hops) = (token.clone(), foreign.clone(), hops.clone());
        let (spec, local, session, stop, finished, tx, ep) = (
            spec.clone(),
            local.clone(),
            session.clone(),
            stop.clone(),
            finished.clone(),
            ready_tx.clone(),
            ep.clone(),
        );
        std::thread::spawn(move || {
            let r = down(&spec, &local, &session, &stop, &finished, &tx, &ep, (&token, &foreign, (*hops).as_ref()));
            stop.store(true, Ordering::Release);
            finished.store(true, Ordering::Release);
            r
        })
    };
    let t_up = {
        let (spec, local, session, stop, finished, tx) =
            (spec.clone(), local.clone(), session.clone(), stop.clone(), finished.clone(), ready_tx);
        let (token, hops) = (token.clone(), hops.clone());
        std::thread::spawn(move || {
            let r = up(&spec, &local, &session, &stop, &finished, &tx, (&token, (*hops).as_ref()));
            finished.store(true, Ordering::Release);
            r
        })
    };
    let mut ready = 0;
    while ready < 2 {
        match ready_rx.recv_timeout(Duration::from_secs(30)) {
            Ok(Ok(())) => ready += 1,
            Ok(Err(e)) => return Err(JoinError::Run(e)),
            Err(_) => break,
        }
    }
    println!("joined {} {} {}", hello.run_id, hello.strategy, file.display());
    let results = [t_down.join(), t_up.join()];
    for r in results {
        match r {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(JoinError::Run(e)),
            Err(_) => return Err(JoinError::Run("gateway: a relay thread panicked".into())),
        }
    }
    if !stop.load(Ordering::Acquire) {
        return Err(JoinError::Run("gateway: ended before the run's stop frame".into()));
    }
    Ok(())
}

/// A relay thread's start: its Zenoh end (`what`: "subscriber" or "publisher") and its
/// iceoryx2 end, both or the first error, told to the thread waiting on `ready` too.
fn started<Z, L>(
    ready: &mpsc::Sender<Result<(), String>>,
    what: &str,
    zenoh: zenoh::Result<Z>,
    local: Result<L, String>,
) -> Result<(Z, L), String> {
    let both = match (zenoh, local) {
        (Ok(z), Ok(l)) => Ok((z, l)),
        (Err(e), _) => Err(format!("zenoh: declare {what}: {e}")),
        (_, Err(e)) => Err(e),
    };
    let _ = ready.send(both.as_ref().map(|_| ()).map_err(String::clone));
    both
}

/// The first host's samples (only those with the run's token), re-published here.
#[allow(clippy::too_many_arguments)]
fn down(
    spec: &BusSpec,
    local: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    finished: &AtomicBool,
    ready: &mpsc::Sender<Result<(), String>>,
    ep: &str,
    (token, foreign, hops): (&Token, &Foreign, Option<&HopLog>),
) -> Result<(), String> {
    let down_key = key(spec.run.as_str(), "down");
    let sub = session.declare_subscriber(&down_key).wait();
    let writer = AwayWriter::new(spec, local).map_err(|e| match e.to_string() {
        m if m.contains("roster") => format!(
            "gateway: this host already holds the run's roster ({m}): is the first host's world on this machine? \
             `cordon join` needs a host of its own (on one machine: scripts/two-hosts.sh)"
        ),
        m => format!("gateway: {m}"),
    });
    let (sub, mut writer) = started(ready, "subscriber", sub, writer)?;
    let mut peer = PeerWatch::default();
    loop {
        match sub.recv_timeout(SLICE) {
            Ok(Some(s)) if !token.admits(&s) => foreign.note(&down_key),
            Ok(Some(s)) => {
                let bytes = s.payload().to_bytes();
                stamp(hops, Point::AwayRecv, &bytes);
                let relayed = writer.publish(&bytes).map_err(|e| format!("gateway: {e}"))?;
                stamp(hops, Point::AwayPub, &bytes);
                if let Relayed::Frame { stop: true, .. } = relayed {
                    stop.store(true, Ordering::Release);
                    // keep the publishers until the agents have read the stop
                    while !finished.load(Ordering::Acquire) {
                        writer.housekeep();
                        std::thread::sleep(Duration::from_millis(10));
                    }
                    return Ok(());
                }
            }
            Ok(None) => writer.housekeep(),
            Err(e) => return Err(format!("zenoh: receive: {e}")),
        }
        if finished.load(Ordering::Acquire) || stop_requested() {
            return Err("gateway: stopped before the run's stop frame".into());
        }
        if peer.lost(session, None) {
            return Err(format!("gateway: lost the first host at {ep}"));
        }
    }
}

/// The local agents' answers, relayed there with the run's token attached.
fn up(
    spec: &BusSpec,
    local: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    finished: &AtomicBool,
    ready: &mpsc::Sender<Result<(), String>>,
    (token, hops): (&Token, Option<&HopLog>),
) -> Result<(), String> {
    let attachment = ZBytes::from(token.bytes().to_vec());
    let publisher = session
        .declare_publisher(key(spec.run.as_str(), "up"))
        .congestion_control(CongestionControl::Block)
        .priority(Priority::RealTime)
        .express(true)
        .wait();
    let reader = AwayReader::new(spec, local).map_err(|e| format!("gateway: {e}"));
    let (publisher, mut reader) = started(ready, "publisher", publisher, reader)?;
    let mut out = Vec::new();
    let mut stopped_at: Option<Instant> = None;
    loop {
        out.clear();
        reader.poll(SLICE, &mut out).map_err(|e| format!("gateway: {e}"))?;
        for b in &out {
            stamp(hops, Point::AwayIn, b);
        }
        for b in out.drain(..) {
            let k = key_of(hops, &b);
            publisher.put(b).attachment(attachment.clone()).wait().map_err(|e| format!("zenoh: put: {e}"))?;
            stamp_key(hops, Point::AwayPut, k);
        }
        if finished.load(Ordering::Acquire) {
            return Ok(());
        }
        if stop.load(Ordering::Acquire) {
            let t = *stopped_at.get_or_insert_with(Instant::now);
            let all_left = reader.states().all(|(_, s)| s.is_none_or(|s| s == STATE_EXITING));
            if all_left || t.elapsed() >= LINGER {
                return Ok(());
            }
        }
    }
}
