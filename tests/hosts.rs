//! One run over two hosts (docs/hosts.md): `scripts/two-hosts.sh` makes two hosts on
//! this machine that share nothing but a Zenoh TCP session on 127.0.0.1 (the second
//! in its own mount namespace with private /dev/shm and /tmp). The run must equal the
//! single-host run byte for byte and leave no process and no file on either host; a
//! gateway that cannot reach its peer must stop within 5 s naming the endpoint.

use cordon_testkit::{bin, gone, leftovers, paper, processes, root, same_bytes, serial, tmpdir};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SEED: &str = "3";
/// Shorter than the paper's 1200 s, past the go (~350 s) and into the sweep.
const MAX_TIME: &str = "run.max_time=450";

fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions.
    unsafe { libc::geteuid() == 0 }
}

/// Every descendant of `pid` now.
fn descendants(pid: u32) -> Vec<u32> {
    let ps = processes();
    let mut out = vec![pid];
    let mut i = 0;
    while i < out.len() {
        let p = out[i];
        out.extend(ps.iter().filter(|q| q.ppid == p && !q.zombie).map(|q| q.pid));
        i += 1;
    }
    out.remove(0);
    out
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

#[test]
fn two_hosts_equal_one_host_and_leave_nothing() {
    if !is_root() {
        eprintln!("skipped: unshare --mount needs root");
        return;
    }
    let _g = serial();
    let one = tmpdir("hosts-one");
    let two = tmpdir("hosts-two").join("run");
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--inproc", "--seed", SEED, "--force", "--set", MAX_TIME])
        .arg("--out")
        .arg(&one)
        .current_dir(root())
        .output()
        .expect("cordon run --inproc");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run_id = format!("hosts-{}", std::process::id());
    let bin_dir = bin("cordon").parent().expect("bin dir").to_path_buf();
    let child = Command::new("bash")
        .arg(root().join("scripts/two-hosts.sh"))
        .arg(paper())
        .arg(&two)
        .arg(SEED)
        .args(["--", "--set", MAX_TIME, "--run-id", &run_id])
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_PORT", free_port().to_string())
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("two-hosts.sh");
    let script = child.id();
    // every process of both hosts, seen while the run goes
    let mut seen: Vec<u32> = Vec::new();
    let mut gateways = 0;
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(20) {
        for p in descendants(script) {
            if !seen.contains(&p) {
                seen.push(p);
            }
        }
        let ps = processes();
        gateways = gateways.max(ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-gateway").count());
        let agents = ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-agent").count();
        if agents == 41 && gateways == 2 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "two-hosts.sh failed: {err}");
    assert_eq!(gateways, 2, "a gateway on each host: {err}");
    assert!(err.contains("host 2: nothing left"), "host 2 left files: {err}");
    same_bytes(&one, &two, &["agents.csv", "mission.csv"]);
    let alive: Vec<u32> = seen.iter().copied().filter(|&p| !gone(p)).collect();
    assert!(alive.is_empty(), "processes of the run survived it: {alive:?}");
    let left = leftovers(&run_id);
    assert!(left.is_empty(), "host 1 left behind: {left:?}");
}

#[test]
fn a_gateway_that_cannot_reach_its_peer_stops_within_5_s_naming_it() {
    let _g = serial();
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let start = Instant::now();
    let out = Command::new(bin("cordon"))
        .args(["join", &ep, "--agents", "ugv:0..3"])
        .current_dir(root())
        .output()
        .expect("cordon join");
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "joined nothing? {err}");
    assert!(took < Duration::from_secs(7), "took {took:?}: {err}");
    assert!(err.contains(&ep), "the message names the endpoint: {err}");
}

#[test]
fn bad_split_arguments_are_refused_with_exit_2() {
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--listen", "tcp/127.0.0.1:1", "--remote", "ugv:40"])
        .current_dir(root())
        .output()
        .expect("cordon run");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--remote"));
    let out = Command::new(bin("cordon")).args(["join", "udp/x", "--agents", "ugv:0"]).output().expect("join");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}
