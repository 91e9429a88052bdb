//! Every column searched wherever the UAVs start (docs/laws.md "The sweep plan"): from
//! each side of the area, inside it, far away and scattered, in process with the
//! central and the decentralised UAV law, every leg of the plan is flown and every
//! column is covered to at least 99.9 %; and a run from a non-paper start is the same
//! bits in many processes as in one.

use cordon::inproc;
use cordon_bus::args::load_model;
use cordon_testkit::{bin, paper, root, same_bytes, serial, summary, tmpdir};
use std::process::Command;

/// A UAV start box (`uav.init_x`, `uav.init_y`) by name.
const STARTS: &[(&str, [f64; 2], [f64; 2])] = &[
    ("south", [-3000.0, 3000.0], [-7500.0, -1500.0]),
    ("north", [-3000.0, 3000.0], [1500.0, 7500.0]),
    ("east", [1500.0, 6000.0], [-3000.0, 3000.0]),
    ("west", [-6000.0, -1500.0], [-3000.0, 3000.0]),
    ("inside", [-700.0, 700.0], [-700.0, 700.0]),
    ("overlapping", [-1500.0, 0.0], [0.0, 1500.0]),
    ("15 km away", [14700.0, 15300.0], [-300.0, 300.0]),
    ("scattered", [-4000.0, 4000.0], [-4000.0, 4000.0]),
];

fn sets(start: &(&str, [f64; 2], [f64; 2]), seed: u64, extra: &[&str]) -> Vec<String> {
    let (_, x, y) = start;
    let mut s = vec![
        format!("run.seed={seed}"),
        "run.stop_on_detection=false".into(),
        format!("uav.init_x=[{:?},{:?}]", x[0], x[1]),
        format!("uav.init_y=[{:?},{:?}]", y[0], y[1]),
    ];
    s.extend(extra.iter().map(|e| e.to_string()));
    s
}

/// Every start, a few seeds: every leg flown in the plan's order, every column >= 99.9 %
/// (seeds 1..20 of every start, layout and law: scripts/starts.sh).
fn every_column_from_every_start(law: &[&str], seeds: std::ops::RangeInclusive<u64>) {
    for start in STARTS {
        for seed in seeds.clone() {
            let set = sets(start, seed, law);
            let model = load_model(&paper(), &set).expect("scenario loads");
            let w = inproc::run(&model, &mut [], |_| true).expect("mission runs");
            let m = &w.metrics;
            let at = format!("{} start, seed {seed}, {law:?}", start.0);
            assert!(m.go_time_s.is_some(), "{at}: no go");
            assert_eq!(m.legs_flown, 4, "{at}: legs flown");
            assert!(m.sweep_end_time_s.is_some(), "{at}: the sweep did not end");
            assert_eq!(m.columns_swept(), 4, "{at}: coverage {:?}", m.coverage);
        }
    }
}

#[test]
fn every_column_is_swept_from_every_start_central() {
    every_column_from_every_start(&[], 1..=3);
}

#[test]
fn every_column_is_swept_from_every_start_decentralised() {
    every_column_from_every_start(
        &["run.decentralised=true", "ugv.controller=\"dnf\"", "uav.controller=\"local\""],
        1..=2,
    );
}

/// From the north the plan begins with a southward pass, from the east with the
/// easternmost column: the plan is in summary.json and mission.csv.
#[test]
fn the_plan_is_reported_where_it_was_flown() {
    let start = STARTS.iter().find(|s| s.0 == "east").expect("east start");
    let dir = tmpdir("plan-east");
    let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--inproc".into()];
    args.extend(["--out".into(), dir.to_string_lossy().into()]);
    for s in sets(start, 2, &[]) {
        args.extend(["--set".into(), s]);
    }
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run cordon");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("all 4 columns swept"), "{stdout}");
    let s = summary(&dir);
    assert_eq!(s["sweep_plan"]["first_column"], "east", "{s}");
    let legs: Vec<u64> =
        s["sweep_plan"]["legs"].as_array().expect("legs").iter().filter_map(|l| l["column"].as_u64()).collect();
    assert_eq!(legs, vec![4, 3, 2, 1]);
    assert_eq!(s["columns_swept"], 4);
    assert_eq!(s["columns_not_swept"].as_array().map(Vec::len), Some(0));
    let mission = std::fs::read_to_string(dir.join("mission.csv")).expect("mission.csv");
    assert!(mission.starts_with("tick,t,phase,column,heading,"), "{}", &mission[..80]);
    // The first sweep row flies column 4, the last column 1.
    let sweep_rows: Vec<&str> = mission.lines().filter(|l| l.split(',').nth(2) == Some("sweep")).collect();
    assert!(sweep_rows.first().is_some_and(|r| r.split(',').nth(3) == Some("4")), "{:?}", sweep_rows.first());
    assert!(sweep_rows.last().is_some_and(|r| r.split(',').nth(3) == Some("1")), "{:?}", sweep_rows.last());
}

/// A run cut short names the columns it did not sweep, with their coverage.
#[test]
fn a_column_not_flown_is_named_with_its_coverage() {
    let dir = tmpdir("plan-short");
    let args = [
        "run",
        &paper().to_string_lossy(),
        "--inproc",
        "--seed",
        "1",
        "--out",
        &dir.to_string_lossy(),
        "--set",
        "run.max_time=420",
    ]
    .map(String::from);
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run cordon");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&dir);
    let short = s["columns_not_swept"].as_array().expect("columns_not_swept").clone();
    let swept = s["columns_swept"].as_u64().expect("columns_swept");
    assert!(!short.is_empty(), "420 s is too short for the whole sweep: {s}");
    assert_eq!(swept as usize + short.len(), 4);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let first = short[0]["column"].as_u64().expect("column");
    assert!(stdout.contains(&format!("{swept} of 4 columns swept")), "{stdout}");
    assert!(stdout.contains(&format!("{first} (")) && stdout.contains("sweep not finished"), "{stdout}");
}

/// The multi-process run of a start north of the area equals the in-process one.
#[test]
fn a_run_from_the_north_is_the_same_in_many_processes() {
    let _g = serial();
    let start = STARTS.iter().find(|s| s.0 == "north").expect("north start");
    let (a, b) = (tmpdir("north-in"), tmpdir("north-multi"));
    for (dir, inproc) in [(&a, true), (&b, false)] {
        let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into()];
        if inproc {
            args.push("--inproc".into());
        }
        args.extend(["--out".into(), dir.to_string_lossy().into()]);
        for s in sets(start, 1, &[]) {
            args.extend(["--set".into(), s]);
        }
        let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run cordon");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    same_bytes(&a, &b, &["agents.csv", "mission.csv"]);
    assert_eq!(summary(&b)["sweep_plan"]["first_heading"], "south");
}

/// UAVs that never see one another (`comm.uav_range` below the formation's spacing)
/// cannot hold the line, but each flies every leg itself: no column is skipped because
/// another UAV flew it, so each keeps at least the third a lone footprint covers.
#[test]
fn uavs_that_see_no_other_skip_no_column() {
    let law = ["run.decentralised=true", "ugv.controller=\"dnf\"", "uav.controller=\"local\"", "comm.uav_range=60.0"];
    let set = sets(&STARTS[0], 1, &law);
    let model = load_model(&paper(), &set).expect("scenario loads");
    let w = inproc::run(&model, &mut [], |_| true).expect("mission runs");
    let m = &w.metrics;
    assert!(m.sweep_end_time_s.is_some(), "the sweep ended");
    for (k, c) in m.coverage.iter().enumerate() {
        assert!(*c > 0.3, "column {}: {c} (skipped?) {:?}", k + 1, m.coverage);
    }
}
