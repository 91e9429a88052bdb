//! Reading a scenario file from disk into a validated [`Model`].

use cordon_core::model::Model;
use cordon_core::scenario::{self, ScenarioError};
use std::path::Path;

/// Read, parse, override and validate. Every failure is a [`ScenarioError`] naming the
/// file (and the key where there is one): the caller exits with code 2.
pub fn load(path: &Path, overrides: &[String]) -> Result<Model, ScenarioError> {
    let file = path.display().to_string();
    let fail = |m: String| ScenarioError { file: file.clone(), key: String::new(), message: m };
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| fail("not a TOML file: the contents are not UTF-8 text".into()))?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario");
    let stem: String =
        stem.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    let s = scenario::parse(&text, &file, &stem, overrides)?;
    Model::new(&s).map_err(fail)
}
