//! Every vehicle its own process: `cordon run` (no --inproc) and scripts/launch.sh must
//! reproduce the in-process run byte for byte, leave no process and no iceoryx2 file.

use cordon_testkit::{bin, gone, leftovers, paper, processes, root, serial, tmpdir};
use std::fs;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SEED: &str = "3";

fn spawn_run(dir: &Path, extra: &[&str]) -> Child {
    let mut args: Vec<String> =
        vec!["run".into(), paper().to_string_lossy().into(), "--seed".into(), SEED.into(), "--out".into()];
    args.push(dir.to_string_lossy().into());
    args.extend(["--set".into(), "run.stop_on_detection=false".into()]);
    for e in extra {
        args.push(e.to_string());
    }
    Command::new(bin("cordon"))
        .args(&args)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cordon")
}

fn inproc(dir: &Path, extra: &[&str]) {
    let mut args: Vec<String> =
        vec!["run".into(), paper().to_string_lossy().into(), "--inproc".into(), "--seed".into(), SEED.into()];
    args.extend(["--out".into(), dir.to_string_lossy().into(), "--set".into(), "run.stop_on_detection=false".into()]);
    for e in extra {
        args.push(e.to_string());
    }
    let out = Command::new(bin("cordon")).args(&args).current_dir(root()).output().expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

fn finish(c: Child) -> String {
    let out = c.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "cordon run failed: {err}");
    String::from_utf8_lossy(&out.stdout).to_string()
}

fn same_csvs(a: &Path, b: &Path) {
    for f in ["agents.csv", "mission.csv"] {
        let x = fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display()));
        let y = fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display()));
        assert!(x.len() > 10_000, "{f} too small");
        assert!(x == y, "{f} differs: {} vs {}", a.display(), b.display());
    }
}

#[test]
fn multiprocess_equals_inproc_and_leaves_nothing() {
    let _g = serial();
    let a = tmpdir("mp-in");
    let b = tmpdir("mp-multi");
    inproc(&a, &[]);
    let child = spawn_run(&b, &[]);
    let pid = child.id();
    // While the run goes: 41 agent processes, children of this cordon run (their pids
    // kept: after the run they must be gone, not merely reparented).
    let start = Instant::now();
    let mut most = 0;
    let mut seen: Vec<u32> = Vec::new();
    while start.elapsed() < Duration::from_secs(30) {
        let ps = processes();
        let kids: Vec<_> = ps.iter().filter(|p| p.ppid == pid).collect();
        seen.extend(kids.iter().map(|p| p.pid).filter(|p| !seen.contains(p)).collect::<Vec<_>>());
        most = most.max(kids.iter().filter(|p| p.comm == "cordon-agent").count());
        if most == 41 && seen.len() >= 43 {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let stdout = finish(child);
    assert_eq!(most, 41, "expected 41 cordon-agent processes during the run");
    same_csvs(&a, &b);
    let s: serde_json::Value =
        serde_json::from_slice(&fs::read(b.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(s["mode"], "multiprocess");
    assert_eq!(s["processes"], 43);
    assert!(s["tick_latency_us"]["p50"].as_f64().unwrap_or(0.0) > 0.0);
    assert!(stdout.contains("43 processes"), "{stdout}");
    // Afterwards: none of the run's processes, no iceoryx2 file of the run.
    assert_eq!(seen.len(), 43, "world, coordinator and 41 agents seen during the run");
    let alive: Vec<u32> = seen.iter().copied().filter(|&p| !gone(p)).collect();
    assert!(alive.is_empty(), "processes of the run survived it: {alive:?}");
    let left = leftovers(&format!("-{pid}"));
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn multiprocess_local_nav_equals_inproc() {
    let _g = serial();
    let a = tmpdir("mpl-in");
    let b = tmpdir("mpl-multi");
    inproc(&a, &["--set", "comm.nav=\"local\""]);
    finish(spawn_run(&b, &["--set", "comm.nav=\"local\""]));
    same_csvs(&a, &b);
    // and local differs from central
    let c = tmpdir("mpl-central");
    inproc(&c, &[]);
    assert_ne!(fs::read(a.join("agents.csv")).ok(), fs::read(c.join("agents.csv")).ok());
}

#[test]
fn two_runs_at_once_equal_their_solo_runs() {
    let _g = serial();
    let a = tmpdir("two-a");
    let b = tmpdir("two-b");
    let sa = tmpdir("two-solo-a");
    let sb = tmpdir("two-solo-b");
    inproc(&sa, &[]);
    inproc(&sb, &["--set", "target.motion=\"evasive\""]);
    let ca = spawn_run(&a, &[]);
    let cb = spawn_run(&b, &["--set", "target.motion=\"evasive\""]);
    finish(ca);
    finish(cb);
    same_csvs(&a, &sa);
    same_csvs(&b, &sb);
}

#[test]
fn launch_script_equals_inproc() {
    let _g = serial();
    let a = tmpdir("ls-in");
    let b = tmpdir("ls-out");
    inproc(&a, &[]);
    // the script takes SCENARIO [SEED]; keep the whole mission with a scenario copy
    let scen = tmpdir("ls-scenario").join("paper-full.toml");
    let text =
        fs::read_to_string(paper()).expect("paper").replace("stop_on_detection = true", "stop_on_detection = false");
    fs::write(&scen, text).expect("write");
    let bin_dir = bin("cordon").parent().expect("dir").to_path_buf();
    let out = Command::new("bash")
        .arg(root().join("scripts/launch.sh"))
        .arg(&scen)
        .arg(SEED)
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_OUT", &b)
        .current_dir(root())
        .output()
        .expect("launch.sh");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // the scenario's name differs (file stem): compare the tick data only
    same_csvs(&a, &b);
}

/// The agents and the coordinator started 1.5 s before the world (a user's script in
/// another order): every agent's `ready` went out before the world subscribed to the
/// controls, which keep no history, so only its repeats reach the world (bus/src/lifecycle.rs).
/// The run must still come up, equal the in-process run and leave nothing.
#[test]
fn agents_started_before_the_world_are_seen_and_the_run_equals_inproc() {
    let _g = serial();
    let a = tmpdir("late-world-in");
    let b = tmpdir("late-world-multi");
    let short = ["--set", "run.max_time=120.0"];
    inproc(&a, &short);
    let scenario = tmpdir("late-world-scenario").join("resolved.toml");
    let p = paper().to_string_lossy().to_string();
    let r = scenario.to_string_lossy().to_string();
    let check = Command::new(bin("cordon"))
        .args(["check", &p, "--seed", SEED, "--set", "run.stop_on_detection=false", short[0], short[1]])
        .args(["--resolved", &r])
        .output()
        .expect("cordon check");
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    let run_id = format!("late-world-{}", std::process::id());
    let common = ["--run-id", &run_id, "--scenario", &r];
    let mut others: Vec<Child> = Vec::new();
    let quiet = |c: &mut Command| {
        c.stdout(Stdio::null()).stderr(Stdio::piped());
    };
    let mut coordinator = Command::new(bin("cordon-coordinator"));
    coordinator.args(common);
    quiet(&mut coordinator);
    others.push(coordinator.spawn().expect("coordinator"));
    for (kind, n) in [("ugv", 38), ("uav", 3)] {
        for i in 0..n {
            let mut agent = Command::new(bin("cordon-agent"));
            agent.args(common).args(["--kind", kind, "--id", &i.to_string()]);
            quiet(&mut agent);
            others.push(agent.spawn().expect("agent"));
        }
    }
    std::thread::sleep(Duration::from_millis(1500));
    let world = Command::new(bin("cordon-world"))
        .args(common)
        .args(["--out", &b.to_string_lossy(), "--ready-timeout-s", "15"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .expect("world");
    assert!(world.status.success(), "world: {}", String::from_utf8_lossy(&world.stderr));
    for c in others {
        let o = c.wait_with_output().expect("wait");
        assert!(o.status.success(), "a process failed: {}", String::from_utf8_lossy(&o.stderr));
    }
    same_csvs(&a, &b);
    let left = leftovers(&run_id);
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// A start from CSV files: every process gets the positions (the launcher hands them the
/// resolved scenario, which carries them), and the run equals the in-process one.
#[test]
fn multiprocess_from_start_files_equals_inproc() {
    let _g = serial();
    let d = tmpdir("mps-files");
    let ugv: String =
        (0..38).map(|i| format!("{},{}\n", 2500.0 + 250.0 * (i % 7) as f64, 250.0 * (i / 7) as f64)).collect();
    fs::write(d.join("depot.csv"), format!("x,y\n{ugv}")).expect("csv");
    fs::write(d.join("uav.csv"), "x,y,vx,vy\n-200,-4000,0,10\n0,-4000,0,10\n200,-4000,0,10\n").expect("csv");
    let sets = [
        "--set".to_string(),
        format!("ugv.init_file={}", d.join("depot.csv").display()),
        "--set".to_string(),
        format!("uav.init_file={}", d.join("uav.csv").display()),
        "--set".to_string(),
        "run.max_time=150".to_string(),
    ];
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (a, b) = (tmpdir("mps-in"), tmpdir("mps-multi"));
    inproc(&a, &sets);
    finish(spawn_run(&b, &sets));
    same_csvs(&a, &b);
}
