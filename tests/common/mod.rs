//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Path of a workspace binary (tests live in target/<profile>/deps/).
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target dir");
    let p = dir.join(name);
    assert!(p.exists(), "{} is not built: run `cargo build --workspace` (cargo test --workspace does)", p.display());
    p
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn paper() -> PathBuf {
    root().join("scenarios/paper.toml")
}

/// A fresh temporary directory under target/ (kept for inspection on failure).
pub fn tmpdir(tag: &str) -> PathBuf {
    let d = root().join("target").join("e2e").join(format!("{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create temp dir");
    d
}

pub fn cordon(args: &[&str]) -> Output {
    Command::new(bin("cordon")).args(args).current_dir(root()).output().expect("run cordon")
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
