//! Experiment knobs and `cordon sweep` (issue: decentralisation experiments).

use cordon::inproc;
use cordon_bus::args::load_model;
use cordon_testkit::{bin, cordon, paper, root, tmpdir};
use std::fs;
use std::process::Command;

fn agents_csv(extra: &[&str]) -> Vec<u8> {
    let d = tmpdir(&format!("knob-{}", extra.join("-").replace(['=', '.', '"'], "_")));
    let mut a = vec!["run", "scenarios/paper.toml", "--inproc", "--seed", "4", "--out"];
    let ds = d.to_string_lossy().to_string();
    a.push(&ds);
    a.extend(["--set", "run.max_time=400.0", "--set", "run.stop_on_detection=false"]);
    for e in extra {
        a.push("--set");
        a.push(e);
    }
    let out = cordon(&a);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    fs::read(d.join("agents.csv")).expect("agents.csv")
}

#[test]
fn every_knob_changes_the_run_and_is_deterministic() {
    let base = agents_csv(&[]);
    for knob in [
        "comm.nav=\"local\"",
        "comm.delay_ticks=5",
        "comm.drop_prob=0.3",
        "comm.range=250.0",
        "ugv.assignment=\"greedy\"",
    ] {
        let a = agents_csv(&[knob]);
        let b = agents_csv(&[knob]);
        assert!(a == b, "{knob}: not deterministic");
        assert!(a != base, "{knob}: changed nothing");
    }
}

#[test]
fn knobs_act_identically_across_processes() {
    let set = ["comm.delay_ticks=5", "comm.drop_prob=0.1", "comm.range=400.0"];
    let a = tmpdir("knob-inproc");
    let b = tmpdir("knob-multi");
    for (dir, inproc) in [(&a, true), (&b, false)] {
        let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), "4".into()];
        if inproc {
            args.push("--inproc".into());
        }
        args.extend(["--out".into(), dir.to_string_lossy().into(), "--set".into(), "run.max_time=120.0".into()]);
        for s in set {
            args.extend(["--set".into(), s.into()]);
        }
        let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    for f in ["agents.csv", "mission.csv"] {
        assert!(fs::read(a.join(f)).ok() == fs::read(b.join(f)).ok(), "{f} differs in process vs across processes");
    }
}

#[test]
fn bottleneck_never_has_a_larger_maximum_than_hungarian() {
    for seed in 1..=10 {
        let bound = |kind: &str| {
            let set = vec![format!("run.seed={seed}"), format!("ugv.assignment=\"{kind}\""), "run.max_time=1.0".into()];
            let m = load_model(&paper(), &set).expect("load");
            let w = inproc::run(&m, &mut [], |_| true).expect("run");
            (w.metrics.go_time_lower_bound_s.unwrap_or(f64::NAN), w.metrics.assignment_total_m.unwrap_or(f64::NAN))
        };
        let (hb, ht) = bound("hungarian");
        let (bb, bt) = bound("bottleneck");
        let (_, gt) = bound("greedy");
        assert!(bb <= hb + 1e-9, "seed {seed}: bottleneck max {bb} > hungarian {hb}");
        assert!(ht <= bt + 1e-6 && ht <= gt + 1e-6, "seed {seed}: hungarian total is not the least");
    }
}

#[test]
fn sweep_writes_one_row_per_seed_and_an_aggregate() {
    let d = tmpdir("sweep");
    let ds = d.to_string_lossy().to_string();
    let out = cordon(&["sweep", "scenarios/paper.toml", "--seeds", "3..7", "--jobs", "2", "--out", &ds]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = fs::read_to_string(d.join("seeds.csv")).expect("seeds.csv");
    let seeds: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap_or("")).collect();
    assert_eq!(seeds, ["3", "4", "5", "6", "7"]);
    let agg: serde_json::Value =
        serde_json::from_slice(&fs::read(d.join("aggregate.json")).expect("agg")).expect("json");
    assert_eq!(agg["seeds"], 5);
    assert_eq!(agg["detection_rate"], 1.0);
    let md = String::from_utf8_lossy(&out.stdout);
    assert!(md.contains("| paper | 5 |"), "{md}");
    let never = d.join("never");
    let bad = cordon(&["sweep", "scenarios/paper.toml", "--seeds", "9..2", "--out", &never.to_string_lossy()]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!never.exists(), "a bad --seeds wrote nothing");
}
