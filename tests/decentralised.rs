//! `run.decentralised = true` (docs/laws.md "Decentralised decisions"): the UGVs agree
//! on the go, the UAVs switch the columns, the `consensus` law estimates the globals
//! from its neighbours' messages, and nothing of the coordinator's reaches an agent
//! after the assignment — the same bytes in process and as 43 real processes, counted
//! by every agent and checked here, also when a UGV process is killed.

use cordon_testkit::{bin, paper, root, same_bytes, serial, tmpdir};
use std::fs;
use std::path::Path;
use std::process::Command;

const DECENTRALISED: [&str; 3] = ["run.decentralised=true", "ugv.controller=\"consensus\"", "uav.controller=\"local\""];

/// `cordon run paper.toml --seed 3` with `extra` (`--set` values) and `flags`, in
/// process or as processes; past the go (~350 s) and the first column, stopping at 470 s.
fn run(dir: &Path, inproc: bool, extra: &[&str], flags: &[&str]) -> serde_json::Value {
    let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), "3".into()];
    if inproc {
        args.push("--inproc".into());
    }
    args.extend(["--out".into(), dir.to_string_lossy().into()]);
    for s in ["run.stop_on_detection=false", "run.max_time=470.0"].iter().chain(extra) {
        args.extend(["--set".into(), s.to_string()]);
    }
    args.extend(flags.iter().map(|s| s.to_string()));
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&fs::read(dir.join("summary.json")).expect("summary")).expect("json")
}

fn samples(s: &serde_json::Value) -> u64 {
    s["decentralised"]["coordinator_samples_after_assignment"].as_u64().expect("the count is reported")
}

#[test]
fn a_decentralised_mission_is_the_same_across_processes_and_hears_nothing_from_the_coordinator() {
    let _g = serial();
    let a = tmpdir("dec-in");
    let b = tmpdir("dec-multi");
    let sa = run(&a, true, &DECENTRALISED, &[]);
    let sb = run(&b, false, &DECENTRALISED, &[]);
    same_bytes(&a, &b, &["agents.csv", "mission.csv", "run.bin"]);
    assert_eq!(sb["mode"], "multiprocess");
    for s in [&sa, &sb] {
        assert_eq!(samples(s), 0, "no coordinator sample after the assignment");
        assert_eq!(s["decentralised"]["enforced"], true);
        assert!(s["decisions"]["go"].as_str().is_some_and(|g| g.starts_with("ugv agents")), "{}", s["decisions"]);
        assert!(s["decisions"]["column_switches"].as_str().is_some_and(|g| g.starts_with("uav agents")));
        let go = s["go_time_s"].as_f64().expect("the agents agreed on the go");
        let observer = s["decentralised"]["observer_go_time_s"].as_f64().expect("the coordinator observed one");
        assert!((go - observer).abs() < 30.0, "agreed go {go} s, observed phi_g go {observer} s");
        assert!(s["columns_swept"].as_u64().is_some_and(|c| c >= 1), "the UAVs switched a column");
        assert_eq!(s["shell_breaches"], 0);
        // consensus sends one message a tick and estimates phi_g
        assert_eq!(s["decentralised"]["messages_sent_per_agent_tick"], 1.0);
        assert!(s["decentralised"]["phi_error_samples"].as_u64().is_some_and(|n| n > 100_000));
    }
    // the same scenario with the central law: the coordinator's globals reach every
    // agent every tick, and the counter says so
    let c = tmpdir("dec-central");
    let sc = run(&c, false, &["comm.messages=true"], &[]);
    // 41 agents x 9,399 ticks after tick 0
    assert_eq!(samples(&sc), 41 * 9399, "central agents read the globals every tick");
    assert_eq!(sc["decisions"]["go"], "coordinator (global phi_g)");
}

/// Stale, dropped and range-limited neighbours and messages: still the same bytes.
#[test]
fn a_decentralised_mission_under_the_comm_knobs_is_the_same_across_processes() {
    let _g = serial();
    let a = tmpdir("dec-knobs-in");
    let b = tmpdir("dec-knobs-multi");
    let knobs = ["comm.delay_ticks=5", "comm.drop_prob=0.3", "comm.range=600.0"];
    let set: Vec<&str> = DECENTRALISED.iter().chain(&knobs).copied().collect();
    run(&a, true, &set, &[]);
    let s = run(&b, false, &set, &[]);
    same_bytes(&a, &b, &["agents.csv", "mission.csv", "run.bin"]);
    assert_eq!(samples(&s), 0);
}

/// A UGV process killed before the go: the coordinator does not reassign (that would
/// be a sample after the assignment), its neighbours see it lost, and no go comes with
/// the gap open.
#[test]
fn a_killed_ugv_gets_no_help_from_the_coordinator() {
    let _g = serial();
    let d = tmpdir("dec-crash");
    let s = run(&d, false, &DECENTRALISED, &["--fault", "ugv:5:crash-at:1200"]);
    assert_eq!(samples(&s), 0);
    assert!(s["faults"].as_array().is_some_and(|f| f.iter().any(|f| f["who"] == "ugv 5")), "{}", s["faults"]);
    assert!(s["go_time_s"].is_null(), "no go with a fence gap: {}", s["go_time_s"]);
    assert_eq!(s["fence_complete"], false);
}

#[test]
fn a_law_that_needs_the_globals_is_refused_in_a_decentralised_run() {
    let out = Command::new(bin("cordon"))
        .args(["check", &paper().to_string_lossy(), "--set", "run.decentralised=true"])
        .current_dir(root())
        .output()
        .expect("check");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("run.decentralised") && err.contains("ugv.controller"), "{err}");
    let out = Command::new(bin("cordon"))
        .args(["check", &paper().to_string_lossy(), "--set", "run.decentralised=true"])
        .args(["--set", "ugv.controller=\"dnf\"", "--set", "uav.controller=\"local\"", "--set", "comm.range=250.0"])
        .current_dir(root())
        .output()
        .expect("check");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("comm.range") && err.contains("not connected"), "{err}");
}
