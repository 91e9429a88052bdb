//! Nothing breaks it: killed agents (with and without a spare), a killed world or
//! coordinator, SIGTERM to `cordon run`, stale resources, bad controls, rogue
//! publishers and a zoo of misbehaving agents — with real processes and real signals.

use cordon_testkit::{bin, children, gone, leftovers, paper, root, serial, summary, tmpdir};
use std::fs;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> =
        vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), "2".into(), "--out".into()];
    a.push(dir.to_string_lossy().into());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn spawn(dir: &Path, extra: &[&str]) -> Child {
    Command::new(bin("cordon"))
        .args(args(dir, extra))
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon")
}

fn run(dir: &Path, extra: &[&str]) -> Output {
    spawn(dir, extra).wait_with_output().expect("wait")
}

/// Wait until the run has its world, coordinator and n agents.
fn wait_running(pid: u32, agents: usize) -> Vec<(u32, String)> {
    let start = Instant::now();
    loop {
        let c = children(pid);
        if c.iter().filter(|(_, n)| n == "cordon-agent").count() >= agents
            && c.iter().any(|(_, n)| n == "cordon-world")
            && c.iter().any(|(_, n)| n == "cordon-coordina")
        {
            // give them time to get into the tick loop; the pids are the ones seen up
            std::thread::sleep(Duration::from_millis(1500));
            return c;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "the run never came up: {c:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `cordon export` re-simulates the run in process, with the faults' events recorded in
/// run.bin, and gives back the run's own CSVs byte for byte (K > 1: hashes between
/// keyframes).
fn export_equals_the_run(d: &Path) {
    let e =
        Command::new(bin("cordon")).args(["export", &d.to_string_lossy(), "--format", "csv"]).output().expect("export");
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    for f in ["mission.csv", "agents.csv"] {
        let (a, b) = (fs::read(d.join(f)).ok(), fs::read(d.join("export").join(f)).ok());
        assert!(a.is_some() && a == b, "{f}: the export of {} differs from the run", d.display());
    }
}

fn kill(pid: u32, sig: i32) {
    // SAFETY: signalling a process this test started (by pid, never by name).
    unsafe {
        libc::kill(pid as i32, sig);
    }
}

#[test]
fn killed_agent_with_a_spare_still_completes_and_finds_the_target() {
    let _g = serial();
    let d = tmpdir("kill-spare");
    let out =
        run(&d, &["--set", "ugv.count=40", "--set", "run.stop_on_detection=false", "--fault", "ugv:5:crash-at:1200"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&d);
    let f = &s["faults"][0];
    assert_eq!(f["who"], "ugv 5");
    assert_eq!(f["time_s"], 60.0);
    assert!(f["what"].as_str().unwrap_or("").contains("died"), "{f}");
    assert!(f["action"].as_str().unwrap_or("").contains("reassigned to ugv"), "{f}");
    assert!(s["go_time_s"].as_f64().is_some(), "no go");
    assert_eq!(s["columns_swept"], 4);
    assert_eq!(s["fence_complete"], true);
    assert_eq!(s["target"]["detected"], true);
    export_equals_the_run(&d);
}

#[test]
fn killed_agent_without_a_spare_reports_the_gap() {
    let _g = serial();
    let d = tmpdir("kill-gap");
    let out = run(
        &d,
        &["--set", "run.stop_on_detection=false", "--set", "run.max_time=450.0", "--fault", "ugv:5:crash-at:1200"],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&d);
    assert_eq!(s["fence_complete"], false);
    assert_eq!(s["fence_gaps"].as_array().map(|a| a.len()), Some(1));
    assert!(s["faults"][0]["action"].as_str().unwrap_or("").contains("fence gap"), "{}", s["faults"]);
    assert!(s["go_time_s"].is_null(), "claimed a go with a gap in the fence");
    assert_eq!(s["columns_swept"], 0);
}

fn assert_all_gone(before: &[(u32, String)]) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(2) {
        if before.iter().all(|(p, _)| gone(*p)) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let alive: Vec<_> = before.iter().filter(|(p, _)| !gone(*p)).collect();
    assert!(alive.is_empty(), "still alive 2 s after the fault: {alive:?}");
}

#[test]
fn killed_world_or_coordinator_ends_every_process_and_names_it() {
    let _g = serial();
    for (victim, word) in [("cordon-world", "world"), ("cordon-coordina", "coordinator")] {
        let d = tmpdir(&format!("kill-{word}"));
        let child = spawn(&d, &["--set", "run.stop_on_detection=false"]);
        let pid = child.id();
        let procs = wait_running(pid, 41);
        let (vpid, _) = procs.iter().find(|(_, n)| n == victim).expect("victim").clone();
        kill(vpid, libc::SIGKILL);
        let t0 = Instant::now();
        let out = child.wait_with_output().expect("wait");
        assert!(t0.elapsed() < Duration::from_secs(10), "cordon run took {:?} to give up", t0.elapsed());
        assert!(!out.status.success(), "cordon run claimed success after the {word} died");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(word), "the error does not name the {word}: {err}");
        assert_all_gone(&procs);
        let left = leftovers(&format!("-{pid}."));
        assert!(left.is_empty(), "{word} killed: left behind {left:?}");
    }
}

#[test]
fn sigterm_to_cordon_run_stops_cleanly_and_says_interrupted() {
    let _g = serial();
    let d = tmpdir("sigterm");
    let child = spawn(&d, &["--set", "run.stop_on_detection=false"]);
    let pid = child.id();
    let procs = wait_running(pid, 41);
    kill(pid, libc::SIGTERM);
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&d);
    assert_eq!(s["interrupted"], true);
    let ticks = s["ticks"].as_u64().expect("ticks");
    assert!(ticks > 0);
    // CSVs complete up to the last tick: the last mission row is the last logged tick
    let mission = fs::read_to_string(d.join("mission.csv")).expect("mission");
    let last: u64 = mission.lines().last().and_then(|l| l.split(',').next()).and_then(|t| t.parse().ok()).expect("row");
    assert_eq!(last, (ticks - 1) / 10 * 10);
    // run.bin reads back completely (no truncation)
    let e =
        Command::new(bin("cordon")).args(["export", &d.to_string_lossy(), "--format", "csv"]).output().expect("export");
    assert!(e.status.success());
    assert!(!String::from_utf8_lossy(&e.stderr).contains("truncated"), "{}", String::from_utf8_lossy(&e.stderr));
    assert_eq!(fs::read(d.join("export/mission.csv")).ok(), fs::read(d.join("mission.csv")).ok());
    assert_all_gone(&procs);
    assert!(leftovers(&format!("-{pid}.")).is_empty());
}

#[test]
fn sigterm_while_the_world_waits_for_a_process_stops_at_once() {
    let _g = serial();
    let d = tmpdir("sigterm-ready");
    // ugv 7 is left to a process nobody starts: the world waits (60 s by default)
    let child = spawn(&d, &["--external", "ugv:7"]);
    let pid = child.id();
    let procs = wait_running(pid, 40);
    let t = Instant::now();
    kill(pid, libc::SIGTERM);
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(t.elapsed() < Duration::from_secs(5), "stopped after {:?}: {err}", t.elapsed());
    assert_all_gone(&procs);
    assert!(leftovers(&format!("-{pid}.")).is_empty());
}

#[test]
fn after_a_crashed_run_clean_removes_its_leftovers_and_a_new_run_works() {
    let _g = serial();
    let d = tmpdir("crash");
    let child = spawn(&d, &["--set", "run.stop_on_detection=false"]);
    let pid = child.id();
    let procs = wait_running(pid, 41);
    // A crash of the whole run: the launcher and every process of the run (one process
    // group, the world's) die at once, nobody cleans up. (With only the launcher killed,
    // PR_SET_PDEATHSIG gives the world a SIGTERM and it shuts the run down cleanly.)
    let (world, _) = procs.iter().find(|(_, n)| n == "cordon-world").expect("world").clone();
    kill(pid, libc::SIGKILL);
    // SAFETY: signalling the run's process group, which this test started.
    unsafe {
        libc::kill(-(world as i32), libc::SIGKILL);
    }
    let _ = child.wait_with_output();
    assert_all_gone(&procs);
    let left = leftovers(&format!("-{pid}."));
    assert!(!left.is_empty(), "a crashed run should leave iceoryx2 files for `cordon clean` to remove");
    let c = Command::new(bin("cordon")).arg("clean").output().expect("clean");
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    assert!(String::from_utf8_lossy(&c.stdout).contains(&format!("-{pid}")), "{}", String::from_utf8_lossy(&c.stdout));
    let left = leftovers(&format!("-{pid}."));
    assert!(left.is_empty(), "cordon clean left {left:?}");
    let d2 = tmpdir("after-crash");
    let out = run(&d2, &["--set", "run.max_time=20.0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn the_world_rejects_bad_controls_and_rogue_publishers() {
    let _g = serial();
    let d = tmpdir("zoo-bad");
    let out = run(
        &d,
        &[
            "--set",
            "run.max_time=10.0",
            "--fault",
            "uav:1:nan",
            "--fault",
            "ugv:2:too-fast",
            "--fault",
            "ugv:3:other-id:4",
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&d);
    // 200 ticks x (NaN + too fast + rogue)
    assert_eq!(s["rejected_controls"], 600, "{s}");
    // the rogue did not move ugv 4: it follows its own control, not the rogue's 1e3 m/s
    let agents = fs::read_to_string(d.join("agents.csv")).expect("agents");
    let max_v = agents
        .lines()
        .filter(|l| l.contains(",ugv,"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((f[6].parse::<f64>().ok()?.powi(2) + f[7].parse::<f64>().ok()?.powi(2)).sqrt())
        })
        .fold(0.0, f64::max);
    assert!(max_v <= 11.11 + 1e-6, "a UGV moved at {max_v} m/s");
    export_equals_the_run(&d);
}

#[test]
fn zoo_hang_ignore_term_and_never_start() {
    let _g = serial();
    // hang: lost as hung after the tick deadline; the run completes
    let d = tmpdir("zoo-hang");
    let out = run(&d, &["--set", "run.max_time=10.0", "--tick-deadline-ms", "500", "--fault", "uav:2:hang"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&d);
    assert_eq!(s["faults"][0]["who"], "uav 2");
    assert!(s["faults"][0]["what"].as_str().unwrap_or("").contains("hung"), "{}", s["faults"]);
    export_equals_the_run(&d);
    // ignore SIGTERM: the run completes and the launcher SIGKILLs it after the grace
    let d = tmpdir("zoo-term");
    let child = spawn(&d, &["--set", "run.max_time=10.0", "--fault", "ugv:1:ignore-term"]);
    let procs = wait_running(child.id(), 41);
    let out = child.wait_with_output().expect("wait");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // the pids seen during the run are gone (the one that ignored SIGTERM was killed)
    assert_all_gone(&procs);
    // never start: a clear error naming who did not come up
    let d = tmpdir("zoo-never");
    let out = run(&d, &["--set", "run.max_time=10.0", "--ready-timeout-s", "3", "--fault", "ugv:7:never"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ugv 7"), "{err}");
}
