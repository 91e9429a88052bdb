//! `cordon-bench scale` in a tiny configuration, end to end (the real binary and its
//! child process): the JSON has exactly the documented fields, and they are sane. No
//! timing thresholds.

use cordon_testkit::{root, tmpdir};
use std::process::Command;

const BENCH: &str = env!("CARGO_BIN_EXE_cordon-bench");

const FIELDS: [&str; 10] = [
    "mode",
    "vehicles",
    "ticks",
    "ticks_per_s",
    "us_per_vehicle_tick",
    "tick_p50_us",
    "tick_p99_us",
    "startup_s",
    "peak_rss_mb",
    "assignment_ms",
];

#[test]
fn tiny_scale_run_prints_sane_json() {
    let scenario = root().join("scenarios/swarm-1k.toml");
    let out = Command::new(BENCH)
        .args(["scale", "--sizes", "60", "--procs", "0", "--ticks", "20", "--json", "--timeout-s", "60"])
        .arg("--scenario")
        .arg(&scenario)
        // whatever it writes, never into the checkout
        .current_dir(tmpdir("bench-scale"))
        .output()
        .expect("run cordon-bench");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let rows = v.as_array().expect("an array");
    assert_eq!(rows.len(), 1, "{v}");
    let r = rows[0].as_object().expect("an object");
    let mut keys: Vec<&str> = r.keys().map(String::as_str).collect();
    keys.sort_unstable();
    let mut want = FIELDS.to_vec();
    want.sort_unstable();
    assert_eq!(keys, want);
    let f = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k} not a number: {v}"));
    assert_eq!(r["mode"], "inproc");
    assert_eq!(r["ticks"], 20);
    // 5 x 5 cells: 2 * 5 * 6 = 60 UGVs, one per guard point, and swarm-1k's 4 UAVs
    assert_eq!(r["vehicles"], 64);
    assert!(f("ticks_per_s") > 0.0);
    let per = 1e6 / (f("ticks_per_s") * 64.0);
    assert!((f("us_per_vehicle_tick") - per).abs() <= 1e-9 * per, "{v}");
    assert!(0.0 < f("tick_p50_us") && f("tick_p50_us") <= f("tick_p99_us"), "{v}");
    assert!(f("startup_s") >= 0.0 && f("assignment_ms") >= 0.0, "{v}");
    assert!(f("peak_rss_mb") > 1.0 && f("peak_rss_mb") < 4096.0, "{v}");
}

#[test]
fn bad_counts_are_bad_input() {
    let out = Command::new(BENCH).args(["scale", "--sizes", "ten"]).output().expect("run cordon-bench");
    assert_eq!(out.status.code(), Some(2));
    let out = Command::new(BENCH)
        .args(["scale", "--sizes", "60", "--procs", "0", "--ticks", "1"])
        .current_dir(root())
        .output()
        .expect("run cordon-bench");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}
