//! A rogue process on a live run's services — samples from a publisher nobody
//! registered, well-formed or malformed (wrong slice length, ids out of range, NaN, an
//! impossible phase or column), on each of frame, globals, control, goals and lifecycle —
//! is dropped and counted by every receiver, the run ends normally, and since the rogue
//! only adds samples, agents.csv and mission.csv equal the run without it byte for byte.

use cordon_testkit::{bin, children, cordon, paper, root, serial, summary, tmpdir};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const SEED: &str = "4";
/// Long enough (simulated) that the rogues overlap the whole tick loop.
const MAX_TIME: &str = "run.max_time=200.0";

/// The same mission in one process, once: the bytes every rogue run must reproduce.
fn reference() -> &'static PathBuf {
    static R: OnceLock<PathBuf> = OnceLock::new();
    R.get_or_init(|| reference_with(&[], "rogue-ref"))
}

/// The mission with `sets` in one process.
fn reference_with(sets: &[&str], name: &str) -> PathBuf {
    let d = tmpdir(name).join("run");
    let p = paper().to_string_lossy().to_string();
    let mut args = vec!["run", &p, "--inproc", "--seed", SEED, "--set", MAX_TIME];
    sets.iter().for_each(|s| args.extend(["--set", s]));
    let out_dir = d.to_string_lossy().to_string();
    args.extend(["--out", &out_dir]);
    let out = cordon(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    d
}

fn same_csvs(a: &Path, b: &Path) {
    for f in ["agents.csv", "mission.csv"] {
        let (x, y) = (std::fs::read(a.join(f)).expect(f), std::fs::read(b.join(f)).expect(f));
        assert!(x == y, "{f} differs with a rogue: {} vs {}", a.display(), b.display());
    }
}

fn rogue(run_id: &str, scenario: &Path, topic: &str, case: &str) -> Child {
    Command::new(bin("cordon-rogue"))
        .args(["--run-id", run_id, "--scenario", &scenario.to_string_lossy(), "--topic", topic, "--case", case])
        .args(["--count", "400", "--period-ms", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon-rogue")
}

/// The paper run as processes with rogues of `topic` (one per case) started once every
/// agent is up; returns the run's summary.
fn run_with_rogues(topic: &str, cases: &[&str]) -> serde_json::Value {
    let _g = serial();
    run_with_rogues_set(topic, cases, &[], reference())
}

/// As [`run_with_rogues`] with `sets` (`--set` values) on the paper scenario; `want`: the
/// same mission in one process.
fn run_with_rogues_set(topic: &str, cases: &[&str], sets: &[&str], want: &Path) -> serde_json::Value {
    let d = tmpdir(&format!("rogue-{topic}"));
    let out = d.join("run");
    let run_id = format!("rogue-{topic}-{}", std::process::id());
    // the rogues read the same resolved scenario the run does
    let scenario = d.join("scenario.toml");
    let p = paper().to_string_lossy().to_string();
    let resolved = scenario.to_string_lossy().to_string();
    let mut check = vec!["check", &p, "--seed", SEED, "--set", MAX_TIME];
    sets.iter().for_each(|s| check.extend(["--set", s]));
    check.extend(["--resolved", &resolved]);
    let check = cordon(&check);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    let run = Command::new(bin("cordon"))
        .args(["run", &p, "--seed", SEED, "--set", MAX_TIME, "--run-id", &run_id])
        .args(sets.iter().flat_map(|s| ["--set", s]))
        .args(["--out", &out.to_string_lossy()])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon run");
    let start = Instant::now();
    while children(run.id()).iter().filter(|(_, n)| n == "cordon-agent").count() < 41 {
        assert!(start.elapsed() < Duration::from_secs(30), "the run never came up");
        std::thread::sleep(Duration::from_millis(20));
    }
    // every agent ready and the tick loop going
    std::thread::sleep(Duration::from_millis(800));
    let rogues: Vec<Child> = cases.iter().map(|c| rogue(&run_id, &scenario, topic, c)).collect();
    let res = run.wait_with_output().expect("wait");
    assert!(res.status.success(), "the run did not end normally: {}", String::from_utf8_lossy(&res.stderr));
    for r in rogues {
        let o = r.wait_with_output().expect("rogue");
        assert!(o.status.success(), "rogue failed: {}", String::from_utf8_lossy(&o.stderr));
    }
    same_csvs(want, &out);
    summary(&out)
}

/// `who` -> how many samples it reported dropped (summary.faults "dropped N samples").
fn dropped_by(s: &serde_json::Value) -> Vec<(String, u64)> {
    let faults = s["faults"].as_array().cloned().unwrap_or_default();
    faults
        .iter()
        .filter_map(|f| {
            let what = f["what"].as_str()?;
            let n = what.strip_prefix("dropped ")?.split_whitespace().next()?.parse().ok()?;
            Some((f["who"].as_str()?.to_string(), n))
        })
        .collect()
}

fn count(s: &serde_json::Value, who: &str) -> u64 {
    dropped_by(s).into_iter().find(|(w, _)| w == who).map_or(0, |(_, n)| n)
}

#[test]
fn rogue_frames_are_dropped_by_the_coordinator_and_every_agent() {
    frames_dropped_by_everyone(&["unregistered", "bad-length", "bad-phase", "nan"]);
}

#[test]
fn rogue_frames_with_bad_slot_ids_or_index_are_dropped_too() {
    // a second run: the frame service has room for 4 publishers beside the world's
    frames_dropped_by_everyone(&["bad-id", "bad-index"]);
}

fn frames_dropped_by_everyone(cases: &[&str]) {
    let s = run_with_rogues("frame", cases);
    assert!(count(&s, "coordinator") > 0, "{}", s["faults"]);
    for k in ["ugv", "uav"] {
        let n = if k == "ugv" { 38 } else { 3 };
        for i in 0..n {
            assert!(count(&s, &format!("{k} {i}")) > 0, "{k} {i} did not drop the rogue frames: {}", s["faults"]);
        }
    }
    assert_eq!(s["rejected_controls"], 0);
}

#[test]
fn rogue_globals_are_dropped_by_the_world_and_every_agent() {
    let s = run_with_rogues("globals", &["unregistered", "bad-phase", "nan"]);
    assert!(count(&s, "world") > 0, "{}", s["faults"]);
    for i in 0..38 {
        assert!(count(&s, &format!("ugv {i}")) > 0, "ugv {i}: {}", s["faults"]);
    }
    for i in 0..3 {
        assert!(count(&s, &format!("uav {i}")) > 0, "uav {i}: {}", s["faults"]);
    }
}

#[test]
fn rogue_controls_are_rejected_by_the_world() {
    let s = run_with_rogues("control", &["unregistered", "bad-id", "nan", "claim"]);
    // a well-addressed control from the wrong publisher is rejected (counted there);
    // one for an id outside the fleet cannot be addressed at all: dropped as malformed
    assert!(s["rejected_controls"].as_u64().unwrap_or(0) > 0, "{s}");
    assert!(count(&s, "world") > 0, "{}", s["faults"]);
}

#[test]
fn rogue_goals_are_dropped_by_the_world_and_every_ugv() {
    let s = run_with_rogues("goals", &["unregistered", "bad-length", "nan"]);
    assert!(count(&s, "world") > 0, "{}", s["faults"]);
    for i in 0..38 {
        assert!(count(&s, &format!("ugv {i}")) > 0, "ugv {i}: {}", s["faults"]);
    }
}

#[test]
fn rogue_messages_are_dropped_by_every_agent() {
    let _g = serial();
    // consensus: every UGV reads its neighbours' messages, so one taken would change the bits
    let sets = ["run.decentralised=true", "ugv.controller=\"consensus\"", "uav.controller=\"local\""];
    let want = reference_with(&sets, "rogue-ref-messages");
    let s = run_with_rogues_set("messages", &["unregistered", "bad-length"], &sets, &want);
    for (k, n) in [("ugv", 38), ("uav", 3)] {
        for i in 0..n {
            assert!(count(&s, &format!("{k} {i}")) > 0, "{k} {i} took the rogue messages: {}", s["faults"]);
        }
    }
    assert_eq!(s["rejected_controls"], 0);
}

#[test]
fn rogue_lifecycle_announcements_are_dropped_by_the_world() {
    let s = run_with_rogues("lifecycle", &["bad-kind", "bad-id", "bad-state", "claim"]);
    assert!(count(&s, "world") > 0, "{}", s["faults"]);
    assert!(s["faults"].to_string().contains("lifecycle"), "{}", s["faults"]);
}
