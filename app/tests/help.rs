//! `cordon --help` lists every command (this test also makes `cargo test --workspace`
//! build the binary the end-to-end tests in the root `tests/` spawn).

use std::process::Command;

#[test]
fn cordon_has_help_for_every_command() {
    let out = Command::new(env!("CARGO_BIN_EXE_cordon")).arg("--help").output().expect("run --help");
    assert!(out.status.success(), "cordon --help failed");
    let text = String::from_utf8_lossy(&out.stdout);
    for cmd in ["run", "check", "sweep", "plot", "export", "clean", "bench"] {
        assert!(text.contains(cmd), "cordon --help lacks {cmd}: {text}");
    }
}
