//! `cordon-coordinator --help` (this test also makes `cargo test --workspace` build the binary
//! the end-to-end tests in the root `tests/` spawn).

use std::process::Command;

#[test]
fn answers_help() {
    let out = Command::new(env!("CARGO_BIN_EXE_cordon-coordinator")).arg("--help").output().expect("run --help");
    assert!(out.status.success(), "cordon-coordinator --help failed");
    assert!(String::from_utf8_lossy(&out.stdout).contains("--run-id"));
}
