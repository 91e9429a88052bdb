//! `cordon run --live` against Foxglove's own client library from npm
//! (`@foxglove/ws-protocol`'s `FoxgloveClient`, what Lichtblick and older Foxglove Studio
//! builds speak): tests/live_npm/client.mjs connects offering `foxglove.websocket.v1`
//! (the client's default) and, in a second run, `foxglove.sdk.v1`, decodes /scene,
//! /mission and /events with the advertised schemas and checks what a viewer draws.
//!
//! Needs node and the packages of tests/live_npm (`npm ci` there); .ci/run installs
//! them and runs this test with `-- --ignored`.

use cordon_testkit::{bin, paper, root, serial, tmpdir};
use std::process::{Command, Stdio};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

/// One run watched by the npm client offering `subprotocol`; its transcript.
fn watched(subprotocol: &str) -> String {
    let dir = root().join("tests/live_npm");
    assert!(
        dir.join("node_modules/@foxglove/ws-protocol").is_dir(),
        "the npm packages are missing: run `npm ci` in {} (node 20 and npm)",
        dir.display()
    );
    let port = free_port();
    let out = tmpdir(&format!("live-npm-{}", subprotocol.replace('.', "-")));
    let run = Command::new(bin("cordon"))
        .arg("run")
        .arg(paper())
        .args(["--seed", "2", "--live", &format!("127.0.0.1:{port}"), "--out"])
        .arg(&out)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon run");
    let node = Command::new("node")
        .arg(dir.join("client.mjs"))
        .args([&format!("ws://127.0.0.1:{port}"), subprotocol, "38", "3"])
        .current_dir(&dir)
        .output()
        .unwrap_or_else(|e| panic!("node: {e} (install node 20 and run `npm ci` in {})", dir.display()));
    let transcript = String::from_utf8_lossy(&node.stdout).into_owned();
    let run = run.wait_with_output().expect("wait for cordon run");
    assert!(run.status.success(), "cordon run failed: {}", String::from_utf8_lossy(&run.stderr));
    assert!(
        node.status.success(),
        "the npm client ({subprotocol}) failed:\n{transcript}\n{}",
        String::from_utf8_lossy(&node.stderr)
    );
    transcript
}

#[test]
#[ignore = "needs node and npm packages: `npm ci` in tests/live_npm"]
fn the_npm_foxglove_client_watches_a_run_with_either_subprotocol() {
    let _g = serial();
    for subprotocol in ["foxglove.websocket.v1", "foxglove.sdk.v1"] {
        let t = watched(subprotocol);
        println!("--- {subprotocol}\n{t}");
        assert!(t.contains(&format!("subprotocol {subprotocol}\n")), "{t}");
        for topic in ["/scene", "/mission", "/events"] {
            assert!(t.contains(&format!("advertise {topic}: ")), "{topic} advertised:\n{t}");
        }
        assert!(t.contains("drawn: 38 UGVs, 3 UAVs, 4 columns, 38 guard points"), "{t}");
        assert!(t.lines().last() == Some("ok"), "{t}");
    }
}
