//! The wall clock (`cordon run --clock real`, docs/realtime.md): a short run completes
//! with every command's age recorded and plausible, an agent made slow is stale and
//! stopped, the delay knob leaves the lockstep's bytes alone, and bad clock flags are
//! refused with exit code 2.

use cordon_testkit::{cordon, paper, same_bytes, serial, summary, tmpdir};
use std::collections::BTreeMap;
use std::path::Path;

/// Per vehicle ("ugv3"): every age in ticks of `command_age.csv`, and its stale rows.
fn ages(dir: &Path) -> BTreeMap<String, (Vec<u64>, u64)> {
    let text = std::fs::read_to_string(dir.join("command_age.csv")).expect("command_age.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("tick,id,kind,frame_tick,age_ticks,age_us,stale"));
    let mut by: BTreeMap<String, (Vec<u64>, u64)> = BTreeMap::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 7, "{l}");
        let e = by.entry(format!("{}{}", f[2], f[1])).or_default();
        let (tick, frame): (u64, u64) = (f[0].parse().expect("tick"), f[3].parse().expect("frame_tick"));
        let age: u64 = f[4].parse().expect("age_ticks");
        assert!(frame <= tick && age == tick - frame, "{l}");
        let _: u64 = f[5].parse().expect("age_us");
        e.0.push(age);
        e.1 += u64::from(f[6] == "1");
    }
    by
}

fn median(v: &[u64]) -> u64 {
    let mut v = v.to_vec();
    v.sort_unstable();
    v[v.len() / 2]
}

#[test]
fn a_short_real_time_run_records_ages_and_a_slow_agent_goes_stale() {
    let _g = serial();
    let dir = tmpdir("rt-slow");
    let d = dir.to_string_lossy();
    // 20 s of mission at x4 (5 s of wall time); ugv 3 needs 200 ms a step: 16 ticks. An odd
    // fleet number: the other core slot than ugv 0, the leader of its own (with it, ugv 0
    // once threw away the globals that came ahead and skipped every frame after)
    let out = cordon(&[
        "run",
        &paper().to_string_lossy(),
        "--out",
        &d,
        "--clock",
        "real",
        "--speed",
        "4",
        "--set",
        "run.max_time=20",
        "--fault",
        "ugv:3:slow:200000",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = summary(&dir);
    let rt = &s["realtime"];
    assert_eq!(rt["speed"].as_f64(), Some(4.0));
    assert_eq!(rt["period_us"].as_f64(), Some(12_500.0));
    let ticks = rt["ticks"].as_u64().expect("ticks");
    assert_eq!(ticks + 1, s["ticks"].as_u64().expect("summary ticks"), "every tick after tick 0 on the wall clock");
    let achieved = rt["achieved_speed"].as_f64().expect("achieved_speed");
    assert!(achieved > 2.0 && achieved < 4.4, "achieved x{achieved} of x4");
    assert!(s.get("tick_latency_us").is_none(), "no lockstep latency on the wall clock");
    let by = ages(&dir);
    assert_eq!(by.len(), 41, "every vehicle, every tick");
    assert!(by.values().all(|(a, _)| a.len() as u64 == ticks));
    assert_eq!(s["faults"].as_array().map(Vec::len), Some(0), "no vehicle lost: {}", s["faults"]);
    let (slow, slow_stale) = &by["ugv3"];
    assert!(median(slow) >= 10, "ugv 3 sleeps 200 ms a step of 12.5 ms: median age {}", median(slow));
    assert!(*slow_stale as f64 > 0.5 * ticks as f64, "ugv 3 stale on {slow_stale} of {ticks} ticks");
    let stale = rt["stale"].as_u64().expect("stale");
    assert!(stale >= *slow_stale && rt["stale_vehicles"].as_u64() >= Some(1));
    for (who, (a, _)) in &by {
        if who != "ugv3" {
            // the others keep up: one slow agent holds no one back
            assert!(median(a) <= 2, "{who}: median age {} ticks (the slow agent's {})", median(a), median(slow));
        }
    }
    let p99 = rt["age_ticks"]["p99"].as_f64().expect("p99");
    assert!(p99 >= 10.0, "the slow agent is in the p99: {p99}");
}

#[test]
fn the_compute_delay_costs_the_lockstep_only_wall_time() {
    let _g = serial();
    let (a, b) = (tmpdir("rt-nodelay"), tmpdir("rt-delay"));
    for (dir, delay) in [(&a, "0"), (&b, "2000")] {
        let d = dir.to_string_lossy();
        let set = format!("comm.compute_delay_us={delay}");
        let out = cordon(&["run", &paper().to_string_lossy(), "--out", &d, "--set", "run.max_time=15", "--set", &set]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    same_bytes(&a, &b, &["agents.csv"]);
    let mission = |d: &Path| std::fs::read(d.join("mission.csv")).expect("mission.csv");
    assert!(mission(&a) == mission(&b), "mission.csv differs");
    let lat = |d: &Path| summary(d)["tick_latency_us"]["p50"].as_f64().expect("tick latency");
    assert!(lat(&b) > 2000.0 && lat(&b) > lat(&a), "2 ms in every agent: tick p50 {} vs {}", lat(&b), lat(&a));
    assert!(!b.join("command_age.csv").exists(), "no ages in lockstep");
}

#[test]
fn bad_clock_flags_are_refused_with_exit_2() {
    let dir = tmpdir("rt-bad");
    let d = dir.join("run");
    let d = d.to_string_lossy();
    let p = paper();
    let p = p.to_string_lossy();
    for (args, says) in [
        (vec!["--clock", "wall"], "--clock \"wall\": allowed lockstep or real"),
        (vec!["--clock", "real", "--speed", "0"], "--speed 0: allowed (0, 100000]"),
        (vec!["--clock", "real", "--stale-ticks", "0"], "--stale-ticks 0: allowed [1, 1000]"),
        (vec!["--speed", "4"], "only with --clock real"),
        (vec!["--clock", "real", "--inproc"], "not with --inproc"),
        (vec!["--set", "comm.compute_delay_us=-1"], "comm.compute_delay_us"),
    ] {
        let mut all = vec!["run", &p, "--out", &d];
        all.extend(args.iter().copied());
        let out = cordon(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!dir.join("run").exists(), "nothing written for {args:?}");
    }
}
