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
