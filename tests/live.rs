//! `cordon run --live`: a Foxglove WebSocket client (subprotocol `foxglove.sdk.v1`)
//! connects to a real multi-process run, finds the three channels advertised, subscribes
//! to `/scene` and receives scene updates in order of simulated time; a client that
//! subscribes and then never reads changes neither the run's bytes nor (beyond noise) its
//! wall time.

use cordon_testkit::{bin, paper, root, same_bytes, serial, tmpdir};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

const SEED: &str = "2";

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

fn spawn(dir: &Path, live: Option<u16>) -> Child {
    let mut c = Command::new(bin("cordon"));
    c.arg("run").arg(paper()).args(["--seed", SEED, "--out"]).arg(dir);
    if let Some(p) = live {
        c.arg("--live").arg(format!("127.0.0.1:{p}"));
    }
    c.current_dir(root()).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("spawn cordon run")
}

fn finish(c: Child, started: Instant) -> Duration {
    let out = c.wait_with_output().expect("wait");
    assert!(out.status.success(), "cordon run failed: {}", String::from_utf8_lossy(&out.stderr));
    started.elapsed()
}

/// Connects (retrying while the world starts its server) with Foxglove's subprotocol.
fn connect(port: u16) -> WebSocket<TcpStream> {
    let end = Instant::now() + Duration::from_secs(20);
    loop {
        let mut req = format!("ws://127.0.0.1:{port}").into_client_request().expect("request");
        req.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().expect("header"));
        let tried = TcpStream::connect(("127.0.0.1", port)).map_err(|e| e.to_string()).and_then(|s| {
            s.set_read_timeout(Some(Duration::from_secs(30))).map_err(|e| e.to_string())?;
            tungstenite::client::client(req, s).map_err(|e| e.to_string())
        });
        match tried {
            Ok((ws, resp)) => {
                let proto = resp.headers().get("Sec-WebSocket-Protocol").and_then(|v| v.to_str().ok());
                assert_eq!(proto, Some("foxglove.sdk.v1"), "subprotocol negotiated");
                return ws;
            }
            Err(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => panic!("no live server on port {port}: {e}"),
        }
    }
}

/// Reads text messages until the advertise: channel id by topic.
fn advertised(ws: &mut WebSocket<TcpStream>) -> std::collections::BTreeMap<String, u64> {
    let mut topics = std::collections::BTreeMap::new();
    while topics.len() < 3 {
        let Message::Text(t) = ws.read().expect("read") else { continue };
        let v: serde_json::Value = serde_json::from_str(&t).expect("json");
        if v["op"] == "advertise" {
            for c in v["channels"].as_array().expect("channels") {
                topics.insert(c["topic"].as_str().expect("topic").to_string(), c["id"].as_u64().expect("id"));
            }
        }
    }
    topics
}

fn subscribe(ws: &mut WebSocket<TcpStream>, subs: &[(u64, u64)]) {
    let list: Vec<serde_json::Value> =
        subs.iter().map(|(id, ch)| serde_json::json!({"id": id, "channelId": ch})).collect();
    let msg = serde_json::json!({"op": "subscribe", "subscriptions": list}).to_string();
    ws.send(Message::Text(msg.into())).expect("subscribe");
}

#[test]
fn a_foxglove_client_sees_the_scene_live_and_a_stalled_one_changes_nothing() {
    let _g = serial();
    let (plain, watched, stalled) = (tmpdir("live-plain"), tmpdir("live-watched"), tmpdir("live-stalled"));
    let t = Instant::now();
    let wall_plain = finish(spawn(&plain, None), t);

    // a client that reads: /scene in order of simulated time
    let port = free_port();
    let t = Instant::now();
    let run = spawn(&watched, Some(port));
    let mut ws = connect(port);
    let topics = advertised(&mut ws);
    for topic in ["/scene", "/mission", "/events"] {
        assert!(topics.contains_key(topic), "{topic} advertised: {topics:?}");
    }
    subscribe(&mut ws, &[(1, topics["/scene"]), (2, topics["/events"])]);
    let mut scene_times = Vec::new();
    let mut events = 0;
    while scene_times.len() < 20 {
        match ws.read() {
            Ok(Message::Binary(b)) => {
                assert_eq!(b[0], 1, "MessageData opcode");
                let sub = u32::from_le_bytes(b[1..5].try_into().expect("sub id"));
                let log_time = u64::from_le_bytes(b[5..13].try_into().expect("log time"));
                match sub {
                    1 => scene_times.push(log_time),
                    2 => events += 1,
                    s => panic!("subscription {s}"),
                }
            }
            Ok(_) => {}
            Err(e) => panic!("the stream ended after {} scene updates: {e}", scene_times.len()),
        }
    }
    assert!(scene_times.windows(2).all(|w| w[0] < w[1]), "scene in order of simulated time: {scene_times:?}");
    assert!(scene_times[19] > scene_times[0], "simulated time advances");
    drop(ws); // a client that leaves mid-run
    let _ = events;
    finish(run, t);
    same_bytes(&plain, &watched, &["agents.csv", "mission.csv"]);

    // a client that subscribes to everything and never reads again
    let port = free_port();
    let t = Instant::now();
    let run = spawn(&stalled, Some(port));
    let mut ws = connect(port);
    let topics = advertised(&mut ws);
    subscribe(&mut ws, &[(1, topics["/scene"]), (2, topics["/mission"]), (3, topics["/events"])]);
    let wall_stalled = finish(run, t);
    drop(ws);
    same_bytes(&plain, &stalled, &["agents.csv", "mission.csv"]);
    assert!(
        wall_stalled < wall_plain * 2 + Duration::from_secs(3),
        "a stalled client slowed the run: {wall_stalled:?} against {wall_plain:?}"
    );
}

#[test]
fn a_bad_live_address_is_refused_with_exit_2() {
    let dir = tmpdir("live-bad");
    let out = Command::new(bin("cordon"))
        .arg("run")
        .arg(paper())
        .args(["--live", "localhost", "--out"])
        .arg(dir.join("run"))
        .current_dir(root())
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--live \"localhost\": expected HOST:PORT"), "{err}");
    assert!(!dir.join("run").exists());
}
