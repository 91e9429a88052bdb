//! `cordon-gateway home`: the first host's gateway. Relays frames, messages, globals
//! and goals to the joined host and publishes the remote agents' controls and
//! lifecycle here (`cordon_bus::relay::home`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use cordon_bus::process::{alive, stop_requested};
use cordon_bus::relay::{fingerprint, AgentSet, HomeReader, HomeWriter, Stream};
use cordon_bus::BusSpec;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::{Session, Wait};

use crate::hello::{parse_request, Hello};
use crate::session::{key, Endpoint, PeerWatch};

/// One wait of a relay loop (s): how often it looks at the stop flags.
const SLICE: Duration = Duration::from_millis(20);

/// What the home gateway needs.
pub struct Home {
    pub spec: BusSpec,
    pub remote: AgentSet,
    pub scenario: String,
    pub endpoint: Endpoint,
    pub world_pid: Option<u32>,
}

/// Runs until the world's stop frame went out (Ok) or something failed (the message).
pub fn run(h: Home) -> Result<(), String> {
    let session = crate::session::open(&h.endpoint)?;
    let run = h.spec.run.as_str().to_string();
    let hello = Hello {
        run_id: run.clone(),
        strategy: h.spec.strategy.as_str().into(),
        agents: h.remote.to_string(),
        scenario: h.scenario.clone(),
    };
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<()>();
    let stop = Arc::new(AtomicBool::new(false));
    let failed = Arc::new(AtomicBool::new(false));
    let mut threads = Vec::new();
    for stream in [Stream::Frames, Stream::Globals] {
        let (spec, remote, session, stop, failed) =
            (h.spec.clone(), h.remote.clone(), session.clone(), stop.clone(), failed.clone());
        let (world_pid, ready) = (h.world_pid, ready_tx.clone());
        threads.push(std::thread::spawn(move || {
            let r = down(&spec, stream, &remote, &session, &stop, world_pid, &ready);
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
        let (ep, ready) = (h.endpoint.as_str().to_string(), ready_tx);
        threads.push(std::thread::spawn(move || {
            let r = up(&spec, &remote, &session, &stop, &ep, &ready);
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
            let answer = check_request(&req, &h.spec, &h.remote);
            let sent = match answer {
                Ok(()) => q.reply(q.key_expr().clone(), hello.encode()).wait(),
                Err(why) => {
                    tracing::warn!("refused a joining host: {why}");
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

/// The joining host must be built alike and bring exactly the agents `--remote` names.
fn check_request(req: &str, spec: &BusSpec, remote: &AgentSet) -> Result<(), String> {
    let (fp, agents) = parse_request(req)?;
    if fp != fingerprint() {
        return Err(format!("wire layouts differ: this host {:?}, the joining host {fp:?}", fingerprint()));
    }
    let theirs = AgentSet::parse(agents, &spec.shape.fleet).map_err(|e| format!("--agents {e}"))?;
    if &theirs != remote {
        return Err(format!("the run expects --agents {remote} on the other host, it brings {theirs}"));
    }
    Ok(())
}

/// One stream of samples, here to there.
fn down(
    spec: &BusSpec,
    stream: Stream,
    remote: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    world_pid: Option<u32>,
    ready: &std::sync::mpsc::Sender<()>,
) -> Result<(), String> {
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
        for b in out.drain(..) {
            publisher.put(b).wait().map_err(|e| format!("zenoh: put: {e}"))?;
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

/// Controls and lifecycle, there to here. The peer lost: the error ends the gateway, and
/// with its pid every remote agent (the world loses them).
fn up(
    spec: &BusSpec,
    remote: &AgentSet,
    session: &Session,
    stop: &AtomicBool,
    ep: &str,
    ready: &std::sync::mpsc::Sender<()>,
) -> Result<(), String> {
    let sub = session
        .declare_subscriber(key(spec.run.as_str(), "up"))
        .wait()
        .map_err(|e| format!("zenoh: declare subscriber: {e}"))?;
    let mut writer = HomeWriter::new(spec, remote).map_err(|e| format!("gateway: {e}"))?;
    let _ = ready.send(());
    let mut peer = PeerWatch::default();
    while !stop.load(Ordering::Acquire) {
        match sub.recv_timeout(SLICE) {
            Ok(Some(s)) => {
                writer.publish(&s.payload().to_bytes()).map_err(|e| format!("gateway: {e}"))?;
                while let Ok(Some(s)) = sub.try_recv() {
                    writer.publish(&s.payload().to_bytes()).map_err(|e| format!("gateway: {e}"))?;
                }
            }
            Ok(None) => writer.housekeep(),
            Err(e) => return Err(format!("zenoh: receive: {e}")),
        }
        if peer.lost(session) {
            return Err(format!("gateway: lost the peer on {ep}: its agents are gone"));
        }
    }
    Ok(())
}
