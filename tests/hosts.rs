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
    assert!(took < Duration::from_secs(5), "took {took:?}: {err}");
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
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--listen", "tcp/127.0.0.1:1", "--remote", "ugv:30..37"])
        .args(["--set", "ugv.assignment=auction"])
        .current_dir(root())
        .output()
        .expect("cordon run");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("auction"));
    let out = Command::new(bin("cordon")).args(["join", "udp/x", "--agents", "ugv:0"]).output().expect("join");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `/proc/PID/cmdline` holds `word` as one argument.
fn cmdline_has(pid: u32, word: &str) -> bool {
    std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| c.split(|b| *b == 0).any(|a| a == word.as_bytes()))
}

#[test]
fn a_killed_gateway_makes_its_agents_lost_and_spares_take_their_points() {
    if !is_root() {
        eprintln!("skipped: unshare --mount needs root");
        return;
    }
    let _g = serial();
    let dir = tmpdir("hosts-kill").join("run");
    let run_id = format!("hosts-kill-{}", std::process::id());
    let bin_dir = bin("cordon").parent().expect("bin dir").to_path_buf();
    let child = Command::new("bash")
        .arg(root().join("scripts/two-hosts.sh"))
        .arg(paper())
        .arg(&dir)
        .arg("2")
        .args(["--", "--set", "ugv.count=48", "--set", "run.max_time=300", "--run-id", &run_id])
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_PORT", free_port().to_string())
        .env("CORDON_REMOTE", "ugv:30..37")
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("two-hosts.sh");
    let script = child.id();
    let start = Instant::now();
    let mut seen: Vec<u32> = Vec::new();
    let away = loop {
        seen.extend(descendants(script).into_iter().filter(|p| !seen.contains(p)).collect::<Vec<_>>());
        let ps = processes();
        let agents = ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-agent").count();
        let away =
            ps.iter().find(|p| seen.contains(&p.pid) && p.comm == "cordon-gateway" && cmdline_has(p.pid, "join"));
        if let (51, Some(g)) = (agents, away) {
            break g.pid;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "the run never came up");
        std::thread::sleep(Duration::from_millis(20));
    };
    // well into the tick loop (the assignment is done), then the other host's gateway dies
    std::thread::sleep(Duration::from_secs(4));
    // SAFETY: signalling a process of this test's run, by pid.
    unsafe { libc::kill(away as i32, libc::SIGKILL) };
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the run did not go on: {err}");
    let s = cordon_testkit::summary(&dir);
    let faults = s["faults"].as_array().cloned().unwrap_or_default();
    let lost: Vec<_> =
        faults.iter().filter(|f| f["what"].as_str().unwrap_or("").contains("died")).map(|f| f["who"].clone()).collect();
    assert_eq!(lost.len(), 8, "ugv 30..37 lost: {faults:?}");
    assert_eq!(s["fence_complete"], true, "spares took the points: {faults:?}");
    // the lost ones that held a guard point gave it to a spare (the others were spares)
    let reassigned = faults.iter().filter(|f| f["action"].as_str().unwrap_or("").contains("reassigned to ugv")).count();
    assert!(reassigned >= 1, "{faults:?}");
    assert_eq!(s["ticks"], 6000, "the mission went on to its end");
    let alive: Vec<u32> = seen.iter().copied().filter(|&p| !gone(p)).collect();
    assert!(alive.is_empty(), "processes of the run survived it: {alive:?}");
    assert!(leftovers(&run_id).is_empty(), "host 1 left files");
}
