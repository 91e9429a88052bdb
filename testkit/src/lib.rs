//! # cordon-testkit
//!
//! What the end-to-end tests (the root `tests/`, `bench/tests/`) share: where the
//! binaries and scenarios are, temporary directories, a run's `summary.json`, the
//! iceoryx2 files a run left behind, the processes of /proc, and one lock that keeps
//! multi-process tests of one test binary from running at once on a 2-core machine.
//! A dev-dependency only.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Mutex, MutexGuard};

/// `target/<profile>/` of this test executable (tests live in target/<profile>/deps/),
/// wherever the target dir is (`CARGO_TARGET_DIR`).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent().and_then(Path::parent).expect("target dir").to_path_buf()
}

/// Path of a workspace binary.
pub fn bin(name: &str) -> PathBuf {
    let p = profile_dir().join(name);
    assert!(p.exists(), "{} is not built: run `cargo build --workspace` (cargo test --workspace does)", p.display());
    p
}

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace holds testkit/").to_path_buf()
}

/// `scenarios/paper.toml`.
pub fn paper() -> PathBuf {
    root().join("scenarios/paper.toml")
}

/// A fresh temporary directory of this test process, `e2e/<tag>-<pid>` in the target dir
/// (kept for inspection on failure). Tests write only there: never into the checkout,
/// which may be read-only, and never into its `runs/`, which may hold a user's runs.
pub fn tmpdir(tag: &str) -> PathBuf {
    let target = profile_dir().parent().expect("the target dir holds target/<profile>").to_path_buf();
    let d = target.join("e2e").join(format!("{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// `cordon ARGS...` in the workspace root, to the end.
pub fn cordon(args: &[&str]) -> Output {
    Command::new(bin("cordon")).args(args).current_dir(root()).output().expect("run cordon")
}

/// Asserts that each of `files` is the same bytes in run directories `a` and `b` (and
/// more than 10 kB: a real run's, not an empty file).
pub fn same_bytes(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let x = std::fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display()));
        let y = std::fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display()));
        assert!(x.len() > 10_000, "{f} too small");
        assert!(x == y, "{f} differs: {} vs {}", a.display(), b.display());
    }
}

/// `summary.json` of a run directory.
pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json")).expect("json")
}

/// Every entry under /dev/shm and /tmp/iceoryx2 whose path contains `needle` (a run id).
pub fn leftovers(needle: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![PathBuf::from("/dev/shm"), PathBuf::from("/tmp/iceoryx2")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p.clone());
            }
            if p.to_string_lossy().contains(needle) {
                out.push(p);
            }
        }
    }
    out
}

/// One process of /proc.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Proc {
    pub pid: u32,
    pub ppid: u32,
    /// The name (`comm`, at most 15 characters: `cordon-coordina`).
    pub comm: String,
    /// Zombie: dead, not reaped yet.
    pub zombie: bool,
}

/// What /proc/PID/stat says of `pid` (None: no such process).
pub fn process(pid: u32) -> Option<Proc> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let (l, r) = (stat.find('(')?, stat.rfind(')')?);
    let mut rest = stat.get(r + 2..)?.split_whitespace();
    let state = rest.next()?;
    let ppid = rest.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    Some(Proc { pid, ppid, comm: stat[l + 1..r].to_string(), zombie: state == "Z" })
}

/// Every process of the machine.
pub fn processes() -> Vec<Proc> {
    let pids = std::fs::read_dir("/proc").into_iter().flatten().flatten();
    pids.filter_map(|e| e.file_name().to_string_lossy().parse().ok()).filter_map(process).collect()
}

/// The living (not zombie) children of `pid`: (pid, comm).
pub fn children(pid: u32) -> Vec<(u32, String)> {
    processes().into_iter().filter(|p| p.ppid == pid && !p.zombie).map(|p| (p.pid, p.comm)).collect()
}

/// Whether `pid` is gone or a zombie.
pub fn gone(pid: u32) -> bool {
    process(pid).is_none_or(|p| p.zombie)
}

static SERIAL: Mutex<()> = Mutex::new(());

/// Multi-process tests share 2 cores: hold this for the whole test, one at a time
/// (per test binary; cargo runs the test binaries one after another).
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}
