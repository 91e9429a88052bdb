//! `cordon-rogue --help` works (this test also makes `cargo test --workspace` build the
//! rogue that tests/rogue.rs spawns: cargo builds a package's binaries only for its own
//! integration tests).

use std::process::Command;

#[test]
fn the_rogue_has_help_for_every_topic() {
    let out = Command::new(env!("CARGO_BIN_EXE_cordon-rogue")).arg("--help").output().expect("run --help");
    assert!(out.status.success(), "cordon-rogue --help failed");
    let text = String::from_utf8_lossy(&out.stdout);
    for topic in ["frame", "globals", "control", "goals", "lifecycle"] {
        assert!(text.contains(topic), "cordon-rogue --help lacks {topic}: {text}");
    }
}
