//! The `cordon` binary as a user meets it: bad scenarios, determinism, `check`.

use cordon_testkit::{cordon, paper, root, tmpdir};
use std::fs;

#[test]
fn every_bad_scenario_exits_2_with_one_line_naming_file_and_key() {
    let dir = root().join("tests/bad");
    let never = tmpdir("never").join("run");
    let never_s = never.to_string_lossy().into_owned();
    let mut n = 0;
    for e in fs::read_dir(&dir).expect("tests/bad") {
        let p = e.expect("entry").path();
        // the start files beside the scenarios are read by them
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let rel = p.strip_prefix(root()).expect("relative").to_string_lossy().to_string();
        for sub in ["check", "run"] {
            let out = cordon(&[sub, &rel, "--inproc", "--out", &never_s][..if sub == "check" { 2 } else { 5 }]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{rel} ({sub}): {err}");
            assert_eq!(err.trim_end().lines().count(), 1, "{rel}: more than one line: {err}");
            assert!(err.starts_with(&format!("error: {rel}")), "{rel}: does not name the file: {err}");
            assert!(!err.contains("panicked"), "{rel}: {err}");
        }
        n += 1;
    }
    assert!(n >= 30, "the bad-input corpus has only {n} files");
    assert!(!never.exists(), "a bad scenario created the output dir");
}

#[test]
fn errors_name_the_key() {
    for (file, key) in [
        ("unknown_key.toml", "ugv.speed"),
        ("wrong_type_count.toml", "ugv.count"),
        ("negative_count.toml", "ugv.count"),
        ("too_few_ugvs.toml", "ugv.count"),
        ("strip_too_narrow.toml", "uav.footprint_width"),
        ("protected_ge_sensing.toml", "ugv.protected_radius"),
        ("dt_out_of_range.toml", "run.dt"),
        ("unknown_controller.toml", "ugv.controller"),
        ("dnf_gain_out_of_range.toml", "ugv.dnf.gain"),
        ("uav_law_table_unknown.toml", "uav.dnf"),
        ("lateral_lookahead_negative.toml", "uav.lateral_lookahead"),
        ("early_lateral_wrong_type.toml", "uav.early_lateral"),
        ("ugv_init_file_missing.toml", "ugv.init_file"),
        ("ugv_init_file_bad_row.toml", "ugv.init_file"),
        ("ugv_init_file_not_finite.toml", "ugv.init_file"),
        ("ugv_init_file_outside.toml", "ugv.init_file"),
        ("ugv_init_file_too_close.toml", "ugv.init_file"),
        ("ugv_init_file_count.toml", "ugv.init_file"),
        ("ugv_init_file_bad_header.toml", "ugv.init_file"),
        ("ugv_init_file_with_radius.toml", "ugv.init_file"),
        ("ugv_init_file_with_positions.toml", "ugv.init_positions"),
        ("ugv_init_positions_count.toml", "ugv.init_positions"),
        ("ugv_init_box_too_small.toml", "ugv.init_box"),
        ("ugv_init_box_with_radius.toml", "ugv.init_box"),
        ("ugv_init_box_zero.toml", "ugv.init_box"),
        ("ugv_init_centre_not_finite.toml", "ugv.init_centre"),
        ("ugv_init_centre_too_far.toml", "ugv.init_radius"),
        ("uav_init_file_too_close.toml", "uav.init_file"),
        ("uav_init_file_too_fast.toml", "uav.init_file"),
        ("uav_init_file_count.toml", "uav.init_file"),
        ("uav_init_file_with_box.toml", "uav.init_file"),
        ("uav_init_positions_shape.toml", "uav.init_positions"),
    ] {
        let out = cordon(&["check", &format!("tests/bad/{file}")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!(": {key}: ")), "{file}: {err}");
    }
    // a start file's refusal names the file and the line, and says what is allowed
    for (file, says) in [
        ("ugv_init_file_bad_row.toml", "tests/bad/ugv_start_bad_row.csv: line 3: y = \"five hundred\" is not a number"),
        (
            "ugv_init_file_too_close.toml",
            "csv: line 2 (0, -500) and line 3 (150, -500) are 150 m apart: allowed > ugv.sensing_zone = 200",
        ),
        ("ugv_init_file_count.toml", "37 rows: allowed exactly ugv.count = 38"),
        (
            "uav_init_file_too_fast.toml",
            "csv: line 3: vy = 40 is out of range: allowed [-uav.init_speed, uav.init_speed]",
        ),
    ] {
        let out = cordon(&["check", &format!("tests/bad/{file}")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{file}: {err}");
    }
    let out = cordon(&["check", "tests/bad/does_not_exist.toml"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn bad_input_never_touches_an_existing_run() {
    let dir = tmpdir("keep");
    let d = dir.to_string_lossy().to_string();
    let p = paper().to_string_lossy().to_string();
    let ok = cordon(&["run", &p, "--inproc", "--out", &d, "--set", "run.max_time=20.0"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let before = fs::read(dir.join("agents.csv")).expect("agents.csv");
    let bad = cordon(&["run", &p, "--inproc", "--out", &d, "--set", "ugv.count=3"]);
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(fs::read(dir.join("agents.csv")).expect("agents.csv"), before);
}

#[test]
fn same_scenario_and_seed_give_identical_bytes() {
    let p = paper().to_string_lossy().to_string();
    let mut outs = Vec::new();
    for tag in ["det-a", "det-b"] {
        let dir = tmpdir(tag);
        let d = dir.to_string_lossy().to_string();
        let out = cordon(&["run", &p, "--inproc", "--seed", "7", "--out", &d, "--set", "run.stop_on_detection=false"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        outs.push(dir);
    }
    for f in ["agents.csv", "mission.csv", "resolved.toml"] {
        let a = fs::read(outs[0].join(f)).expect("file");
        let b = fs::read(outs[1].join(f)).expect("file");
        assert!(a.len() > 1000 || f == "resolved.toml", "{f} is suspiciously small");
        assert!(a == b, "{f} differs between two runs of the same seed");
    }
    // resolved.toml reproduces the run bit for bit
    let dir = tmpdir("det-c");
    let d = dir.to_string_lossy().to_string();
    let r = outs[0].join("resolved.toml").to_string_lossy().to_string();
    let out = cordon(&["run", &r, "--inproc", "--out", &d]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(fs::read(dir.join("agents.csv")).ok() == fs::read(outs[0].join("agents.csv")).ok());
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(outs[0].join("summary.json")).expect("summary")).expect("json");
    assert_eq!(summary["mode"], "inproc");
    assert_eq!(summary["guard_points"], 38);
    // a different seed gives a different run
    let dir = tmpdir("det-d");
    let d = dir.to_string_lossy().to_string();
    assert!(cordon(&["run", &p, "--inproc", "--seed", "8", "--out", &d, "--set", "run.max_time=30.0"])
        .status
        .success());
    let a = fs::read(dir.join("agents.csv")).expect("agents");
    let b = fs::read(outs[0].join("agents.csv")).expect("agents");
    assert_ne!(a[..2000.min(a.len())], b[..2000.min(b.len())]);
}

#[test]
fn check_prints_the_paper_layout() {
    let out = cordon(&["check", "scenarios/paper.toml"]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("guard points    38"), "{s}");
    assert!(s.contains("4 of 375.0 m"), "{s}");
    assert!(s.contains("(0 spare)"), "{s}");
}

/// A run from a start file writes the positions into resolved.toml, and resolved.toml
/// alone (no file beside it) gives the same agents.csv.
#[test]
fn a_start_file_is_written_into_resolved_toml_and_reproduces_the_run() {
    let dir = tmpdir("start-file");
    let ugv: String = (0..38).map(|i| format!("{},-2500\n", -4625.0 + 250.0 * i as f64)).collect();
    fs::write(dir.join("line.csv"), format!("x,y\n{ugv}")).expect("csv");
    fs::write(dir.join("uav.csv"), "x,y,vx,vy\n-200,-4000,0,10\n0,-4000,0,10\n200,-4000,0,10\n").expect("csv");
    let p = paper().to_string_lossy().to_string();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let line = format!("ugv.init_file={}", dir.join("line.csv").display());
    let uav = format!("uav.init_file={}", dir.join("uav.csv").display());
    let out = cordon(&[
        "run",
        &p,
        "--inproc",
        "--out",
        &a.to_string_lossy(),
        "--set",
        "run.max_time=5",
        "--set",
        &line,
        "--set",
        &uav,
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let resolved = fs::read_to_string(a.join("resolved.toml")).expect("resolved.toml");
    assert!(resolved.contains("init_positions = [[-4625.0, -2500.0], [-4375.0, -2500.0]"), "{resolved}");
    assert!(resolved.contains("init_positions = [[-200.0, -4000.0, 0.0, 10.0]"), "{resolved}");
    for gone in ["init_file", "init_radius", "init_centre", "init_x", "init_y"] {
        assert!(!resolved.contains(gone), "{gone} in {resolved}");
    }
    // the first row of agents.csv is the start
    let agents = fs::read_to_string(a.join("agents.csv")).expect("agents.csv");
    assert!(agents.lines().nth(1).is_some_and(|l| l.contains("-4625")), "{}", &agents[..300.min(agents.len())]);
    fs::remove_file(dir.join("line.csv")).expect("rm");
    fs::remove_file(dir.join("uav.csv")).expect("rm");
    let r = a.join("resolved.toml").to_string_lossy().to_string();
    let out = cordon(&["run", &r, "--inproc", "--out", &b.to_string_lossy()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    cordon_testkit::same_bytes(&a, &b, &["agents.csv"]);
    assert!(fs::read(a.join("mission.csv")).ok() == fs::read(b.join("mission.csv")).ok(), "mission.csv differs");
}
