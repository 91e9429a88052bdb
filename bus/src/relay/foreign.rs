//! The home gateway's report of foreign samples: how many samples on the run's Zenoh
//! keys it dropped because they came from a peer other than the joined gateway
//! (docs/hosts.md "Security"). Written by `cordon-gateway home --report FILE` at exit,
//! read by the launcher (`cordon run`), which adds it to `summary.json` `faults`.

use std::path::Path;

const KEY: &str = "foreign_samples";

/// Writes `foreign_samples N` (through a temporary sibling renamed into place).
pub fn write(path: &Path, n: u64) -> Result<(), String> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, format!("{KEY} {n}\n")).map_err(|e| format!("{}: cannot write: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// The count of a report; None when there is none (the gateway never got to write it)
/// or it is not one.
pub fn read(path: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    text.trim().strip_prefix(KEY)?.trim().parse().ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn round_trip() {
        let p = std::env::temp_dir().join(format!("cordon-foreign-test-{}", std::process::id()));
        super::write(&p, 42).unwrap();
        assert_eq!(super::read(&p), Some(42));
        std::fs::write(&p, "garbage").unwrap();
        assert_eq!(super::read(&p), None);
        let _ = std::fs::remove_file(&p);
    }
}
