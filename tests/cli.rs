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
    ] {
        let out = cordon(&["check", &format!("tests/bad/{file}")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!(": {key}: ")), "{file}: {err}");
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
