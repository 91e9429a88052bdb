//! Where the vehicles start (README "Start positions"): a region the positions are drawn
//! in, or the positions themselves.
//!
//! - UGVs: a disc (`ugv.init_radius`, the default) or a box (`ugv.init_box`), both around
//!   `ugv.init_centre`; or positions, as a CSV file (`ugv.init_file`, header `x,y`) or
//!   inline (`ugv.init_positions = [[x, y], ...]`).
//! - UAVs: a box (`uav.init_x`, `uav.init_y`, the default) or positions, as a CSV file
//!   (`uav.init_file`, header `x,y` or `x,y,vx,vy`) or inline (`uav.init_positions`, rows
//!   of 2 or 4 numbers). Velocities not given are drawn as for the box (`uav.init_speed`).
//!
//! A start is one of these kinds: keys of two kinds in one scenario are an error, but a
//! `--set` of a start key replaces the file's start keys of the other kinds
//! ([`replaced_by`]). A file is read once, here, and resolves into `init_positions`:
//! the resolved scenario (`resolved.toml`) carries the positions, never the file name,
//! so re-running it needs no file. A relative `init_file` is relative to the scenario
//! file's folder, also when it comes from `--set`.
//!
//! Positions are checked like any key: finite, |coordinate| <= [`MAX_LEN`], exactly
//! `count` of them, every pair farther apart than the group's `sensing_zone` (what a
//! drawn start guarantees), UAV velocity components within `uav.init_speed`.

use super::check::num;
use super::{defaults as d, Ctx, ScenarioError, Uav, Ugv, MAX_LEN};
use crate::geometry::{closest_pair_within, V2};
use std::io::Read;
use std::path::Path;

/// Largest start-position file, bytes (16384 rows of full-precision numbers need ~0.7 MB).
pub const MAX_START_FILE_BYTES: u64 = 4 << 20;

/// The UGVs' start, as the scenario resolved it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UgvStart<'a> {
    /// Uniform in the disc of this radius around `centre`, m.
    Disc { centre: V2, radius: f64 },
    /// Uniform in the box `[width, height]` centred on `centre`, m.
    Box { centre: V2, size: [f64; 2] },
    /// These positions, by UGV number, m.
    At(&'a [[f64; 2]]),
}

/// The UAVs' start, as the scenario resolved it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UavStart<'a> {
    /// Uniform in the box `x` x `y`, m.
    Box { x: [f64; 2], y: [f64; 2] },
    /// These rows `[x, y]` or `[x, y, vx, vy]`, by UAV number, m and m/s.
    At(&'a [Vec<f64>]),
}

impl Ugv {
    /// Where the UGVs start.
    pub fn start(&self) -> UgvStart<'_> {
        if let Some(p) = &self.init_positions {
            return UgvStart::At(p);
        }
        let c = self.init_centre.unwrap_or([0.0, 0.0]);
        let centre = V2::new(c[0], c[1]);
        match self.init_box {
            Some(size) => UgvStart::Box { centre, size },
            None => UgvStart::Disc { centre, radius: self.init_radius.unwrap_or(d::UGV_INIT_RADIUS) },
        }
    }
}

impl Uav {
    /// Where the UAVs start.
    pub fn start(&self) -> UavStart<'_> {
        match &self.init_positions {
            Some(rows) => UavStart::At(rows),
            None => UavStart::Box { x: self.init_x.unwrap_or(d::UAV_INIT_X), y: self.init_y.unwrap_or(d::UAV_INIT_Y) },
        }
    }
}

/// The kinds of start a key belongs to (a bit set).
const DISC: u8 = 1;
const BOX: u8 = 2;
const FILE: u8 = 4;
const INLINE: u8 = 8;

/// Every start key (`section`, `key`, kinds): two keys of disjoint kinds cannot be given
/// together. `ugv.init_centre` belongs to both regions.
const START_KEYS: [(&str, &str, u8); 9] = [
    ("ugv", "init_centre", DISC | BOX),
    ("ugv", "init_radius", DISC),
    ("ugv", "init_box", BOX),
    ("ugv", "init_file", FILE),
    ("ugv", "init_positions", INLINE),
    ("uav", "init_x", BOX),
    ("uav", "init_y", BOX),
    ("uav", "init_file", FILE),
    ("uav", "init_positions", INLINE),
];

fn kinds(section: &str, key: &str) -> Option<u8> {
    START_KEYS.iter().find(|(s, k, _)| *s == section && *k == key).map(|e| e.2)
}

/// The start keys a `--set section.key=...` replaces: those of `section` that cannot be
/// given with `key` (none when `key` is not a start key). `parse` removes them from the
/// file before applying the overrides, so `--set ugv.init_file=line.csv` on a scenario
/// with `ugv.init_radius` starts from the file.
pub(super) fn replaced_by(section: &str, key: &str) -> Vec<&'static str> {
    let Some(k) = kinds(section, key) else { return Vec::new() };
    START_KEYS.iter().filter(|(s, _, kk)| *s == section && kk & k == 0).map(|e| e.1).collect()
}

/// The first two start keys of `given` (in [`START_KEYS`] order) that cannot be given
/// together.
fn conflict(section: &str, given: &[(&'static str, bool)]) -> Option<(&'static str, &'static str)> {
    let on: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    for (i, a) in on.iter().enumerate() {
        for b in &on[i + 1..] {
            if kinds(section, a)? & kinds(section, b)? == 0 {
                return Some((a, b));
            }
        }
    }
    None
}

const UGV_KINDS: &str = "the UGVs start in a disc (ugv.init_radius), a box (ugv.init_box) or at positions \
                         (ugv.init_file or ugv.init_positions)";
const UAV_KINDS: &str = "the UAVs start in a box (uav.init_x, uav.init_y) or at positions (uav.init_file or \
                         uav.init_positions)";

/// Resolves both starts of `ugv` and `uav` (every start key has been checked on its own):
/// one kind each, the files read into `init_positions`, the region's defaults filled in,
/// the positions checked. `dir` is where relative files are.
pub(super) fn resolve(ugv: &mut Ugv, uav: &mut Uav, c: &Ctx, dir: &Path) -> Result<(), ScenarioError> {
    let given = [
        ("init_centre", ugv.init_centre.is_some()),
        ("init_radius", ugv.init_radius.is_some()),
        ("init_box", ugv.init_box.is_some()),
        ("init_file", ugv.init_file.is_some()),
        ("init_positions", ugv.init_positions.is_some()),
    ];
    if let Some((a, b)) = conflict("ugv", &given) {
        return Err(c.err(&format!("ugv.{b}"), format!("given with ugv.{a}: {UGV_KINDS}, one of them")));
    }
    if let Some(f) = ugv.init_file.take() {
        let rows = read_csv(c, "ugv.init_file", dir, &f, &[&["x", "y"]], ugv.count as usize, "ugv.count")?;
        let at = |i: usize| format!("line {}", rows.lines[i]);
        let p: Vec<[f64; 2]> = rows.rows.iter().map(|r| [r[0], r[1]]).collect();
        check_points(&p, &at, ugv.sensing_zone, "ugv")
            .map_err(|m| c.err("ugv.init_file", format!("{}: {m}", rows.shown)))?;
        ugv.init_positions = Some(p);
    } else if let Some(p) = &ugv.init_positions {
        let at = |i: usize| format!("row {}", i + 1);
        check_count(p.len(), ugv.count as usize, "ugv.count", "rows").map_err(|m| c.err("ugv.init_positions", m))?;
        for (i, r) in p.iter().enumerate() {
            for (v, name) in r.iter().zip(["x", "y"]) {
                check_coordinate(*v, name).map_err(|m| c.err("ugv.init_positions", format!("{}: {m}", at(i))))?;
            }
        }
        check_points(p, &at, ugv.sensing_zone, "ugv").map_err(|m| c.err("ugv.init_positions", m))?;
    } else {
        let centre = *ugv.init_centre.get_or_insert([0.0, 0.0]);
        let reach = match ugv.init_box {
            Some(b) => [b[0] / 2.0, b[1] / 2.0],
            None => [*ugv.init_radius.get_or_insert(d::UGV_INIT_RADIUS); 2],
        };
        let key = if ugv.init_box.is_some() { "ugv.init_box" } else { "ugv.init_radius" };
        if (0..2).any(|i| !(centre[i].abs() + reach[i] <= MAX_LEN)) {
            return Err(c.err(
                key,
                format!(
                    "the region around ugv.init_centre = {centre:?} reaches beyond |coordinate| = {}: allowed \
                     |centre| + half-size <= {}",
                    num(MAX_LEN),
                    num(MAX_LEN)
                ),
            ));
        }
    }

    let given = [
        ("init_x", uav.init_x.is_some()),
        ("init_y", uav.init_y.is_some()),
        ("init_file", uav.init_file.is_some()),
        ("init_positions", uav.init_positions.is_some()),
    ];
    if let Some((a, b)) = conflict("uav", &given) {
        return Err(c.err(&format!("uav.{b}"), format!("given with uav.{a}: {UAV_KINDS}, one of them")));
    }
    let headers: &[&[&str]] = &[&["x", "y"], &["x", "y", "vx", "vy"]];
    if let Some(f) = uav.init_file.take() {
        let rows = read_csv(c, "uav.init_file", dir, &f, headers, uav.count as usize, "uav.count")?;
        let at = |i: usize| format!("line {}", rows.lines[i]);
        check_uav_rows(&rows.rows, &at, uav).map_err(|m| c.err("uav.init_file", format!("{}: {m}", rows.shown)))?;
        uav.init_positions = Some(rows.rows);
    } else if let Some(p) = &uav.init_positions {
        let at = |i: usize| format!("row {}", i + 1);
        let key = "uav.init_positions";
        check_count(p.len(), uav.count as usize, "uav.count", "rows").map_err(|m| c.err(key, m))?;
        let n = p.first().map_or(2, Vec::len);
        for (i, r) in p.iter().enumerate() {
            if r.len() != n || !(n == 2 || n == 4) {
                return Err(c.err(
                    key,
                    format!(
                        "{}: {} numbers: allowed every row [x, y] or every row [x, y, vx, vy] (the first row has {n})",
                        at(i),
                        r.len()
                    ),
                ));
            }
            for (v, name) in r.iter().zip(["x", "y"]) {
                check_coordinate(*v, name).map_err(|m| c.err(key, format!("{}: {m}", at(i))))?;
            }
        }
        check_uav_rows(p, &at, uav).map_err(|m| c.err(key, m))?;
    } else {
        uav.init_x.get_or_insert(d::UAV_INIT_X);
        uav.init_y.get_or_insert(d::UAV_INIT_Y);
    }
    Ok(())
}

/// A start file's rows of numbers and the line each was on.
struct Rows {
    /// The file as messages name it (the path it was read from).
    shown: String,
    rows: Vec<Vec<f64>>,
    lines: Vec<usize>,
}

/// Reads the CSV file `name` (relative to `dir`): a header that is one of `headers`,
/// then exactly `count` rows of as many numbers (|coordinate| <= [`MAX_LEN`] for `x` and
/// `y`). Blank lines and lines starting with `#` are skipped; line numbers count every
/// line. Nothing is allocated for more than `count` rows.
fn read_csv(
    c: &Ctx,
    key: &str,
    dir: &Path,
    name: &str,
    headers: &[&[&str]],
    count: usize,
    count_key: &str,
) -> Result<Rows, ScenarioError> {
    let allowed = headers.iter().map(|h| format!("`{}`", h.join(","))).collect::<Vec<_>>().join(" or ");
    if name.trim().is_empty() {
        return Err(c.err(key, format!("an empty path: allowed a CSV file (header {allowed})")));
    }
    let path = dir.join(name);
    let shown = path.display().to_string();
    let fail = |m: String| c.err(key, format!("{shown}: {m}"));
    let file = std::fs::File::open(&path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let mut bytes = Vec::new();
    file.take(MAX_START_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| fail(format!("cannot read: {e}")))?;
    if bytes.len() as u64 > MAX_START_FILE_BYTES {
        return Err(fail(format!("larger than {MAX_START_FILE_BYTES} bytes: not a start file")));
    }
    let text = String::from_utf8(bytes).map_err(|_| fail("not a CSV file: the contents are not UTF-8 text".into()))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut lines =
        text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hl, header)) = lines.next() else {
        return Err(fail(format!("empty: allowed a header {allowed}, then one row a vehicle")));
    };
    let fields: Vec<&str> = header.split(',').map(str::trim).collect();
    let Some(cols) = headers.iter().find(|h| **h == fields.as_slice()) else {
        return Err(fail(format!("line {hl}: header {header:?}: allowed {allowed}")));
    };
    let mut out = Rows { shown: shown.clone(), rows: Vec::new(), lines: Vec::new() };
    for (ln, line) in lines {
        if out.rows.len() == count {
            return Err(fail(format!("line {ln}: more than {count} rows: allowed exactly {count_key} = {count}")));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            return Err(fail(format!(
                "line {ln}: {} fields: allowed {} ({})",
                fields.len(),
                cols.len(),
                cols.join(",")
            )));
        }
        let mut row = Vec::with_capacity(cols.len());
        for (f, col) in fields.iter().zip(cols.iter()) {
            let v: f64 = f.parse().map_err(|_| fail(format!("line {ln}: {col} = {f:?} is not a number")))?;
            if *col == "x" || *col == "y" {
                check_coordinate(v, col).map_err(|m| fail(format!("line {ln}: {m}")))?;
            }
            row.push(v);
        }
        out.rows.push(row);
        out.lines.push(ln);
    }
    check_count(out.rows.len(), count, count_key, "rows").map_err(fail)?;
    Ok(out)
}

fn check_count(n: usize, count: usize, count_key: &str, what: &str) -> Result<(), String> {
    if n == count {
        Ok(())
    } else {
        Err(format!("{n} {what}: allowed exactly {count_key} = {count} (one a vehicle)"))
    }
}

fn check_coordinate(v: f64, name: &str) -> Result<(), String> {
    if v.is_finite() && v.abs() <= MAX_LEN {
        Ok(())
    } else {
        Err(format!("{name} = {} is out of range: allowed [-{}, {}]", num(v), num(MAX_LEN), num(MAX_LEN)))
    }
}

/// Every pair of `points` farther apart than `group.sensing_zone` = `eps`; `at(i)` names
/// point i in a message.
fn check_points(points: &[[f64; 2]], at: &dyn Fn(usize) -> String, eps: f64, group: &str) -> Result<(), String> {
    let v: Vec<V2> = points.iter().map(|p| V2::new(p[0], p[1])).collect();
    match closest_pair_within(&v, eps) {
        None => Ok(()),
        Some((i, j, dist)) => Err(format!(
            "{} ({}, {}) and {} ({}, {}) are {} m apart: allowed > {group}.sensing_zone = {} (the start would be \
             inside each other's collision-avoidance range)",
            at(i),
            num(v[i].x),
            num(v[i].y),
            at(j),
            num(v[j].x),
            num(v[j].y),
            num(dist),
            num(eps)
        )),
    }
}

/// The UAV rows' positions apart and their velocities within `uav.init_speed`.
fn check_uav_rows(rows: &[Vec<f64>], at: &dyn Fn(usize) -> String, uav: &Uav) -> Result<(), String> {
    let v = uav.init_speed;
    for (i, r) in rows.iter().enumerate() {
        for (val, name) in r.iter().skip(2).zip(["vx", "vy"]) {
            if !(val.abs() <= v) {
                return Err(format!(
                    "{}: {name} = {} is out of range: allowed [-uav.init_speed, uav.init_speed] = [-{}, {}]",
                    at(i),
                    num(*val),
                    num(v),
                    num(v)
                ));
            }
        }
    }
    let p: Vec<[f64; 2]> = rows.iter().map(|r| [r[0], r[1]]).collect();
    check_points(&p, at, uav.sensing_zone, "uav")
}
