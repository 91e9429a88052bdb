//! An agent in another language (issue 13): `cordon run --external ugv:7` with UGV 7 run by
//! `examples/python/ugv.py` (iceoryx2's Python bindings, docs/protocol.md). The run reaches
//! the go and sweeps every column, and its agents.csv and mission.csv equal the all-Rust
//! run's byte for byte: the example evaluates exp and log with the C library (as Rust's
//! f64::exp / ln do) and sums in the Rust order, so the bound between the two is zero.
//!
//! The tests that run Python need iceoryx2's bindings and numpy: the virtual environment
//! `.venv` of the checkout (`.ci/run` creates it: `python3 -m venv .venv &&
//! .venv/bin/pip install -r python/requirements.txt`), or the Python of `$CORDON_PYTHON`
//! (a read-only checkout). They are ignored unless asked for (`cargo test --
//! --include-ignored`, as `.ci/run` does); asked for without that Python, they fail
//! saying what to install.

use cordon_testkit::{bin, gone, leftovers, paper, root, serial, summary, tmpdir};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The Python with iceoryx2 and numpy (a failed assertion says what to install).
fn python() -> PathBuf {
    let p = std::env::var_os("CORDON_PYTHON").map_or_else(|| root().join(".venv/bin/python"), PathBuf::from);
    let ok = Command::new(&p)
        .args(["-c", "import iceoryx2, numpy"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        ok,
        "needs {} with iceoryx2 and numpy: python3 -m venv .venv && .venv/bin/pip install -r python/requirements.txt \
         (or CORDON_PYTHON=a python that has them)",
        p.display()
    );
    p
}

/// Kills a child we started, by its pid, if it is still there (a failing test never
/// leaves it behind).
struct Reap(Option<Child>);

impl Drop for Reap {
    fn drop(&mut self) {
        if let Some(c) = self.0.as_mut() {
            if matches!(c.try_wait(), Ok(None)) {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

fn run_args(dir: &Path, run_id: &str) -> Vec<String> {
    let mut a: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--out".into()];
    a.extend([dir.to_string_lossy().into(), "--run-id".into(), run_id.into()]);
    a
}

#[test]
#[ignore = "needs .venv (python/requirements.txt) or $CORDON_PYTHON"]
fn a_python_ugv_joins_the_paper_run_and_changes_no_bit() {
    let py = python();
    let _g = serial();
    let rust = tmpdir("py-rust");
    let mixed = tmpdir("py-mixed");
    let rust_id = format!("py-rust-{}", std::process::id());
    let rust_run = Command::new(bin("cordon")).args(run_args(&rust, &rust_id)).current_dir(root()).output();
    let rust_run = rust_run.expect("spawn cordon");
    assert!(rust_run.status.success(), "{}", String::from_utf8_lossy(&rust_run.stderr));

    let run_id = format!("py-mixed-{}", std::process::id());
    let mut args = run_args(&mixed, &run_id);
    args.extend(["--external".into(), "ugv:7".into()]);
    let world = Command::new(bin("cordon"))
        .args(&args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon run --external");
    let mut world = Reap(Some(world));
    let stats = mixed.with_file_name(format!("{}.stats.json", run_id));
    let agent = Command::new(&py)
        .arg(root().join("examples/python/ugv.py"))
        .args(["--run-id", &run_id, "--scenario"])
        .arg(paper())
        .args(["--id", "7", "--stats"])
        .arg(&stats)
        // nothing written into the checkout
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn the Python agent");
    let agent_pid = agent.id();
    let mut agent = Reap(Some(agent));
    let start = Instant::now();
    let out = world.0.take().map(|c| c.wait_with_output().expect("wait for cordon run"));
    let out = out.expect("cordon run");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "cordon run --external failed: {err}");
    assert!(err.contains("external ugv 7: waiting for it"), "{err}");
    // the agent leaves on the stop frame
    while !gone(agent_pid) && start.elapsed() < Duration::from_secs(600) {
        if let Some(c) = agent.0.as_mut() {
            if matches!(c.try_wait(), Ok(Some(_))) {
                break;
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let a = agent.0.take().map(|c| c.wait_with_output().expect("wait for the agent")).expect("agent");
    let aerr = String::from_utf8_lossy(&a.stderr).to_string();
    assert!(a.status.success(), "the Python agent failed: {aerr}");

    let s = summary(&mixed);
    assert!(s["go_time_s"].as_f64().is_some(), "no go: {s}");
    assert_eq!(s["columns_swept"], 4, "{s}");
    assert_eq!(s["processes"], 43, "world, coordinator and 41 agents (one of them in Python): {s}");
    assert!(s["faults"].as_array().is_none_or(|f| f.is_empty()), "faults: {}", s["faults"]);
    let r: serde_json::Value = serde_json::from_slice(&fs::read(&stats).expect("stats")).expect("stats json");
    assert!(r["ticks"].as_u64().unwrap_or(0) > 1000, "{r}");
    // the bound between Python and Rust: zero, every byte
    for f in ["agents.csv", "mission.csv"] {
        let x = fs::read(rust.join(f)).expect("rust csv");
        let y = fs::read(mixed.join(f)).expect("mixed csv");
        assert!(x.len() > 10_000, "{f} too small");
        assert!(x == y, "{f}: the run with a Python ugv 7 differs from the all-Rust run");
    }
    let left = leftovers(&run_id);
    assert!(left.is_empty(), "left behind: {left:?}");
    let _ = fs::remove_file(stats);
}

#[test]
fn external_names_a_bad_vehicle_and_the_ready_timeout_names_a_missing_one() {
    let _g = serial();
    for (bad, says) in [("ugv:41", "allowed ids 0..38"), ("tank:1", "neither ugv nor uav"), ("ugv", "KIND:ID")] {
        let dir = tmpdir("py-bad");
        let mut args = run_args(&dir, "py-bad");
        args.extend(["--external".into(), bad.into()]);
        let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("spawn cordon");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--external {bad}: {err}");
        assert!(err.contains(says) && err.contains(bad), "--external {bad}: {err}");
    }
    // nobody comes for ugv 7: the world gives up after its ready timeout and names it
    let dir = tmpdir("py-never");
    let run_id = format!("py-never-{}", std::process::id());
    let mut args = run_args(&dir, &run_id);
    args.extend(["--external".into(), "ugv:7".into(), "--ready-timeout-s".into(), "3".into()]);
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("spawn cordon");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("ugv 7"), "the error names the missing vehicle: {err}");
    assert!(leftovers(&run_id).is_empty(), "left behind: {:?}", leftovers(&run_id));
}

#[test]
#[ignore = "needs .venv (python/requirements.txt) or $CORDON_PYTHON"]
fn the_python_structures_are_the_documented_layouts() {
    let py = python();
    // the Rust side of the same tables: bus/src/protocol_doc.rs
    let script = "import sys; sys.path.insert(0, 'python'); from cordon_agent import wire; \
                  d = wire.check_doc(open('docs/protocol.md', encoding='utf-8').read()); \
                  print('\\n'.join(d)); sys.exit(1 if d else 0)";
    let out = Command::new(py)
        .args(["-c", script])
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .current_dir(root())
        .output()
        .expect("run python");
    assert!(
        out.status.success(),
        "python/cordon_agent/wire.py differs from docs/protocol.md:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
