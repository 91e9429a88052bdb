//! Real multi-process locksteps through the `cordon-busbench` binary.

use std::path::Path;
use std::process::{Command, Output};

const BENCH: &str = env!("CARGO_BIN_EXE_cordon-busbench");

fn unique_run(tag: &str) -> String {
    format!("t{tag}{}", std::process::id())
}

fn bench(run: &str, extra: &[&str]) -> Output {
    Command::new(BENCH)
        .args(["--run", run, "--no-pingpong", "--warmup", "10"])
        .args(extra)
        .output()
        .expect("spawn cordon-busbench")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Every entry below /dev/shm and /tmp/iceoryx2 whose path contains `needle`.
fn entries_containing(needle: &str) -> Vec<String> {
    fn walk(dir: &Path, needle: &str, out: &mut Vec<String>) {
        let Ok(rd) = std::fs::read_dir(dir) else { return };
        for e in rd.flatten() {
            let p = e.path();
            if p.to_string_lossy().contains(needle) {
                out.push(p.display().to_string());
            }
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                walk(&p, needle, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(Path::new("/dev/shm"), needle, &mut out);
    walk(Path::new("/tmp/iceoryx2"), needle, &mut out);
    out
}

/// Checks the bench output: both strategies ok, no missing / wrong control, no leftover.
fn assert_clean_run(o: &Output, run: &str, strategies: &[&str], ticks: &str) {
    let out = text(o);
    assert!(o.status.success(), "{out}");
    for s in strategies {
        assert!(out.contains(&format!("[{s}] ok")), "{s} not ok:\n{out}");
        assert!(out.contains(&format!("[{s}] no leftovers")), "{s} left files behind:\n{out}");
        let row = out
            .lines()
            .find(|l| l.starts_with(s) && l.split_whitespace().count() == 10)
            .unwrap_or_else(|| panic!("no table row for {s}:\n{out}"));
        let cols: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cols[2], ticks, "ticks of {s}:\n{out}");
        assert_eq!(cols[8], "0", "missing controls of {s}:\n{out}");
        assert_eq!(cols[9], "0", "wrong controls of {s}:\n{out}");
    }
    assert!(!out.contains("MISSING"), "{out}");
    let left = entries_containing(run);
    assert!(left.is_empty(), "leftovers of {run}: {left:?}\n{out}");
}

#[test]
fn lockstep_8_agents_both_strategies() {
    let run = unique_run("ls");
    let o = bench(&run, &["--agents", "8", "--ticks", "300", "--strategy", "both"]);
    assert_clean_run(&o, &run, &["events", "futex"], "300");
}

#[test]
fn lockstep_with_coordinator_both_strategies() {
    let run = unique_run("lc");
    let o = bench(&run, &["--agents", "8", "--ticks", "200", "--strategy", "both", "--central"]);
    assert_clean_run(&o, &run, &["events", "futex"], "200");
}

#[test]
fn two_runs_in_parallel_do_not_interfere() {
    // Different salts: a control that crossed runs would be counted as `wrong`.
    let (a, b) = (unique_run("pa"), unique_run("pb"));
    let spawn = |run: &str, salt: &str| {
        Command::new(BENCH)
            .args(["--run", run, "--no-pingpong", "--warmup", "10", "--salt", salt])
            .args(["--agents", "8", "--ticks", "300", "--strategy", "both"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("spawn cordon-busbench")
    };
    let (ca, cb) = (spawn(&a, "11"), spawn(&b, "22"));
    let (oa, ob) = (ca.wait_with_output().unwrap(), cb.wait_with_output().unwrap());
    assert_clean_run(&oa, &a, &["events", "futex"], "300");
    assert_clean_run(&ob, &b, &["events", "futex"], "300");
}
