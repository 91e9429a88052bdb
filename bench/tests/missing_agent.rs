//! `wait_ready` names the agent that never came up, within its deadline; once it is up,
//! has answered and is killed, `collect` names it after the deadline without hanging; a killed agent is
//! found and cleaned by `cleanup_dead_nodes`; `remove_run` leaves nothing behind. The
//! agents are `cordon-bench child agent` processes, the world is this test.

use std::os::unix::process::CommandExt;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use cordon_bench::latency::child::synthetic_frame;
use cordon_bus::{cleanup_dead_nodes, list_nodes, remove_run, run_leftovers, BusSpec, WakeStrategy, WorldPort};
use cordon_core::frame::Frame;
use cordon_core::switching::Phase;
use cordon_testkit::serial;

const BENCH: &str = env!("CARGO_BIN_EXE_cordon-bench");
const N: u32 = 4;

fn spawn_agent(run: &str, strategy: WakeStrategy, id: u32) -> Child {
    let mut cmd = Command::new(BENCH);
    cmd.args(["child", "agent", "--run", run, "--agents", &N.to_string()])
        .args(["--strategy", strategy.as_str(), "--id", &id.to_string(), "--iters", "10"])
        .process_group(0);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    cmd.spawn().expect("spawn agent")
}

fn wait_exit(c: &mut Child, within: Duration) -> bool {
    let end = Instant::now() + within;
    while Instant::now() < end {
        if let Ok(Some(_)) = c.try_wait() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    kill(c);
    false
}

fn kill(c: &mut Child) {
    // SAFETY: our own child, by pid.
    unsafe { libc::kill(c.id() as i32, libc::SIGKILL) };
    let _ = c.wait();
}

/// Agent `n` of tick `t` sits at `(t + n, 0)` and answers `(2 (t + n), 0)`.
fn frame(spec: &BusSpec, tick: u64) -> Frame {
    let mut f = Frame { tick: 0, t: 0.0, phase: Phase::Assign, ugvs: Vec::new(), uavs: Vec::new() };
    synthetic_frame(&mut f, spec.shape.fleet, tick, 0);
    f
}

fn publish(world: &mut WorldPort, f: &Frame) {
    let pos: Vec<cordon_core::V2> = f.ugvs.iter().map(|v| v.pos).collect();
    world.publish_frame(f, &cordon_core::index::Grid::build(&pos, |_| true, 200.0)).unwrap();
}

/// Polls `wait_ready` in short rounds (each must keep its deadline) until `done` or 30 s.
fn wait_ready_until(world: &mut WorldPort, done: impl Fn(&cordon_bus::ReadyReport) -> bool) -> cordon_bus::ReadyReport {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let t = Instant::now();
        let r = world.wait_ready(false, t + Duration::from_millis(300)).unwrap();
        assert!(t.elapsed() < Duration::from_secs(3), "wait_ready overran its deadline");
        if done(&r) || Instant::now() > end {
            return r;
        }
    }
}

fn missing_agent(strategy: WakeStrategy) {
    let _g = serial();
    let run = format!("tm{}{}", strategy.as_str(), std::process::id());
    let spec = BusSpec::new(&run, 2, 2, 1, strategy).unwrap();
    let mut world = WorldPort::new(&spec).unwrap();
    // Agent 1 is not started yet.
    let mut agents: Vec<(u32, Child)> = [0, 2, 3].into_iter().map(|id| (id, spawn_agent(&run, strategy, id))).collect();

    // wait_ready returns at its deadline with the missing one named (slow on a busy host).
    let report = wait_ready_until(&mut world, |r| r.missing_agents == [1]);
    assert_eq!(report.missing_agents, vec![1], "{report}");
    assert!(!report.all_ready());

    // Agent 1 comes up (the world registers everyone and publishes the roster), answers
    // tick 0 like everyone (it is in its loop), then dies.
    agents.push((1, spawn_agent(&run, strategy, 1)));
    let report = wait_ready_until(&mut world, |r| r.all_ready());
    assert!(report.all_ready(), "{report}");
    let alive = vec![true; N as usize];
    publish(&mut world, &frame(&spec, 0));
    let c = world.collect(0, &alive, false, Instant::now() + Duration::from_secs(10)).unwrap();
    assert!(c.complete(), "{c:?}");
    let (_, one) = agents.iter_mut().find(|(id, _)| *id == 1).unwrap();
    kill(one);

    for tick in 1..4 {
        publish(&mut world, &frame(&spec, tick));
        let t0 = Instant::now();
        let c = world.collect(tick, &alive, false, t0 + Duration::from_millis(300)).unwrap();
        let waited = t0.elapsed();
        assert_eq!(c.missing, vec![1], "tick {tick}: {c:?}");
        assert!(!c.complete());
        assert!(waited >= Duration::from_millis(300), "returned early: {waited:?}");
        assert!(waited < Duration::from_secs(5), "hung: {waited:?}");
        for id in [0usize, 2, 3] {
            assert_eq!(
                c.controls[id].map(|c| c.value),
                Some([2.0 * (tick as f64 + id as f64), 0.0]),
                "tick {tick} id {id}"
            );
        }
        assert_eq!(c.controls[1], None);
    }

    // Without agent 1 in the expectation, the tick completes at once.
    let mut alive = alive;
    alive[1] = false;
    publish(&mut world, &frame(&spec, 4));
    let t0 = Instant::now();
    let c = world.collect(4, &alive, false, t0 + Duration::from_secs(5)).unwrap();
    assert!(c.complete(), "{c:?}");
    assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());

    // Kill agent 3: it is reported dead by name (like agent 1), and cleaned.
    let (_, victim) = agents.iter_mut().find(|(id, _)| *id == 3).unwrap();
    kill(victim);
    let dead = cleanup_dead_nodes(&spec.run).unwrap();
    for id in [1, 3] {
        assert!(dead.iter().any(|d| d.node.agent_id() == Some(id) && d.cleaned), "agent {id}: {dead:?}");
    }
    assert!(list_nodes(&spec.run).unwrap().iter().all(|n| n.alive));

    // The run is alive: remove_run refuses and names the processes.
    match remove_run(&spec.run) {
        Err(cordon_bus::BusError::RunStillAlive { pids, .. }) => {
            assert!(pids.contains(&std::process::id()), "{pids:?}")
        }
        other => panic!("remove_run on a live run: {other:?}"),
    }

    world.publish_stop(5, 0.0).unwrap();
    for (id, c) in agents.iter_mut() {
        if *id == 0 || *id == 2 {
            assert!(wait_exit(c, Duration::from_secs(5)), "agent {id} did not stop");
        }
    }
    drop(world);
    let report = remove_run(&spec.run).unwrap();
    assert!(report.dead_nodes.is_empty(), "{report:?}");
    assert!(run_leftovers(&spec.run).is_empty(), "{:?}", run_leftovers(&spec.run));
}

#[test]
fn missing_agent_events() {
    missing_agent(WakeStrategy::Events);
}

#[test]
fn missing_agent_futex() {
    missing_agent(WakeStrategy::Futex);
}
