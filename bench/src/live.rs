//! `cordon bench live`: the cost of `cordon run --live` on the tick. The scenario's
//! mission as real processes, alternating in one session: without `--live`, and with
//! `--live` and a Foxglove WebSocket client (subprotocol `foxglove.sdk.v1`, or
//! `foxglove.websocket.v1` through cordon's front listener) subscribed to every channel
//! and reading all it gets. Tick latency as the world measures it
//! (summary.json `tick_latency_us`).

use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cordon_record::output::Summary;
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

use crate::BenchError;

/// One run's tick p50 and p99 (us) and what the client received.
#[derive(Debug, Clone, Copy)]
pub struct LiveRun {
    /// Median tick, us.
    pub p50: f64,
    /// 99th percentile, us.
    pub p99: f64,
    /// Messages the client received (0 without `--live`).
    pub messages: u64,
}

/// Every round's pair (without, with).
#[derive(Debug, Clone)]
pub struct LiveReport {
    /// (without --live, with --live and a client) per round.
    pub rounds: Vec<(LiveRun, LiveRun)>,
}

fn io(op: &str, e: impl std::fmt::Display) -> BenchError {
    BenchError::Io { op: op.into(), detail: e.to_string() }
}

/// Subscribes to every advertised channel and reads until the server goes away.
fn client(port: u16, subprotocol: &str) -> Result<u64, BenchError> {
    let end = Instant::now() + Duration::from_secs(60);
    let (mut ws, _) = loop {
        let mut req = format!("ws://127.0.0.1:{port}").into_client_request().map_err(|e| io("request", e))?;
        let proto = subprotocol.parse().map_err(|e| io("header", e))?;
        req.headers_mut().insert("Sec-WebSocket-Protocol", proto);
        match TcpStream::connect(("127.0.0.1", port))
            .map_err(|e| e.to_string())
            .and_then(|s| tungstenite::client::client(req, s).map_err(|e| e.to_string()))
        {
            Ok((ws, resp)) => {
                let got = resp.headers().get("Sec-WebSocket-Protocol").and_then(|v| v.to_str().ok());
                if got != Some(subprotocol) {
                    return Err(io("negotiate", format!("offered {subprotocol}, got {got:?}")));
                }
                break (ws, resp);
            }
            Err(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(io("connect to the live server", e)),
        }
    };
    let mut n = 0;
    let mut subscribed = false;
    while let Ok(m) = ws.read() {
        match m {
            Message::Text(t) if !subscribed => {
                let v: serde_json::Value = serde_json::from_str(&t).map_err(|e| io("advertise", e))?;
                if v["op"] == "advertise" {
                    let subs: Vec<serde_json::Value> = v["channels"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .enumerate()
                        .map(|(i, c)| serde_json::json!({"id": i + 1, "channelId": c["id"]}))
                        .collect();
                    let msg = serde_json::json!({"op": "subscribe", "subscriptions": subs}).to_string();
                    ws.send(Message::Text(msg.into())).map_err(|e| io("subscribe", e))?;
                    subscribed = true;
                }
            }
            Message::Binary(_) => n += 1,
            _ => {}
        }
    }
    Ok(n)
}

fn one(bin: &Path, scenario: &Path, seed: u64, dir: &Path, live: Option<&str>) -> Result<LiveRun, BenchError> {
    let mut cmd = Command::new(bin.join("cordon"));
    cmd.arg("run").arg(scenario).args(["--seed", &seed.to_string(), "--force", "--out"]).arg(dir);
    let port = if live.is_some() {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map_err(|e| io("a free port", e))?
            .port();
        cmd.arg("--live").arg(format!("127.0.0.1:{port}"));
        Some(port)
    } else {
        None
    };
    let child = cmd.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().map_err(|e| io("start cordon run", e))?;
    let proto = live.unwrap_or_default().to_string();
    let reader = port.map(|p| std::thread::spawn(move || client(p, &proto)));
    let out = child.wait_with_output().map_err(|e| io("wait for cordon run", e))?;
    let messages = match reader.map(|r| r.join()) {
        Some(Ok(r)) => r?,
        Some(Err(_)) => return Err(io("the client thread", "panicked")),
        None => 0,
    };
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().rfind(|l| l.starts_with("error")).unwrap_or("see its stderr").to_string();
        return Err(BenchError::Launch { strategy: "futex", detail: format!("{}: {last}", out.status) });
    }
    let s = Summary::read(dir).map_err(|e| io("read summary", e))?;
    let l = s.tick_latency_us.ok_or_else(|| io("read summary", "no tick_latency_us"))?;
    Ok(LiveRun { p50: l.p50, p99: l.p99, messages })
}

/// `rounds` pairs, the order alternating; the client offers `subprotocol`.
pub fn run(scenario: &Path, seed: u64, rounds: u32, subprotocol: &str) -> Result<LiveReport, BenchError> {
    let bin = crate::paper::bin_dir()?;
    let dir: PathBuf = std::env::temp_dir().join(format!("cordon-bench-live-{}", std::process::id()));
    let mut out = Vec::new();
    for r in 0..rounds {
        let (a, b) = if r % 2 == 0 {
            let a = one(&bin, scenario, seed, &dir, None)?;
            (a, one(&bin, scenario, seed, &dir, Some(subprotocol))?)
        } else {
            let b = one(&bin, scenario, seed, &dir, Some(subprotocol))?;
            (one(&bin, scenario, seed, &dir, None)?, b)
        };
        eprintln!(
            "round {}: p50 {:.0} us without, {:.0} us with --live ({} messages)",
            r + 1,
            a.p50,
            b.p50,
            b.messages
        );
        out.push((a, b));
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(LiveReport { rounds: out })
}

impl LiveReport {
    /// The markdown table: each round, then the medians and their ratio.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| round | without p50 us | p99 us | --live + client p50 us | p99 us | messages received | p50 ratio |\n| --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for (i, (a, b)) in self.rounds.iter().enumerate() {
            s.push_str(&format!(
                "| {} | {:.0} | {:.0} | {:.0} | {:.0} | {} | {:.3} |\n",
                i + 1,
                a.p50,
                a.p99,
                b.p50,
                b.p99,
                b.messages,
                b.p50 / a.p50
            ));
        }
        let med = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let (a, b) =
            (med(self.rounds.iter().map(|r| r.0.p50).collect()), med(self.rounds.iter().map(|r| r.1.p50).collect()));
        s.push_str(&format!("| median | {a:.0} | | {b:.0} | | | {:.3} |\n", b / a));
        s
    }
}
