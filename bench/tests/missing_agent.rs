//! `collect` names the agent that never answers, after the deadline, without
//! hanging; `wait_ready` names it too; a killed agent is found by
//! `cleanup_dead_nodes`; `remove_run` leaves nothing behind.

use std::os::unix::process::CommandExt;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use cordon_bus::{
    cleanup_dead_nodes, list_nodes, remove_run, run_leftovers, BusSpec, FrameHeader, VehicleState, WakeStrategy,
    WorldPort,
};

const BENCH: &str = env!("CARGO_BIN_EXE_cordon-busbench");
const N: u32 = 4;

fn spawn_agent(run: &str, strategy: WakeStrategy, id: u32) -> Child {
    let mut cmd = Command::new(BENCH);
    cmd.args(["child", "agent", "--run", run, "--agents", &N.to_string()])
        .args(["--strategy", strategy.as_str(), "--id", &id.to_string(), "--math-iters", "10"])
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
    // SAFETY: our own child, by pid.
    unsafe { libc::kill(c.id() as i32, libc::SIGKILL) };
    let _ = c.wait();
    false
}

fn frame(tick: u64) -> (FrameHeader, Vec<VehicleState>) {
    let h = FrameHeader { tick, n_ugv: 2, n_uav: 2, ..Default::default() };
    let v = (0..N).map(|i| VehicleState { pos: [tick as f64 + i as f64, 0.0], ..Default::default() }).collect();
    (h, v)
}

fn missing_agent(strategy: WakeStrategy) {
    let run = format!("tm{}{}", strategy.as_str(), std::process::id());
    let spec = BusSpec::new(&run, 2, 2, strategy).unwrap();
    let mut world = WorldPort::new(&spec).unwrap();
    // Agent 1 is never started.
    let mut agents: Vec<(u32, Child)> = [0, 2, 3].into_iter().map(|id| (id, spawn_agent(&run, strategy, id))).collect();

    // wait_ready returns at its deadline with the missing ones named; poll in
    // short rounds until the three started agents are up (slow on a busy host).
    let end = Instant::now() + Duration::from_secs(30);
    let report = loop {
        let t = Instant::now();
        let r = world.wait_ready(false, t + Duration::from_millis(300)).unwrap();
        assert!(t.elapsed() < Duration::from_secs(3), "wait_ready overran its deadline");
        if r.missing_agents == [1] || Instant::now() > end {
            break r;
        }
    };
    assert_eq!(report.missing_agents, vec![1], "{report}");
    assert!(!report.all_ready());

    let alive = vec![true; N as usize];
    for tick in 0..3 {
        let (h, v) = frame(tick);
        world.publish_frame(&h, &v).unwrap();
        let t0 = Instant::now();
        let c = world.collect(tick, &alive, false, t0 + Duration::from_millis(300)).unwrap();
        let waited = t0.elapsed();
        assert_eq!(c.missing, vec![1], "tick {tick}: {c:?}");
        assert!(!c.complete());
        assert!(waited >= Duration::from_millis(300), "returned early: {waited:?}");
        assert!(waited < Duration::from_secs(5), "hung: {waited:?}");
        for id in [0usize, 2, 3] {
            assert_eq!(c.controls[id], Some([2.0 * (tick as f64 + id as f64), 0.0]), "tick {tick} id {id}");
        }
        assert_eq!(c.controls[1], None);
    }

    // Without agent 1 in the expectation, the tick completes at once.
    let mut alive = alive;
    alive[1] = false;
    let (h, v) = frame(3);
    world.publish_frame(&h, &v).unwrap();
    let t0 = Instant::now();
    let c = world.collect(3, &alive, false, t0 + Duration::from_secs(5)).unwrap();
    assert!(c.complete(), "{c:?}");
    assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());

    // Kill agent 3: it is reported dead by name, and cleaned.
    let (_, victim) = agents.iter_mut().find(|(id, _)| *id == 3).unwrap();
    // SAFETY: our own child, by pid.
    unsafe { libc::kill(victim.id() as i32, libc::SIGKILL) };
    let _ = victim.wait();
    let dead = cleanup_dead_nodes(&spec.run).unwrap();
    assert!(dead.iter().any(|d| d.node.agent_id() == Some(3) && d.cleaned), "{dead:?}");
    assert!(list_nodes(&spec.run).unwrap().iter().all(|n| n.alive));

    // The run is alive: remove_run refuses and names the processes.
    match remove_run(&spec.run) {
        Err(cordon_bus::BusError::RunStillAlive { pids, .. }) => {
            assert!(pids.contains(&std::process::id()), "{pids:?}")
        }
        other => panic!("remove_run on a live run: {other:?}"),
    }

    world.publish_stop(4, 0.0).unwrap();
    for (id, c) in agents.iter_mut() {
        if *id != 3 {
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
