//! The latency benchmark in a tiny configuration: correctness of the result
//! (complete controls, sane ordered quantiles, a consistent hop breakdown), no
//! timing thresholds.

use cordon_bench::latency::{self, ChildLauncher, LatencyConfig, Quantiles, CSV_HEADER};
use cordon_bus::WakeStrategy;
use cordon_testkit::{leftovers, serial};

/// The children are `cordon-bench child ...`.
const BENCH: &str = env!("CARGO_BIN_EXE_cordon-bench");

fn assert_sane(what: &str, q: &Quantiles, n: usize) {
    assert_eq!(q.n, n, "{what}: samples {q:?}");
    assert!(q.is_ordered(), "{what}: quantiles not ordered {q:?}");
    assert!(q.min >= 0.0 && q.max.is_finite(), "{what}: {q:?}");
    assert!(q.min <= q.mean && q.mean <= q.max, "{what}: mean outside [min, max] {q:?}");
}

#[test]
fn tiny_latency_run_is_complete_and_consistent() {
    let _g = serial();
    let prefix = format!("tlat{}", std::process::id());
    let (n, ticks) = (4u32, 100u64);
    let cfg = LatencyConfig {
        agents: vec![n],
        strategies: vec![WakeStrategy::Futex],
        ticks: Some(ticks),
        warmup: Some(10),
        pingpong_iters: 50,
        launcher: Some(ChildLauncher::with_program(BENCH)),
        run_prefix: prefix.clone(),
        ..Default::default()
    };
    let rep = latency::run(&cfg).expect("latency::run");
    assert_eq!(rep.rows.len(), 1);
    let r = &rep.rows[0];
    assert_eq!(r.error, None, "{r:#?}");
    assert_eq!((r.agents, r.strategy, r.central, r.processes), (n, WakeStrategy::Futex, true, n + 2));
    assert_eq!(r.measured, ticks, "{r:#?}");
    assert_eq!((r.missing, r.wrong, r.globals_missing, r.leftovers), (0, 0, 0, 0), "{r:#?}");
    assert!(r.ok() && rep.all_ok(), "{r:#?}");
    assert!(r.startup_s > 0.0, "{r:#?}");
    assert!(rep.host.cores >= 1 && rep.math_iters >= 1);

    let t = ticks as usize;
    let h = &r.hops;
    assert_sane("tick", &r.tick, t);
    assert!(r.tick.min > 0.0, "{:?}", r.tick);
    for (what, q) in [
        ("publish", &h.publish),
        ("publish_cpu", &h.publish_cpu),
        ("collect_cpu", &h.collect_cpu),
        ("wake_first", &h.wake_first),
        ("wake_median", &h.wake_median),
        ("wake_last", &h.wake_last),
        ("agents_done", &h.agents_done),
        ("ctl_to_world", &h.ctl_to_world),
        ("coord_seen", &h.coord_seen),
        ("coord_pub", &h.coord_pub),
    ] {
        assert_sane(what, q, t);
    }
    // Every agent answered every measured tick.
    for (what, q) in [("globals_wait", &h.globals_wait), ("compute", &h.compute), ("ctl_publish", &h.ctl_publish)] {
        assert_sane(what, q, t * n as usize);
    }
    assert!(h.compute.min > 0.0, "the math takes time: {:?}", h.compute);
    assert_sane("inproc", &r.inproc, r.inproc.n);

    // Per tick: first <= median <= last wake-up <= agents done < tick, and
    // tick = agents done + last control -> world exactly; per-tick dominance
    // carries over to every quantile.
    for (lo, hi) in [(&h.wake_first, &h.wake_median), (&h.wake_median, &h.wake_last), (&h.wake_last, &h.agents_done)] {
        assert!(lo.p50 <= hi.p50 && lo.max <= hi.max && lo.min <= hi.min, "{lo:?} > {hi:?}");
    }
    assert!(h.agents_done.max < r.tick.max && h.agents_done.p50 < r.tick.p50, "{h:#?} {:?}", r.tick);
    let sum = h.agents_done.mean + h.ctl_to_world.mean;
    assert!((sum - r.tick.mean).abs() < 0.01, "tick mean {} != {sum}", r.tick.mean);
    assert!(h.coord_seen.p50 <= h.coord_pub.p50 && h.publish_cpu.min <= h.publish.max);

    // The floor: every pair measured (same core always, cross core with 2+ cores).
    let pairs = if rep.host.cores >= 2 { 4 } else { 2 };
    assert_eq!(rep.pingpong.len(), pairs, "{:?}", rep.pingpong);
    for p in &rep.pingpong {
        assert_sane(p.kind, &p.rtt, 50);
        assert!(p.rtt.min > 0.0);
    }

    // Output.
    let csv = rep.to_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 2, "{csv}");
    assert_eq!(lines[0], CSV_HEADER);
    assert!(lines[1].starts_with(&format!("{n},futex,1,{},", n + 2)), "{csv}");
    let md = rep.markdown();
    assert!(md.contains(&format!("{} cores (nproc)", rep.host.cores)) && md.contains(&rep.host.cpu_model), "{md}");
    assert!(md.contains("| 4 | futex | 100 |"), "{md}");

    let left = leftovers(&prefix);
    assert!(left.is_empty(), "leftovers: {left:?}");
}

#[test]
fn agent_lists_parse() {
    assert_eq!(latency::parse_agents("8,41, 128,512").unwrap(), vec![8, 41, 128, 512]);
    assert!(latency::parse_agents("8,0").is_err());
    assert!(latency::parse_agents("").is_err());
    assert!(latency::parse_agents("x").is_err());
    assert_eq!(latency::default_ticks(41), 5000);
    assert_eq!(latency::default_ticks(512), 1000);
}
