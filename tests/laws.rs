//! Control-law plug-ins (agent/src/laws, docs/laws.md): `dnf` gives the same bytes in
//! process and as real processes; a law written here registers and runs; the scenario
//! keys of the laws are checked like every other (bad ones: tests/bad, tests/cli.rs).

use cordon::inproc::{run_laws, Options};
use cordon_agent::laws::{LawCtx, LawKey, Registry, UgvInput, UgvLaw};
use cordon_bus::args::load_model;
use cordon_core::frame::Kind;
use cordon_core::init::initial_state;
use cordon_core::scenario::check::Bound;
use cordon_core::V2;
use cordon_testkit::{bin, paper, root, same_bytes, serial, tmpdir};
use std::fs;
use std::path::Path;
use std::process::Command;

/// `cordon run paper.toml --seed 3` with `extra`, in process or as processes; the
/// mission goes past dnf's go (~340 s) into the sweep and stops at 420 s.
fn run(dir: &Path, inproc: bool, extra: &[&str]) {
    let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), "3".into()];
    if inproc {
        args.push("--inproc".into());
    }
    args.extend(["--out".into(), dir.to_string_lossy().into()]);
    for s in ["run.stop_on_detection=false", "run.max_time=420.0"].iter().chain(extra) {
        args.extend(["--set".into(), s.to_string()]);
    }
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn dnf_in_process_equals_dnf_across_processes_and_its_replay() {
    let _g = serial();
    let a = tmpdir("dnf-in");
    let b = tmpdir("dnf-multi");
    let dnf = ["ugv.controller=\"dnf\""];
    run(&a, true, &dnf);
    run(&b, false, &dnf);
    same_bytes(&a, &b, &["agents.csv", "mission.csv", "run.bin"]);
    let s: serde_json::Value =
        serde_json::from_slice(&fs::read(b.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(s["mode"], "multiprocess");
    assert!(s["go_time_s"].as_f64().is_some_and(|t| t < 420.0), "dnf reaches the go: {}", s["go_time_s"]);
    // the resolved scenario names the law and its keys; a replay re-simulates it
    let resolved = fs::read_to_string(b.join("resolved.toml")).expect("resolved.toml");
    assert!(resolved.contains("controller = \"dnf\"") && resolved.contains("[ugv.dnf]"), "{resolved}");
    let c = tmpdir("dnf-export");
    let out = Command::new(bin("cordon"))
        .args(["export", &a.to_string_lossy(), "--format", "csv", "--out", &c.to_string_lossy()])
        .current_dir(root())
        .output()
        .expect("export");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    same_bytes(&a, &c, &["agents.csv", "mission.csv"]);
    // and dnf is not the paper law
    let p = tmpdir("dnf-paper");
    run(&p, true, &[]);
    assert_ne!(fs::read(a.join("agents.csv")).ok(), fs::read(p.join("agents.csv")).ok());
}

/// dnf under every comm knob at once (stale, dropped and range-limited neighbours, and
/// their goals from the goal set): the same bytes in process and across processes.
#[test]
fn dnf_under_the_comm_knobs_is_the_same_across_processes() {
    let _g = serial();
    let a = tmpdir("dnf-knobs-in");
    let b = tmpdir("dnf-knobs-multi");
    let set = ["ugv.controller=\"dnf\"", "comm.delay_ticks=5", "comm.drop_prob=0.3", "comm.range=400.0"];
    run(&a, true, &set);
    run(&b, false, &set);
    same_bytes(&a, &b, &["agents.csv", "mission.csv", "run.bin"]);
}

/// A law written outside the agent crate: straight at its goal at `[ugv.straight]
/// speed` m/s, blind to every neighbour.
#[derive(Debug)]
struct Straight {
    speed: f64,
}

impl UgvLaw for Straight {
    fn needs_globals(&self) -> bool {
        false
    }

    fn velocity(&mut self, x: &UgvInput) -> V2 {
        let d = x.goal - x.me.pos;
        let n = d.norm();
        if n > 0.0 {
            d * (self.speed / n)
        } else {
            V2::zeros()
        }
    }
}

const STRAIGHT_KEYS: &[LawKey] = &[LawKey {
    name: "speed",
    doc: "speed towards the goal, m/s",
    default: 1.0,
    lo: Bound::Open(0.0, None),
    hi: Bound::Closed(11.0, None),
}];

fn straight(c: &LawCtx) -> Box<dyn UgvLaw> {
    Box::new(Straight { speed: c.keys.get("speed") })
}

#[test]
fn a_law_written_in_a_test_registers_and_runs() {
    let set: Vec<String> =
        ["ugv.controller=\"straight\"", "ugv.straight.speed=5", "run.seed=2"].iter().map(|s| s.to_string()).collect();
    let mut model = load_model(&paper(), &set).expect("load");
    // the built-in registry does not know it, and says which laws it does know
    let e = Registry::builtin().resolve(&mut model.scenario.clone(), "paper.toml").unwrap_err();
    assert_eq!(e.key, "ugv.controller");
    assert!(e.message.contains("\"straight\"") && e.message.contains("\"dnf\""), "{e}");
    let mut laws = Registry::builtin();
    laws.register_ugv("straight", STRAIGHT_KEYS, straight);
    assert!(laws.names(Kind::Ugv).contains(&"straight"));
    let mut bad = model.scenario.clone();
    bad.laws.get_mut("ugv.straight").expect("table").insert("speed".into(), toml::Value::Float(20.0));
    let e = laws.resolve(&mut bad, "paper.toml").unwrap_err();
    assert_eq!(e.to_string(), "paper.toml: ugv.straight.speed: 20 is out of range: allowed (0, 11]");
    laws.resolve(&mut model.scenario, "paper.toml").expect("registered");
    // 40 ticks: every UGV (4.5 km out) has moved 5 m/s x 2 s straight at its goal
    let init = initial_state(&model.scenario).expect("init");
    let w = run_laws(&model, &Options::default(), &laws, &mut [], |_, _, _| Ok(true), |w| w.tick() < 40).expect("run");
    let dt = model.dt() * w.tick() as f64;
    assert_eq!(w.tick(), 40);
    let frame = w.frame();
    for (i, v) in frame.ugvs.iter().enumerate() {
        let from = init.ugv_pos[i];
        let goal = w.goals().points[i];
        let moved = v.pos - from;
        assert!((moved.norm() - 5.0 * dt).abs() < 1e-9, "ugv {i} moved {}", moved.norm());
        let towards = (goal - from).normalize();
        assert!((moved.normalize() - towards).norm() < 1e-9, "ugv {i} is not heading for its goal");
    }
}
