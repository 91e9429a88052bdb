//! `cordon-gateway --help` (this test also makes `cargo test --workspace` build the binary
//! the end-to-end tests in the root `tests/hosts.rs` spawn: a package's binary is built for
//! its own integration tests only).

use std::process::Command;

#[test]
fn answers_help() {
    let out = Command::new(env!("CARGO_BIN_EXE_cordon-gateway")).arg("--help").output().expect("run --help");
    assert!(out.status.success(), "cordon-gateway --help failed");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("home") && text.contains("join"), "{text}");
}
