//! `cordon-gateway home`: the first host's gateway. Relays frames, messages, globals
//! and goals to the joined host and publishes the remote agents' controls and
//! lifecycle here (`cordon_bus::relay::home`).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use cordon_bus::process::{alive, stop_requested};
use cordon_bus::relay::hops::{key_of, stamp, stamp_key, HopLog, Point};
use cordon_bus::relay::{fingerprint, AgentSet, HomeReader, HomeWriter, Stream};
use cordon_bus::BusSpec;
use zenoh::bytes::ZBytes;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::{Session, Wait};

use crate::hello::{parse_request, Hello, Request};
use crate::session::{key, Endpoint, PeerWatch, Security};
use crate::token::{Foreign, Token};

/// One wait of a relay loop (s): how often it looks at the stop flags.
const SLICE: Duration = Duration::from_millis(20);

/// What the home gateway needs.
pub struct Home {
    pub spec: BusSpec,
    pub remote: AgentSet,
    pub scenario: String,
    pub endpoint: Endpoint,
    pub security: Security,
    pub world_pid: Option<u32>,
    /// Where to write the count of foreign samples at exit (`cordon_bus::relay::foreign`).
    pub report: Option<PathBuf>,
}

/// What the relay threads share: the token, who joined, what was dropped.
struct Shared {
    token: Token,
    /// The Zenoh id of the joined gateway, once its handshake was accepted.
    joined: OnceLock<String>,
    foreign: Foreign,
    /// `CORDON_HOP_LOG`: when each sample passed this gateway (`cordon bench hosts`).
    hops: Option<HopLog>,
}

/// Runs until the world's stop frame went out (Ok) or something failed (the message).
pub fn run(h: Home) -> Result<(), String> {
    let hops = HopLog::from_env("home").map_err(|e| format!("gateway: hop log: {e}"))?;
    let shared = Arc::new(Shared { token: Token::draw()?, joined: OnceLock::new(), foreign: Foreign::default(), hops });
    let session = crate::session::open(&h.endpoint, &h.security)?;
    let r = relay(&h, &session, &shared);
    let n = shared.foreign.count();
    if n > 0 {
        eprintln!("gateway: dropped {n} samples from Zenoh peers other than the joined gateway");
    }
    if let Some(p) = &h.report {
        cordon_bus::relay::foreign::write(p, n).map_err(|e| format!("gateway: {e}"))?;
    }
    r
}

fn relay(h: &Home, session: &Session, shared: &Arc<Shared>) -> Result<(), String> {
    let run = h.spec.run.as_str().to_string();
    let hello = Hello {
        run_id: run.clone(),
        strategy: h.spec.strategy.as_str().into(),
        agents: h.remote.to_string(),
        token: shared.token.hex(),
        scenario: h.scenario.clone(),
    };
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<()>();
    let stop = Arc::new(AtomicBool::new(false));
    let failed = Arc::new(AtomicBool::new(false));
    let mut threads = Vec::new();
    for stream in [Stream::Frames, Stream::Globals] {
        let (spec, remote, session, stop, failed) =
            (h.spec.clone(), h.remote.clone(), session.clone(), stop.clone(), failed.clone());
        let (world_pid, ready, shared) = (h.world_pid, ready_tx.clone(), shared.clone());
        threads.push(std::thread::spawn(move || {
            let r = down(&spec, stream, &remote, &session, &stop, world_pid, &ready, &shared);
            if r.is_err() {
                failed.store(true, Ordering::Release);
            }
            stop.store(true, Ordering::Release);
            r
        }));
    }
    {
        let (spec, remote, session, stop, failed) =
            (h.spec.clone(), h.remote.clone(), session.clone(), stop.clone(), failed.clone());
        let (ep, ready, shared) = (h.endpoint.as_str().to_string(), ready_tx, shared.clone());
        threads.push(std::thread::spawn(move || {
            let r = up(&spec, &remote, &session, &stop, &ep, &ready, &shared);
            if r.is_err() {
                failed.store(true, Ordering::Release);
                stop.store(true, Ordering::Release);
            }
            r
        }));
    }
    // the handshake, once every relay thread has its ports (a joining host's first
    // samples find them), until the run ends
    let mut ready = 0;
    while ready < 3 && !stop.load(Ordering::Acquire) {
        if ready_rx.recv_timeout(Duration::from_millis(50)).is_ok() {
            ready += 1;
        }
    }
    let queryable =
        session.declare_queryable(key(&run, "hello")).wait().map_err(|e| format!("zenoh: declare hello: {e}"))?;
    while !stop.load(Ordering::Acquire) {
        if let Ok(Some(q)) = queryable.recv_timeout(Duration::from_millis(50)) {
            let req = q.payload().map(|p| String::from_utf8_lossy(&p.to_bytes()).into_owned()).unwrap_or_default();
            let answer = parse_request(&req).and_then(|r| {
                if shared.joined.get().is_some_and(|z| z != r.zid) {
                    return Err(ALREADY_JOINED.to_string());
                }
                check_request(&r, &h.spec, &h.remote)?;
                admit(&shared.joined, r.zid)
            });
            let sent = match answer {
                Ok(()) => q.reply(q.key_expr().clone(), hello.encode()).wait(),
                Err(why) => {
                    eprintln!("gateway: refused a joining host: {why}");
                    q.reply_err(why).wait()
                }
            };
            if let Err(e) = sent {
                tracing::warn!("hello reply: {e}");
            }
        }
    }
    let mut err = None;
    for t in threads {
        match t.join() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => err = err.or(Some(e)),
            Err(_) => err = err.or(Some("a relay thread panicked".to_string())),
        }
    }
    // the stop frame must reach the other host before the session closes
    std::thread::sleep(Duration::from_millis(200));
    let _ = session.close().wait();
    match err {
        Some(e) => Err(e),
        None if failed.load(Ordering::Acquire) => Err("the relay failed".into()),
        None => Ok(()),
    }
}

const ALREADY_JOINED: &str = "another host has already joined this run";

/// One joining host per run: the first accepted, then the same one again only.
fn admit(joined: &OnceLock<String>, zid: &str) -> Result<(), String> {
    let first = joined.get_or_init(|| zid.to_string());
    if first == zid {
        Ok(())
    } else {
        Err(ALREADY_JOINED.into())
    }
}

/// The joining host must be built alike and bring exactly the agents `--remote` names.
fn check_request(r: &Request<'_>, spec: &BusSpec, remote: &AgentSet) -> Result<(), String> {
    let (fp, agents) = (r.fingerprint, r.agents);
    if fp != fingerprint() {
        return Err(format!("wire layouts differ: this host {:?}, the joining host {fp:?}", fingerprint()));
    }
    let theirs = AgentSet::parse(agents, &spec.shape.fleet).map_err(|e| format!("--agents {e}"))?;
    if &theirs != remote {
        return Err(format!("the run expects --agents {remote} on the other host, it brings {theirs}"));
    }
    Ok(())
}

/// One stream of samples, here to there, each with the run's token attached.
#[allow(clippy::too_many_arguments)]
fn down(
    spec: &BusSpec,
    stream: Stream,
    remote: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    world_pid: Option<u32>,
    ready: &std::sync::mpsc::Sender<()>,
    shared: &Shared,
) -> Result<(), String> {
    let attachment = ZBytes::from(shared.token.bytes().to_vec());
    let hops = shared.hops.as_ref();
    let publisher = session
        .declare_publisher(key(spec.run.as_str(), "down"))
        .congestion_control(CongestionControl::Block)
        .priority(Priority::RealTime)
        .express(true)
        .wait()
        .map_err(|e| format!("zenoh: declare publisher: {e}"))?;
    let mut reader = HomeReader::new(spec, stream, remote).map_err(|e| format!("gateway: {e}"))?;
    let _ = ready.send(());
    let mut out = Vec::new();
    let mut checks = 0u32;
    loop {
        out.clear();
        let stopped = reader.poll(SLICE, &mut out).map_err(|e| format!("gateway: {e}"))?;
        for b in &out {
            stamp(hops, Point::HomeIn, b);
        }
        for b in out.drain(..) {
            let k = key_of(hops, &b);
            publisher.put(b).attachment(attachment.clone()).wait().map_err(|e| format!("zenoh: put: {e}"))?;
            stamp_key(hops, Point::HomePut, k);
        }
        if stopped {
            return Ok(());
        }
        if stop.load(Ordering::Acquire) || stop_requested() {
            return Ok(());
        }
        checks = checks.wrapping_add(1);
        if checks.is_multiple_of(16) && world_pid.is_some_and(|p| !alive(p)) {
            return Err(format!("the world (pid {}) is gone", world_pid.unwrap_or(0)));
        }
    }
}

/// Controls and lifecycle, there to here: only samples with the run's token (others
/// are dropped and counted). The joined peer lost: the error ends the gateway, and with
/// its pid every remote agent (the world loses them).
fn up(
    spec: &BusSpec,
    remote: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    ep: &str,
    ready: &std::sync::mpsc::Sender<()>,
    shared: &Shared,
) -> Result<(), String> {
    let up_key = key(spec.run.as_str(), "up");
    let sub = session.declare_subscriber(&up_key).wait().map_err(|e| format!("zenoh: declare subscriber: {e}"))?;
    let mut writer = HomeWriter::new(spec, remote).map_err(|e| format!("gateway: {e}"))?;
    let _ = ready.send(());
    let mut peer = PeerWatch::default();
    while !stop.load(Ordering::Acquire) {
        match sub.recv_timeout(SLICE) {
            Ok(Some(s)) => {
                publish(&mut writer, shared, &up_key, &s)?;
                while let Ok(Some(s)) = sub.try_recv() {
                    publish(&mut writer, shared, &up_key, &s)?;
                }
            }
            Ok(None) => writer.housekeep(),
            Err(e) => return Err(format!("zenoh: receive: {e}")),
        }
        // no peer to watch before a handshake was accepted (a foreign one may come and go)
        if shared.joined.get().is_some_and(|z| peer.lost(session, Some(z))) {
            return Err(format!("gateway: lost the peer on {ep}: its agents are gone"));
        }
    }
    Ok(())
}

/// Publishes a relayed sample here if it carries the run's token; else drops and counts it.
fn publish(writer: &mut HomeWriter, shared: &Shared, key: &str, s: &zenoh::sample::Sample) -> Result<(), String> {
    if !shared.token.admits(s) {
        shared.foreign.note(key);
        return Ok(());
    }
    let bytes = s.payload().to_bytes();
    stamp(shared.hops.as_ref(), Point::HomeRecv, &bytes);
    writer.publish(&bytes).map_err(|e| format!("gateway: {e}"))?;
    stamp(shared.hops.as_ref(), Point::HomePub, &bytes);
    Ok(())
}
