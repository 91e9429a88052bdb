//! A ~250-vehicle run (a 10 x 10 cells layout: 220 UGVs, 4 UAVs) is the same bits in one
//! process on one thread, on two threads and as 226 processes. The big sizes are
//! benchmarks (`cordon bench scale`), not tests.

use cordon_testkit::{bin, leftovers, root, serial, tmpdir};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// swarm-1k shrunk to 10 x 10 cells, 20 s of simulated time (400 ticks), a CSV row every
/// 20 ticks: the UGVs start within each other's sensing zones (the index is exercised).
const SET: &[&str] = &[
    "area.cells=10",
    "ugv.count=220",
    "ugv.init_radius=3000",
    "run.max_time=20",
    "run.log_every=20",
    "run.stop_on_detection=false",
];

fn swarm() -> PathBuf {
    root().join("scenarios/swarm-1k.toml")
}

fn run(dir: &Path, extra: &[&str]) -> String {
    let mut args: Vec<String> = vec!["run".into(), swarm().to_string_lossy().into(), "--out".into()];
    args.push(dir.to_string_lossy().into());
    for s in SET {
        args.extend(["--set".into(), s.to_string()]);
    }
    args.extend(extra.iter().map(|e| e.to_string()));
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run");
    assert!(out.status.success(), "cordon {args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn same_csvs(a: &Path, b: &Path) {
    for f in ["agents.csv", "mission.csv"] {
        let x = fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display()));
        let y = fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display()));
        assert!(x.len() > 1000, "{f} too small");
        assert!(x == y, "{f} differs: {} vs {}", a.display(), b.display());
    }
}

#[test]
fn one_thread_two_threads_and_226_processes_give_the_same_bits() {
    let _g = serial();
    let one = tmpdir("scale-1t");
    let two = tmpdir("scale-2t");
    let procs = tmpdir("scale-procs");
    run(&one, &["--inproc"]);
    run(&two, &["--inproc", "--threads", "2"]);
    same_csvs(&one, &two);
    let run_id = format!("scale-{}", std::process::id());
    run(&procs, &["--run-id", &run_id]);
    same_csvs(&one, &procs);
    let s: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(procs.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(s["processes"], 226);
    assert!(leftovers(&run_id).is_empty(), "iceoryx2 files left: {:?}", leftovers(&run_id));
    for d in [one, two, procs] {
        let _ = fs::remove_dir_all(d);
    }
}

#[test]
fn threads_only_with_inproc() {
    let d = tmpdir("scale-threads").join("run");
    let out = Command::new(bin("cordon"))
        .args(["run", &swarm().to_string_lossy(), "--threads", "2", "--out", &d.to_string_lossy()])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--threads"));
    assert!(!d.exists());
}
