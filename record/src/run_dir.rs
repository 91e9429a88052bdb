//! A run directory is never written over: a run writes into a temporary sibling
//! (`.NAME.partial-PID`) that is renamed into place when the run ends — also when it
//! was interrupted or failed, with its summary — so that a crash never leaves an earlier
//! run's files mixed with a new one's, and nothing a user kept is lost.
//!
//! The target may be absent or an empty directory. One that holds an earlier run is
//! replaced only when asked (`--force`); one that holds anything else never.

use std::path::{Path, PathBuf};

use crate::error::RecordError;

/// Files whose presence makes a directory a cordon run directory.
const RUN_FILES: [&str; 4] = ["summary.json", "run.bin", "resolved.toml", "mission.csv"];

/// What is at the target path now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// Nothing, or an empty directory.
    Free,
    /// An earlier run.
    EarlierRun,
    /// Something else (not ours).
    Foreign,
}

/// What `dir` holds.
pub fn target(dir: &Path) -> Result<Target, RecordError> {
    match std::fs::read_dir(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Target::Free),
        Err(e) => Err(RecordError::io(dir, e)),
        Ok(mut entries) => {
            if entries.next().is_none() {
                Ok(Target::Free)
            } else if RUN_FILES.iter().any(|f| dir.join(f).exists()) {
                Ok(Target::EarlierRun)
            } else {
                Ok(Target::Foreign)
            }
        }
    }
}

/// Whether a run may be written to `dir` (checked before anything is written).
pub fn check(dir: &Path, force: bool) -> Result<(), RecordError> {
    match target(dir)? {
        Target::Free => Ok(()),
        Target::EarlierRun if force => Ok(()),
        Target::EarlierRun => Err(RecordError::Invalid(format!(
            "{}: holds an earlier run; choose another --out, or replace it with --force",
            dir.display()
        ))),
        Target::Foreign => Err(RecordError::Invalid(format!(
            "{}: is not empty and not a cordon run directory: refusing to write there (choose another --out)",
            dir.display()
        ))),
    }
}

/// A run directory being written.
#[derive(Debug)]
pub struct RunDir {
    target: PathBuf,
    partial: PathBuf,
    force: bool,
}

fn sibling(dir: &Path, what: &str) -> PathBuf {
    let name = dir.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "run".into());
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{what}-{}", std::process::id()))
}

impl RunDir {
    /// Check `dir` ([`check`]) and create the temporary sibling to write into.
    pub fn create(dir: &Path, force: bool) -> Result<Self, RecordError> {
        check(dir, force)?;
        let partial = sibling(dir, "partial");
        if partial.exists() {
            std::fs::remove_dir_all(&partial).map_err(|e| RecordError::io(&partial, e))?;
        }
        std::fs::create_dir_all(&partial).map_err(|e| RecordError::io(&partial, e))?;
        Ok(RunDir { target: dir.to_path_buf(), partial, force })
    }

    /// Where the run writes now.
    pub fn path(&self) -> &Path {
        &self.partial
    }

    /// Where the run ends up.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Rename the written directory into place (replacing an earlier run only with
    /// `force`, as checked at creation and again now). Returns the final path.
    pub fn finish(self) -> Result<PathBuf, RecordError> {
        let old = match target(&self.target)? {
            Target::Free => {
                if self.target.exists() {
                    std::fs::remove_dir(&self.target).map_err(|e| RecordError::io(&self.target, e))?;
                }
                None
            }
            Target::EarlierRun if self.force => {
                let old = sibling(&self.target, "old");
                std::fs::rename(&self.target, &old).map_err(|e| RecordError::io(&self.target, e))?;
                Some(old)
            }
            _ => {
                check(&self.target, self.force)?;
                None
            }
        };
        std::fs::rename(&self.partial, &self.target).map_err(|e| RecordError::io(&self.target, e))?;
        if let Some(old) = old {
            std::fs::remove_dir_all(&old).map_err(|e| RecordError::io(&old, e))?;
        }
        Ok(self.target)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("cordon-rundir-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_earlier_run_is_replaced_only_with_force_and_foreign_files_never() {
        let root = tmp("force");
        let dir = root.join("run");
        let r = RunDir::create(&dir, false).unwrap();
        std::fs::write(r.path().join("summary.json"), "1").unwrap();
        assert!(!dir.exists(), "written into the partial sibling only");
        assert_eq!(r.finish().unwrap(), dir);
        assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), "1");
        // an earlier run: refused without --force, nothing touched
        assert!(RunDir::create(&dir, false).unwrap_err().to_string().contains("--force"));
        let r = RunDir::create(&dir, true).unwrap();
        std::fs::write(r.path().join("summary.json"), "2").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), "1", "old run intact while writing");
        r.finish().unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), "2");
        let left: Vec<_> = std::fs::read_dir(&root).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(left.len(), 1, "no partial or old sibling left: {left:?}");
        // foreign files: never
        let mine = root.join("mine");
        std::fs::create_dir_all(&mine).unwrap();
        std::fs::write(mine.join("thesis.tex"), "x").unwrap();
        assert!(RunDir::create(&mine, true).is_err());
        assert_eq!(std::fs::read_to_string(mine.join("thesis.tex")).unwrap(), "x");
        // an empty directory is free
        let empty = root.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        RunDir::create(&empty, false).unwrap().finish().unwrap();
        let _ = std::fs::remove_dir_all(&root);
    }
}
