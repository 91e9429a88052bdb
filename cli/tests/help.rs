//! Every binary answers `--help` (this test also makes `cargo test --workspace` build
//! the binaries the end-to-end tests in the root `tests/` spawn).

use std::process::Command;

fn help(exe: &str) -> String {
    let out = Command::new(exe).arg("--help").output().expect("run --help");
    assert!(out.status.success(), "{exe} --help failed");
    String::from_utf8_lossy(&out.stdout).to_string()
}

#[test]
fn every_binary_has_help() {
    let cordon = help(env!("CARGO_BIN_EXE_cordon"));
    for cmd in ["run", "check", "sweep", "plot", "export", "clean", "bench"] {
        assert!(cordon.contains(cmd), "cordon --help lacks {cmd}: {cordon}");
    }
    assert!(help(env!("CARGO_BIN_EXE_cordon-world")).contains("--run-id"));
    assert!(help(env!("CARGO_BIN_EXE_cordon-coordinator")).contains("--run-id"));
    assert!(help(env!("CARGO_BIN_EXE_cordon-agent")).contains("--kind"));
    assert!(help(env!("CARGO_BIN_EXE_cordon-zoo")).contains("--mode"));
}
