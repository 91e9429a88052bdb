//! `ugv.assignment = "auction"`: the UGV agent processes assign the guard points among
//! themselves over shared memory (no coordinator in the loop). The multi-process run
//! must reproduce the in-process auction byte for byte, stay within n * eps of the
//! Hungarian total, and leave nothing behind.

use cordon_testkit::{bin, leftovers, paper, root, serial, summary, tmpdir};
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;

const SEED: &str = "3";
/// `cordon_core::auction::EPS_M` (metres) times the 38 UGVs of the paper scenario.
const BOUND_M: f64 = 38.0 * cordon_core::auction::EPS_M;

/// `cordon run scenarios/paper.toml --seed 3 --set run.max_time=30.0 EXTRA...`; returns
/// stderr (the coordinator logs the auction's message count at info level) and the pid
/// of `cordon` (part of the run id).
fn run(dir: &Path, extra: &[&str]) -> (String, u32) {
    let mut args: Vec<String> = vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), SEED.into()];
    args.extend(["--out".into(), dir.to_string_lossy().into(), "--set".into(), "run.max_time=30.0".into()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    let child = Command::new(bin("cordon"))
        .args(&args)
        .env("RUST_LOG", "cordon_bus=info")
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run cordon");
    let pid = child.id();
    let out = child.wait_with_output().expect("wait for cordon");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "cordon {args:?} failed: {err}");
    (err, pid)
}

fn total(dir: &Path) -> f64 {
    summary(dir)["assignment_total_m"].as_f64().expect("assignment_total_m")
}

#[test]
fn multiprocess_auction_equals_inproc_and_is_within_n_eps_of_hungarian() {
    let _g = serial();
    let auction = ["--set", "ugv.assignment=auction"];
    let (inproc, multi, hung) = (tmpdir("auc-in"), tmpdir("auc-multi"), tmpdir("auc-hung"));
    run(&inproc, &[auction[0], auction[1], "--inproc"]);
    let t0 = Instant::now();
    let (log, pid) = run(&multi, &auction);
    let wall = t0.elapsed();
    run(&hung, &["--inproc"]);

    for (f, min) in [("agents.csv", 100_000), ("mission.csv", 2_000)] {
        let x = fs::read(inproc.join(f)).expect(f);
        let y = fs::read(multi.join(f)).expect(f);
        assert!(x.len() > min, "{f} too small: {} bytes", x.len());
        assert!(x == y, "{f} differs: {} vs {}", inproc.display(), multi.display());
    }
    let s = summary(&multi);
    assert_eq!((s["mode"].as_str(), s["processes"].as_u64()), (Some("multiprocess"), Some(43)));
    assert_eq!(summary(&inproc)["mode"], "inproc");

    let (a, h) = (total(&multi), total(&hung));
    assert_eq!(a, total(&inproc));
    assert!(a >= h - 1e-6 && a - h <= BOUND_M, "auction {a} m vs Hungarian {h} m (bound {BOUND_M} m)");

    // The coordinator relayed the agents' result and says what it cost.
    let line = log.lines().find(|l| l.contains("auction by the 38 UGV agents")).unwrap_or_else(|| panic!("{log}"));
    let number = |after: &str| -> u64 {
        let i = line.find(after).unwrap_or_else(|| panic!("{line}"));
        line[..i].split_whitespace().last().and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("{line}"))
    };
    let (rounds, bids, messages) = (number(" rounds"), number(" bids"), number(" messages"));
    assert!(rounds > 0 && bids >= 38 && messages == rounds * 38 + 38, "{line}");
    println!(
        "seed {SEED}: auction {a:.3} m, Hungarian {h:.3} m (+{:.3} m, bound {BOUND_M} m); \
         {rounds} rounds, {bids} bids, {messages} messages; multi-process run {:.2} s",
        a - h,
        wall.as_secs_f64()
    );
    // the run id is NAME-sSEED-PID: none of its iceoryx2 files (auction's included) remain
    let left = leftovers(&format!("-s{SEED}-{pid}."));
    assert!(left.is_empty(), "left behind: {left:?}");
}
