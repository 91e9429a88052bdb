//! One run over two hosts, and over three (docs/hosts.md): `scripts/two-hosts.sh` makes two hosts on
//! this machine that share nothing but a Zenoh TCP session on 127.0.0.1 (the second
//! in its own mount namespace with private /dev/shm and /tmp). The run must equal the
//! single-host run byte for byte and leave no process and no file on either host; a
//! gateway that cannot reach its peer must stop within 5 s naming the endpoint. With
//! TLS and user/password authentication the run is the same bytes; a wrong password is
//! refused within 5 s; a foreign Zenoh peer's samples are dropped and counted.
//!
//! The tests that make a second host need root (`unshare --mount`, util-linux) and are
//! ignored unless asked for (`cargo test -- --include-ignored`, as `.ci/run` does as
//! root); asked for without root, unshare or openssl, they fail naming what is missing.
//! The checkout may be anywhere (under /tmp, in a path with spaces, read-only with the
//! target dir elsewhere): every host is given the binaries explicitly.

use cordon_testkit::{bin, gone, leftovers, paper, processes, root, same_bytes, serial, tmpdir};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const SEED: &str = "3";
/// Shorter than the paper's 1200 s, past the go (~350 s) and into the sweep.
const MAX_TIME: &str = "run.max_time=450";

/// What making a second host needs: root and `unshare` (a failed assertion says which).
fn needs_a_second_host() {
    // SAFETY: geteuid has no preconditions.
    let root = unsafe { libc::geteuid() == 0 };
    assert!(root, "needs root: the second host is made with `unshare --mount` (run the ignored tests as root)");
    let unshare = Command::new("unshare").arg("--version").output();
    assert!(
        unshare.is_ok_and(|o| o.status.success()),
        "needs unshare: install util-linux (apt-get install util-linux)"
    );
}

/// The TLS test makes its certificates with openssl.
fn needs_openssl() {
    let openssl = Command::new("openssl").arg("version").output();
    assert!(openssl.is_ok_and(|o| o.status.success()), "needs openssl: install it (apt-get install openssl)");
}

/// Every descendant of `pid` now.
fn descendants(pid: u32) -> Vec<u32> {
    let ps = processes();
    let mut out = vec![pid];
    let mut i = 0;
    while i < out.len() {
        let p = out[i];
        out.extend(ps.iter().filter(|q| q.ppid == p && !q.zombie).map(|q| q.pid));
        i += 1;
    }
    out.remove(0);
    out
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

/// The single-host run of the paper at [`SEED`] and [`MAX_TIME`], made once per test
/// binary (every two-host test compares with it).
fn one_host() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let one = tmpdir("hosts-one");
        let out = Command::new(bin("cordon"))
            .args(["run", &paper().to_string_lossy(), "--inproc", "--seed", SEED, "--force", "--set", MAX_TIME])
            .arg("--out")
            .arg(&one)
            .current_dir(root())
            .output()
            .expect("cordon run --inproc");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        one
    })
}

/// `scripts/two-hosts.sh` on the paper at [`SEED`] and [`MAX_TIME`] into `dir`, run id
/// `run_id`, on `port`, with `env` (CORDON_TLS, CORDON_AUTH, ...).
fn two_hosts(dir: &Path, run_id: &str, port: u16, env: &[(&str, &str)]) -> Child {
    let bin_dir = bin("cordon").parent().expect("bin dir").to_path_buf();
    Command::new("bash")
        .arg(root().join("scripts/two-hosts.sh"))
        .arg(paper())
        .arg(dir)
        .arg(SEED)
        .args(["--", "--set", MAX_TIME, "--run-id", run_id])
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_PORT", port.to_string())
        .envs(env.iter().copied())
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("two-hosts.sh")
}

/// Watches the processes under `script` until 41 agents and 2 gateways run (or 20 s);
/// returns every process seen and the most gateways seen at once.
fn watch_until_up(script: u32, seen: &mut Vec<u32>) -> usize {
    watch_until_up_with(script, seen, 2)
}

/// As [`watch_until_up`], until `want` gateways run.
fn watch_until_up_with(script: u32, seen: &mut Vec<u32>, want: usize) -> usize {
    let mut gateways = 0;
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(20) {
        for p in descendants(script) {
            if !seen.contains(&p) {
                seen.push(p);
            }
        }
        let ps = processes();
        gateways = gateways.max(ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-gateway").count());
        let agents = ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-agent").count();
        if agents == 41 && gateways == want {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    gateways
}

/// A two-host run: equal to one host byte for byte, nothing left on either host.
fn assert_equal_and_clean(child: Child, dir: &Path, run_id: &str, seen: &[u32], gateways: usize) -> String {
    assert_equal_and_clean_on(child, dir, run_id, seen, gateways, 2)
}

/// As [`assert_equal_and_clean`], over `hosts` hosts (a home and an away gateway for
/// each joining host).
fn assert_equal_and_clean_on(
    child: Child,
    dir: &Path,
    run_id: &str,
    seen: &[u32],
    gateways: usize,
    hosts: usize,
) -> String {
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "two-hosts.sh failed: {err}");
    assert_eq!(gateways, 2 * (hosts - 1), "a home and an away gateway for each joining host: {err}");
    for h in 2..=hosts {
        assert!(err.contains(&format!("host {h}: nothing left")), "host {h} left files: {err}");
    }
    assert!(!err.contains("Expired connection buffer"), "iceoryx2 discarded samples: {err}");
    same_bytes(one_host(), dir, &["agents.csv", "mission.csv"]);
    let alive: Vec<u32> = seen.iter().copied().filter(|&p| !gone(p)).collect();
    assert!(alive.is_empty(), "processes of the run survived it: {alive:?}");
    let left = leftovers(run_id);
    assert!(left.is_empty(), "host 1 left behind: {left:?}");
    err
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn two_hosts_equal_one_host_and_leave_nothing() {
    hosts_equal_one_host(2);
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn three_hosts_equal_one_host_and_leave_nothing() {
    // host 2: ugv:19..27, host 3: ugv:28..37 and uav:2 (the script's split for 3 hosts)
    hosts_equal_one_host(3);
}

/// `scripts/two-hosts.sh` with CORDON_HOSTS=`hosts`: the single-host bytes, a home and an
/// away gateway per joining host, nothing left on any host.
fn hosts_equal_one_host(hosts: usize) {
    needs_a_second_host();
    let _g = serial();
    one_host();
    let dir = tmpdir(&format!("hosts-{hosts}")).join("run");
    let run_id = format!("hosts{hosts}-{}", std::process::id());
    let child = two_hosts(&dir, &run_id, free_port(), &[("CORDON_HOSTS", &hosts.to_string())]);
    // every process of every host, seen while the run goes
    let mut seen = Vec::new();
    let gateways = watch_until_up_with(child.id(), &mut seen, 2 * (hosts - 1));
    assert_equal_and_clean_on(child, &dir, &run_id, &seen, gateways, hosts);
}

#[test]
#[ignore = "needs root, unshare (util-linux) and openssl"]
fn over_tls_with_a_password_two_hosts_equal_one_host() {
    needs_a_second_host();
    needs_openssl();
    let _g = serial();
    one_host();
    let two = tmpdir("hosts-tls").join("run");
    let run_id = format!("hosts-tls-{}", std::process::id());
    let child = two_hosts(&two, &run_id, free_port(), &[("CORDON_TLS", "1"), ("CORDON_AUTH", "1")]);
    let mut seen = Vec::new();
    let gateways = watch_until_up(child.id(), &mut seen);
    // both gateways on tls/, the password in no command line
    let cmdlines: Vec<String> = seen
        .iter()
        .filter_map(|p| std::fs::read(format!("/proc/{p}/cmdline")).ok())
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .filter(|c| c.contains("cordon-gateway"))
        .collect();
    assert!(cmdlines.iter().filter(|c| c.contains("tls/127.0.0.1")).count() >= 2, "{cmdlines:?}");
    assert!(cmdlines.iter().any(|c| c.contains("--password-file")), "{cmdlines:?}");
    assert_equal_and_clean(child, &two, &run_id, &seen, gateways);
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn a_foreign_zenoh_peer_is_dropped_counted_and_changes_nothing() {
    needs_a_second_host();
    let _g = serial();
    one_host();
    let two = tmpdir("hosts-rogue").join("run");
    let run_id = format!("hosts-rogue-{}", std::process::id());
    let port = free_port();
    let child = two_hosts(&two, &run_id, port, &[]);
    let mut seen = Vec::new();
    let gateways = watch_until_up(child.id(), &mut seen);
    // garbage, forged controls and `exiting` announcements on the run's keys, and a hello
    let rogue = Command::new(bin("cordon-gateway"))
        .args(["rogue", "--connect", &format!("tcp/127.0.0.1:{port}"), "--run-id", &run_id, "--for-s", "2"])
        .output()
        .expect("cordon-gateway rogue");
    let said = String::from_utf8_lossy(&rogue.stdout);
    assert!(rogue.status.success(), "{said} {}", String::from_utf8_lossy(&rogue.stderr));
    assert!(String::from_utf8_lossy(&rogue.stderr).contains("already joined"), "a second hello is refused");
    let err = assert_equal_and_clean(child, &two, &run_id, &seen, gateways);
    let s = cordon_testkit::summary(&two);
    let faults = s["faults"].as_array().cloned().unwrap_or_default();
    let counted: Vec<u64> = faults
        .iter()
        .filter(|f| f["who"] == "gateway")
        .filter_map(|f| f["what"].as_str()?.strip_prefix("dropped ")?.split(' ').next()?.parse().ok())
        .collect();
    assert!(counted.len() == 1 && counted[0] > 0, "the foreign samples in summary.json: {faults:?}; {err}");
    assert!(err.contains("from Zenoh peers other than the joined gateway"), "{err}");
}

#[test]
fn a_gateway_that_cannot_reach_its_peer_stops_within_5_s_naming_it() {
    let _g = serial();
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let start = Instant::now();
    let out = Command::new(bin("cordon"))
        .args(["join", &ep, "--agents", "ugv:0..3"])
        .current_dir(root())
        .output()
        .expect("cordon join");
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "joined nothing? {err}");
    assert!(took < Duration::from_secs(5), "took {took:?}: {err}");
    assert!(err.contains(&ep), "the message names the endpoint: {err}");
}

#[test]
fn bad_split_arguments_are_refused_with_exit_2() {
    let never = tmpdir("hosts-split").join("run");
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--listen", "tcp/127.0.0.1:1", "--remote", "ugv:40"])
        .arg("--out")
        .arg(&never)
        .current_dir(root())
        .output()
        .expect("cordon run");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--remote"));
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--listen", "tcp/127.0.0.1:1", "--remote", "ugv:30..37"])
        .args(["--set", "ugv.assignment=auction"])
        .arg("--out")
        .arg(&never)
        .current_dir(root())
        .output()
        .expect("cordon run");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("auction"));
    // more hosts: one --remote per --listen, no agent on two hosts, no endpoint twice
    for (args, names) in [
        (
            &["--listen", "tcp/127.0.0.1:1", "--remote", "ugv:30", "--listen", "tcp/127.0.0.1:2"][..],
            "2 endpoints and 1",
        ),
        (
            &[
                "--listen",
                "tcp/127.0.0.1:1",
                "--remote",
                "ugv:20..30",
                "--listen",
                "tcp/127.0.0.1:2",
                "--remote",
                "ugv:30..37",
            ][..],
            "ugv 30 is already on another host",
        ),
        (
            &["--listen", "tcp/127.0.0.1:1", "--remote", "ugv:20", "--listen", "tcp/127.0.0.1:1", "--remote", "ugv:21"]
                [..],
            "given twice",
        ),
    ] {
        let out = Command::new(bin("cordon"))
            .args(["run", &paper().to_string_lossy()])
            .args(args)
            .arg("--out")
            .arg(&never)
            .current_dir(root())
            .output()
            .expect("cordon run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(names), "{args:?}: {err}");
    }
    assert!(!never.exists(), "a refused run wrote its directory");
    let out = Command::new(bin("cordon")).args(["join", "udp/x", "--agents", "ugv:0"]).output().expect("join");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `/proc/PID/cmdline` holds `word` as one argument.
fn cmdline_has(pid: u32, word: &str) -> bool {
    std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| c.split(|b| *b == 0).any(|a| a == word.as_bytes()))
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn a_killed_gateway_makes_its_agents_lost_and_spares_take_their_points() {
    killed_gateway(2, "ugv:30..37", "ugv:30..37", 51);
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn over_three_hosts_a_killed_gateway_loses_only_its_own_hosts_agents() {
    // host 2 keeps ugv 20..29 going; host 3's gateway dies
    killed_gateway(3, "ugv:20..29;ugv:30..37", "ugv:30..37", 51);
}

/// `hosts` hosts (CORDON_REMOTE `remote`), 48 UGVs (10 spares); once everyone runs, the
/// away gateway of the host with `--agents killed` is SIGKILLed: exactly ugv 30..37 are
/// lost, spares take their points, the mission goes on to its end, nothing is left on
/// any host. `procs`: the agents of all hosts.
fn killed_gateway(hosts: usize, remote: &str, killed: &str, procs: usize) {
    needs_a_second_host();
    let _g = serial();
    let dir = tmpdir(&format!("hosts-kill{hosts}")).join("run");
    let run_id = format!("hosts-kill{hosts}-{}", std::process::id());
    let bin_dir = bin("cordon").parent().expect("bin dir").to_path_buf();
    let child = Command::new("bash")
        .arg(root().join("scripts/two-hosts.sh"))
        .arg(paper())
        .arg(&dir)
        .arg("2")
        .args(["--", "--set", "ugv.count=48", "--set", "run.max_time=300", "--run-id", &run_id])
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_PORT", free_port().to_string())
        .env("CORDON_HOSTS", hosts.to_string())
        .env("CORDON_REMOTE", remote)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("two-hosts.sh");
    let script = child.id();
    let start = Instant::now();
    let mut seen: Vec<u32> = Vec::new();
    let away = loop {
        seen.extend(descendants(script).into_iter().filter(|p| !seen.contains(p)).collect::<Vec<_>>());
        let ps = processes();
        let agents = ps.iter().filter(|p| seen.contains(&p.pid) && p.comm == "cordon-agent").count();
        let away = ps.iter().find(|p| {
            seen.contains(&p.pid)
                && p.comm == "cordon-gateway"
                && cmdline_has(p.pid, "join")
                && cmdline_has(p.pid, killed)
        });
        if let (true, Some(g)) = (agents == procs, away) {
            break g.pid;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "the run never came up");
        std::thread::sleep(Duration::from_millis(20));
    };
    // well into the tick loop (the assignment is done), then that host's gateway dies
    std::thread::sleep(Duration::from_secs(4));
    // SAFETY: signalling a process of this test's run, by pid.
    unsafe { libc::kill(away as i32, libc::SIGKILL) };
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the run did not go on: {err}");
    let s = cordon_testkit::summary(&dir);
    let faults = s["faults"].as_array().cloned().unwrap_or_default();
    let lost: Vec<_> =
        faults.iter().filter(|f| f["what"].as_str().unwrap_or("").contains("died")).map(|f| f["who"].clone()).collect();
    assert_eq!(lost.len(), 8, "ugv 30..37 lost: {faults:?}");
    assert!(lost.iter().all(|w| w.as_str().is_some_and(|w| ("ugv 30"..="ugv 37").contains(&w))), "{lost:?}");
    assert_eq!(s["fence_complete"], true, "spares took the points: {faults:?}");
    // the lost ones that held a guard point gave it to a spare (the others were spares)
    let reassigned = faults.iter().filter(|f| f["action"].as_str().unwrap_or("").contains("reassigned to ugv")).count();
    assert!(reassigned >= 1, "{faults:?}");
    assert_eq!(s["ticks"], 6000, "the mission went on to its end");
    for h in 2..=hosts {
        assert!(err.contains(&format!("host {h}: nothing left")), "host {h} left files: {err}");
    }
    assert!(!err.contains("Expired connection buffer"), "iceoryx2 discarded samples: {err}");
    let alive: Vec<u32> = seen.iter().copied().filter(|&p| !gone(p)).collect();
    assert!(alive.is_empty(), "processes of the run survived it: {alive:?}");
    assert!(leftovers(&run_id).is_empty(), "host 1 left files");
}

/// `cordon ARGS` in the workspace root: (exit code, stderr).
fn cordon_err(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(bin("cordon")).args(args).current_dir(root()).output().expect("cordon");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_security_flags_are_refused_with_exit_2_naming_the_flag_and_the_file() {
    let paper = paper().to_string_lossy().into_owned();
    let dir = tmpdir("hosts-flags");
    let never = dir.join("run").to_string_lossy().into_owned();
    let run = |extra: &[&str]| {
        let mut a = vec!["run", &paper, "--out", &never, "--listen", "tls/127.0.0.1:1", "--remote", "ugv:30..37"];
        a.extend_from_slice(extra);
        cordon_err(&a)
    };
    let (code, err) = run(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--tls-cert FILE and --tls-key FILE"), "{err}");
    let (code, err) = run(&["--tls-cert", "/nonexistent/host.pem", "--tls-key", "/nonexistent/host.key"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--tls-cert /nonexistent/host.pem: cannot read"), "{err}");
    let empty = dir.join("users.txt");
    std::fs::write(&empty, "\n").expect("write");
    let (code, err) = cordon_err(&[
        "run",
        &paper,
        "--out",
        &never,
        "--listen",
        "tcp/127.0.0.1:1",
        "--remote",
        "ugv:30..37",
        "--auth-file",
        &empty.to_string_lossy(),
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--auth-file") && err.contains("users.txt"), "{err}");
    let (code, err) = cordon_err(&["join", "tls/127.0.0.1:1", "--agents", "ugv:0"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--tls-ca FILE"), "{err}");
    let (code, err) = cordon_err(&[
        "join",
        "tcp/127.0.0.1:1",
        "--agents",
        "ugv:0",
        "--user",
        "u",
        "--password-file",
        "/nonexistent/pw",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--password-file /nonexistent/pw: cannot read"), "{err}");
    assert!(!dir.join("run").exists(), "a refused run wrote its directory");
}

#[test]
fn a_wrong_password_is_refused_within_5_s_naming_the_endpoint() {
    let _g = serial();
    let dir = tmpdir("hosts-password");
    let (users, wrong) = (dir.join("users.txt"), dir.join("wrong.txt"));
    std::fs::write(&users, "host2:the-right-one\n").expect("write");
    std::fs::write(&wrong, "not-the-right-one\n").expect("write");
    let port = free_port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let mut home = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--listen", &ep, "--remote", "ugv:19..37,uav:2", "--force"])
        .arg("--auth-file")
        .arg(&users)
        .arg("--out")
        .arg(dir.join("run"))
        .args(["--run-id", &format!("hosts-pw-{}", std::process::id())])
        // the run ends by itself soon after (its remote agents never come)
        .args(["--ready-timeout-s", "8"])
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("cordon run --listen");
    // the first host's gateway listens
    let start = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(start.elapsed() < Duration::from_secs(20), "the first host never listened");
        std::thread::sleep(Duration::from_millis(50));
    }
    let start = Instant::now();
    let out = Command::new(bin("cordon"))
        .args(["join", &ep, "--agents", "ugv:19..37,uav:2", "--user", "host2", "--password-file"])
        .arg(&wrong)
        .current_dir(root())
        .output()
        .expect("cordon join");
    let took = start.elapsed();
    let _ = home.wait();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(took < Duration::from_secs(5), "took {took:?}: {err}");
    assert!(err.contains(&ep), "the message names the endpoint: {err}");
    assert!(err.contains("authentication failed"), "{err}");
}

#[test]
#[ignore = "needs root and unshare (util-linux)"]
fn each_hosts_share_started_by_hand_with_launch_sh_equals_one_host() {
    needs_a_second_host();
    let _g = serial();
    let one = tmpdir("hosts-hand-one");
    let out = Command::new(bin("cordon"))
        .args(["run", &paper().to_string_lossy(), "--inproc", "--seed", SEED, "--force", "--out"])
        .arg(&one)
        .current_dir(root())
        .output()
        .expect("cordon run --inproc");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let two = tmpdir("hosts-hand").join("run");
    let bin_dir = bin("cordon").parent().expect("bin dir").to_path_buf();
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let remote = "ugv:19..37,uav:2";
    let host1 = Command::new("bash")
        .arg(root().join("scripts/launch.sh"))
        .arg(paper())
        .arg(SEED)
        .env("CORDON_BIN", &bin_dir)
        .env("CORDON_OUT", &two)
        .env("CORDON_LISTEN", &ep)
        .env("CORDON_REMOTE", remote)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("launch.sh, host 1");
    // host 2: private /dev/shm and /tmp, given the binaries and the scripts, its share by
    // hand; what is left there is listed
    let host2 = Command::new("bash")
        .arg(root().join("scripts/private-host.sh"))
        .arg("2")
        .arg("--give")
        .arg(given("bin", &bin_dir))
        .arg("--give")
        .arg(given("scripts", &root().join("scripts")))
        .args(["--", "bash", "/tmp/.given/scripts/launch.sh", "--join", &ep, remote])
        .env("CORDON_BIN", "/tmp/.given/bin")
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("launch.sh --join, host 2");
    let (o1, o2) = (host1.wait_with_output().expect("host 1"), host2.wait_with_output().expect("host 2"));
    assert!(o1.status.success(), "host 1: {}", String::from_utf8_lossy(&o1.stderr));
    let err2 = String::from_utf8_lossy(&o2.stderr);
    assert!(o2.status.success(), "host 2: {err2}");
    assert!(err2.contains("host 2: nothing left"), "host 2 left files: {err2}");
    assert!(String::from_utf8_lossy(&o2.stdout).contains("gateway and 20 agents done"));
    same_bytes(&one, &two, &["agents.csv", "mission.csv"]);
}

/// `NAME=DIR`, an argument of `scripts/private-host.sh --give`.
fn given(name: &str, dir: &Path) -> std::ffi::OsString {
    let mut a = std::ffi::OsString::from(format!("{name}="));
    a.push(dir);
    a
}
