//! Scenario files (DESIGN 4): parsing with unknown keys rejected, every default filled
//! in, every value range-checked, and `--set section.key=value` overrides.
//!
//! Every key is declared once, in [`keys`]; the checks that need several keys or the
//! derived layout are in [`cross`] (scenarios that cannot succeed by construction).
//! A control law's own keys (`[ugv.<law>]`, `[uav.<law>]`) are kept as written in
//! [`Scenario::laws`] and checked by the law registry of the agent crate, which declares
//! them (README "Write your own controller").
//! Errors name the file, the key and the allowed range, on one line
//! (`file: key: message`); nothing here panics on user input, and nothing derived from
//! input is allocated before its size is checked.

pub mod check;
mod cross;
pub mod keys;
pub mod start;

pub use start::{UavStart, UgvStart};

pub use keys::{
    all_keys, defaults, law_name, Area, AssignmentKind, Comm, Layout, Nav, RawScenario, Run, Start, TargetSpec, Uav,
    Ugv, MAX_LEN, MAX_UAVS, MAX_UGVS,
};

use crate::partition::{Layout as PartitionLayout, Partition, PartitionError};
use check::Check;
use serde::Serialize;
use std::collections::BTreeMap;

/// The sections whose sub-tables are a control law's own keys (`[ugv.dnf]`).
pub const LAW_SECTIONS: [&str; 2] = [Ugv::SECTION, Uav::SECTION];

/// A law's own keys as written, by `"section.law"` (`"ugv.dnf"`), in name order.
pub type LawTables = BTreeMap<String, toml::Table>;

/// A scenario error: `file: key: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ScenarioError {
    pub file: String,
    pub key: String,
    pub message: String,
}

impl std::fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.key, self.message)
        }
    }
}

/// A complete, validated scenario: every default filled in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub run: Run,
    pub area: Area,
    pub ugv: Ugv,
    pub uav: Uav,
    pub target: TargetSpec,
    pub comm: Comm,
    /// The laws' own keys (`[ugv.<law>]`, `[uav.<law>]`); checked, and their defaults
    /// filled in, by the agent crate's law registry. `to_toml` writes them after the rest.
    #[serde(skip)]
    pub laws: LawTables,
}

/// Where errors point: the file being read.
pub(crate) struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    pub(crate) fn err(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError { file: self.file.to_string(), key: key.to_string(), message: message.into() }
    }

    pub(crate) fn required(&self, key: &str) -> ScenarioError {
        self.err(key, "required")
    }

    pub(crate) fn check<T>(&self, key: &str, v: &T, c: &impl Check<T>) -> Result<(), ScenarioError> {
        c.check(v).map_err(|m| self.err(key, m))
    }
}

/// Parse TOML text `src` read from `file` (used in messages, and the folder relative
/// start files are read from: `ugv.init_file`, `uav.init_file`), apply `overrides`
/// (`section.key=value`, TOML value syntax; a bare word is taken as a string) and
/// resolve it. `stem` is the default run name. An override of a start key replaces the
/// file's start keys of another kind (`start`: `--set ugv.init_file=f.csv` on a
/// scenario with `ugv.init_radius`).
pub fn parse(src: &str, file: &str, stem: &str, overrides: &[String]) -> Result<Scenario, ScenarioError> {
    let ctx = Ctx { file };
    let mut table: toml::Table = src.parse().map_err(|e: toml::de::Error| {
        let msg = e.message().replace('\n', " ");
        let at = e
            .span()
            .map(|s| line_col(src, s.start))
            .map(|(l, c)| format!("line {l}, column {c}: "))
            .unwrap_or_default();
        ctx.err("", format!("{at}invalid TOML: {msg}"))
    })?;
    for o in overrides {
        let Some((section, key)) = o.split_once('=').and_then(|(k, _)| k.trim().split_once('.')) else { continue };
        if let Some(toml::Value::Table(t)) = table.get_mut(section) {
            for k in start::replaced_by(section, key) {
                t.remove(k);
            }
        }
    }
    for o in overrides {
        apply_override(&mut table, o).map_err(|m| ScenarioError {
            file: "--set".into(),
            key: o.clone(),
            message: m,
        })?;
    }
    let laws = take_law_tables(&mut table).map_err(|(key, m)| ctx.err(&key, m))?;
    let raw: RawScenario = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let mut inner = e.into_inner().to_string().replace('\n', " ");
        // toml appends " in `key`": the key is already named in front.
        if let Some(i) = inner.rfind(" in `") {
            inner.truncate(i);
        }
        let inner = inner.trim().to_string();
        let key = if path == "." { String::new() } else { path };
        ctx.err(&key, inner)
    })?;
    let mut s = resolve(&raw, file, stem)?;
    s.laws = laws;
    Ok(s)
}

/// Moves every sub-table of the [`LAW_SECTIONS`] (`[ugv.dnf]`) out of `table`: a law's
/// keys, which only the registry knows. Errors: `(key, message)`.
fn take_law_tables(table: &mut toml::Table) -> Result<LawTables, (String, String)> {
    let mut laws = LawTables::new();
    for (sec, keys) in [(Ugv::SECTION, Ugv::KEYS), (Uav::SECTION, Uav::KEYS)] {
        let Some(toml::Value::Table(t)) = table.get_mut(sec) else { continue };
        // a table given to a declared key is that key's type error, not a law
        let is_law = |k: &String, v: &toml::Value| v.is_table() && !keys.contains(&k.as_str());
        let names: Vec<String> = t.iter().filter(|(k, v)| is_law(k, v)).map(|(k, _)| k.clone()).collect();
        for name in names {
            let key = format!("{sec}.{name}");
            law_name(&name).map_err(|m| (key.clone(), m))?;
            if let Some(toml::Value::Table(keys)) = t.remove(&name) {
                laws.insert(key, keys);
            }
        }
    }
    Ok(laws)
}

fn line_col(src: &str, byte: usize) -> (usize, usize) {
    let before = &src[..byte.min(src.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

fn apply_override(table: &mut toml::Table, o: &str) -> Result<(), String> {
    let (key, value) = o.split_once('=').ok_or("expected section.key=value")?;
    let key = key.trim();
    let (section, field) = key.split_once('.').ok_or("the key must be section.key")?;
    // a law's own key: section.law.key (`ugv.dnf.gain`)
    let (law, field) = match field.split_once('.') {
        Some((law, f)) if LAW_SECTIONS.contains(&section) => (Some(law), f),
        _ => (None, field),
    };
    if section.is_empty() || field.is_empty() || field.contains('.') || law.is_some_and(str::is_empty) {
        return Err("the key must be section.key (or section.law.key for a law's own key)".into());
    }
    let value = value.trim();
    let parsed = format!("v = {value}").parse::<toml::Table>().ok().and_then(|mut t| t.remove("v"));
    let v = parsed.unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut sec = table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    if let Some(law) = law {
        sec = match sec {
            toml::Value::Table(t) => t.entry(law.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new())),
            _ => return Err(format!("`{section}` is not a section")),
        };
    }
    match sec {
        toml::Value::Table(t) => {
            t.insert(field.to_string(), v);
            Ok(())
        }
        _ => Err(format!("`{section}` is not a section")),
    }
}

/// Fill in every default and check every value, key by key, then across keys. Relative
/// start files are read from `file`'s folder.
pub fn resolve(raw: &RawScenario, file: &str, stem: &str) -> Result<Scenario, ScenarioError> {
    let c = Ctx { file };
    let run = Run::resolve(&raw.run, &c, stem)?;
    let mut ugv = Ugv::resolve(&raw.ugv, &c)?;
    let area = Area::resolve(&raw.area, &c, &ugv)?;
    let mut uav = Uav::resolve(&raw.uav, &c, area.column_width)?;
    let dir = std::path::Path::new(file).parent().unwrap_or(std::path::Path::new(""));
    start::resolve(&mut ugv, &mut uav, &c, dir)?;
    let target = TargetSpec::resolve(&raw.target, &c)?;
    let comm = Comm::resolve(&raw.comm, &c)?;
    let mut s = Scenario { run, area, ugv, uav, target, comm, laws: LawTables::new() };
    cross::check(&mut s, &c)?;
    Ok(s)
}

impl Area {
    /// Number of columns (columns layout) or k (cells layout).
    pub fn count(&self) -> u32 {
        self.columns.or(self.cells).unwrap_or(0)
    }
}

impl Scenario {
    /// The partition's layout (DESIGN 2.5); nothing is built.
    pub fn layout(&self) -> PartitionLayout {
        let a = &self.area;
        match a.layout {
            Layout::Columns => PartitionLayout::Columns {
                columns: a.count(),
                width: a.column_width,
                height: a.height.unwrap_or(0.0),
                spacing: a.guard_spacing.unwrap_or(self.ugv.detection_range),
            },
            Layout::Cells => PartitionLayout::Cells {
                k: a.count(),
                width: a.column_width,
                detection_range: self.ugv.detection_range,
            },
        }
    }

    /// The derived partition (DESIGN 2.5).
    pub fn partition(&self) -> Result<Partition, PartitionError> {
        Partition::new(self.layout())
    }

    /// The complete effective scenario as TOML (the `resolved.toml`): every key.
    /// The laws' own tables follow the rest as `[ugv.<law>]` (their names are bare keys,
    /// [`law_name`]).
    pub fn to_toml(&self) -> String {
        let mut out = toml::to_string(self).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"));
        for (key, t) in &self.laws {
            let body = toml::to_string(t).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"));
            out.push_str(&format!("\n[{key}]\n{body}"));
        }
        out
    }
}

#[cfg(test)]
mod tests;
