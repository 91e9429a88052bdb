//! Scenario files (DESIGN 4): parsing with unknown keys rejected, every default filled
//! in, every value range-checked, and `--set section.key=value` overrides.
//!
//! Errors name the file, the key and the allowed range, on one line
//! (`file: key: message`); nothing here panics on user input.

use crate::partition::{Layout as PartitionLayout, Partition};
use crate::target::Motion;
use serde::{Deserialize, Serialize};

/// A scenario error: `file: key: message`.
#[derive(Debug, Clone, PartialEq)]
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

impl std::error::Error for ScenarioError {}

/// `area.layout`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    Columns,
    Cells,
}

/// `ugv.assignment`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AssignmentKind {
    Hungarian,
    Bottleneck,
    Greedy,
    Auction,
}

/// `comm.nav` (DESIGN 2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Nav {
    Central,
    Local,
}

/// `target.start`: `"random"` or `[x, y]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Start {
    Word(String),
    At([f64; 2]),
}

macro_rules! section {
    ($name:ident { $($field:ident : $ty:ty),* $(,)? }) => {
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $(#[serde(default, skip_serializing_if = "Option::is_none")] pub $field: Option<$ty>,)*
        }
    };
}

section!(RawRun { name: String, seed: u64, dt: f64, max_time: f64, stop_on_detection: bool, log_every: u64 });
section!(RawArea { layout: Layout, columns: u32, cells: u32, column_width: f64, height: f64, guard_spacing: f64 });
section!(RawUgv {
    count: u32,
    max_speed: f64,
    detection_range: f64,
    sensing_zone: f64,
    protected_radius: f64,
    length_unit: f64,
    k: f64,
    gain: f64,
    go_threshold: f64,
    assignment: AssignmentKind,
    init_radius: f64,
});
section!(RawUav {
    count: u32,
    footprint_width: f64,
    formation_spacing: f64,
    cruise_speed: f64,
    lateral_gain: f64,
    turn_margin: f64,
    sensing_zone: f64,
    protected_radius: f64,
    length_unit: f64,
    k: f64,
    gain: f64,
    max_accel: f64,
    init_x: [f64; 2],
    init_y: [f64; 2],
    init_speed: f64,
});
section!(RawTarget { motion: Motion, speed: f64, start: Start, turn_rate: f64 });
section!(RawComm { nav: Nav, delay_ticks: u32, drop_prob: f64, range: f64 });

/// The file as written: every key optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    #[serde(default)]
    pub run: RawRun,
    #[serde(default)]
    pub area: RawArea,
    #[serde(default)]
    pub ugv: RawUgv,
    #[serde(default)]
    pub uav: RawUav,
    #[serde(default)]
    pub target: RawTarget,
    #[serde(default)]
    pub comm: RawComm,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub name: String,
    pub seed: u64,
    /// s, in (0, 1].
    pub dt: f64,
    /// s.
    pub max_time: f64,
    pub stop_on_detection: bool,
    pub log_every: u64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Area {
    pub layout: Layout,
    /// Number of columns (columns layout) or k (cells layout).
    pub count: u32,
    /// m: column width or cell side.
    pub column_width: f64,
    /// m: area height (columns layout; k * column_width for cells).
    pub height: f64,
    /// m: max guard spacing (columns layout).
    pub guard_spacing: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Ugv {
    pub count: u32,
    pub max_speed: f64,
    pub detection_range: f64,
    pub sensing_zone: f64,
    pub protected_radius: f64,
    pub length_unit: f64,
    pub k: f64,
    pub gain: f64,
    pub go_threshold: f64,
    pub assignment: AssignmentKind,
    pub init_radius: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Uav {
    pub count: u32,
    pub footprint_width: f64,
    pub formation_spacing: f64,
    pub cruise_speed: f64,
    pub lateral_gain: f64,
    pub turn_margin: f64,
    pub sensing_zone: f64,
    pub protected_radius: f64,
    pub length_unit: f64,
    pub k: f64,
    pub gain: f64,
    /// m/s^2; infinite = unlimited.
    pub max_accel: f64,
    pub init_x: [f64; 2],
    pub init_y: [f64; 2],
    pub init_speed: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    pub motion: Motion,
    pub speed: f64,
    /// None: uniform in the area (seeded).
    pub start: Option<[f64; 2]>,
    pub turn_rate: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Comm {
    pub nav: Nav,
    pub delay_ticks: u32,
    pub drop_prob: f64,
    /// m; infinite = unlimited.
    pub range: f64,
}

/// A complete, validated scenario: every default filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub run: Run,
    pub area: Area,
    pub ugv: Ugv,
    pub uav: Uav,
    pub target: TargetSpec,
    pub comm: Comm,
}

/// Defaults of the tuned keys (DESIGN 6 calibration; see README "Scenario keys").
pub mod defaults {
    pub const SEED: u64 = 0;
    pub const DT: f64 = 0.05;
    pub const MAX_TIME: f64 = 1200.0;
    pub const LOG_EVERY: u64 = 10;
    pub const UGV_MAX_SPEED: f64 = 11.11;
    pub const UGV_DETECTION_RANGE: f64 = 300.0;
    pub const UGV_SENSING_ZONE: f64 = 200.0;
    pub const UGV_PROTECTED_RADIUS: f64 = 100.0;
    pub const UGV_K: f64 = 4.0;
    pub const UGV_GAIN: f64 = 0.5;
    pub const GO_THRESHOLD: f64 = 1e-3;
    pub const UGV_INIT_RADIUS: f64 = 4500.0;
    pub const UAV_CRUISE_SPEED: f64 = 60.0;
    pub const UAV_LATERAL_GAIN: f64 = 1.0;
    pub const UAV_TURN_MARGIN: f64 = 400.0;
    pub const UAV_SENSING_ZONE: f64 = 50.0;
    pub const UAV_PROTECTED_RADIUS: f64 = 20.0;
    pub const UAV_K: f64 = 4.0;
    pub const UAV_GAIN: f64 = 0.5;
    pub const UAV_INIT_X: [f64; 2] = [-3000.0, 3000.0];
    pub const UAV_INIT_Y: [f64; 2] = [-7500.0, -1500.0];
    pub const UAV_INIT_SPEED: f64 = 22.2;
    pub const TARGET_SPEED: f64 = 3.0;
    pub const TARGET_TURN_RATE: f64 = 0.3;
}

/// Upper bounds on counts: beyond these a scenario is absurd for one machine.
pub const MAX_UGVS: u32 = 4096;
pub const MAX_UAVS: u32 = 1024;
const MAX_LEN: f64 = 1e7;

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError { file: self.file.to_string(), key: key.to_string(), message: message.into() }
    }

    /// v in (lo, hi] (or [lo, hi] when `lo_closed`), finite unless hi is infinite.
    fn range(&self, key: &str, v: f64, lo: f64, hi: f64, lo_closed: bool) -> Result<f64, ScenarioError> {
        let above = if lo_closed { v >= lo } else { v > lo };
        if above && v <= hi && !v.is_nan() {
            Ok(v)
        } else {
            let l = if lo_closed { "[" } else { "(" };
            Err(self.err(key, format!("{v} is out of range: allowed {l}{lo}, {hi}]")))
        }
    }

    fn required<T: Clone>(&self, key: &str, v: &Option<T>, why: &str) -> Result<T, ScenarioError> {
        v.clone().ok_or_else(|| self.err(key, format!("required{why}")))
    }
}

/// Parse TOML text `src` read from `file` (used in messages), apply `overrides`
/// (`section.key=value`, TOML value syntax; a bare word is taken as a string) and
/// resolve it. `stem` is the default run name.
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
        apply_override(&mut table, o).map_err(|m| ScenarioError {
            file: "--set".into(),
            key: o.clone(),
            message: m,
        })?;
    }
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
    resolve(&raw, file, stem)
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
    if section.is_empty() || field.is_empty() || field.contains('.') {
        return Err("the key must be section.key".into());
    }
    let value = value.trim();
    let parsed = format!("v = {value}").parse::<toml::Table>().ok().and_then(|mut t| t.remove("v"));
    let v = parsed.unwrap_or_else(|| toml::Value::String(value.to_string()));
    let sec = table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    match sec {
        toml::Value::Table(t) => {
            t.insert(field.to_string(), v);
            Ok(())
        }
        _ => Err(format!("`{section}` is not a section")),
    }
}

/// Resolve a raw scenario: defaults, then validation.
pub fn resolve(raw: &RawScenario, file: &str, stem: &str) -> Result<Scenario, ScenarioError> {
    use defaults as d;
    let c = Ctx { file };
    let r = &raw.run;
    let name = r.name.clone().unwrap_or_else(|| stem.to_string());
    if name.is_empty() || name.len() > 100 || !name.chars().all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch)) {
        return Err(c.err("run.name", format!("{name:?}: allowed 1-100 characters of [A-Za-z0-9-_.]")));
    }
    let dt = c.range("run.dt", r.dt.unwrap_or(d::DT), 0.0, 1.0, false)?;
    let max_time = c.range("run.max_time", r.max_time.unwrap_or(d::MAX_TIME), 0.0, 1e6, false)?;
    if max_time / dt > 1e8 {
        return Err(c.err("run.max_time", format!("{max_time} s at dt {dt} is more than 1e8 ticks")));
    }
    let log_every = r.log_every.unwrap_or(d::LOG_EVERY);
    if !(1..=1_000_000_000).contains(&log_every) {
        return Err(c.err("run.log_every", format!("{log_every} is out of range: allowed [1, 1000000000]")));
    }
    let run = Run {
        name,
        seed: r.seed.unwrap_or(d::SEED),
        dt,
        max_time,
        stop_on_detection: r.stop_on_detection.unwrap_or(true),
        log_every,
    };

    let g = &raw.ugv;
    let detection_range =
        c.range("ugv.detection_range", g.detection_range.unwrap_or(d::UGV_DETECTION_RANGE), 0.0, MAX_LEN, false)?;
    let a = &raw.area;
    let layout = a.layout.unwrap_or(Layout::Columns);
    let column_width =
        c.range("area.column_width", c.required("area.column_width", &a.column_width, "")?, 0.0, MAX_LEN, false)?;
    let area = match layout {
        Layout::Columns => {
            if a.cells.is_some() {
                return Err(c.err("area.cells", "only for layout = \"cells\"; use area.columns"));
            }
            let count = c.required("area.columns", &a.columns, " (layout = \"columns\")")?;
            if !(1..=1024).contains(&count) {
                return Err(c.err("area.columns", format!("{count} is out of range: allowed [1, 1024]")));
            }
            let height = c.range(
                "area.height",
                c.required("area.height", &a.height, " (layout = \"columns\")")?,
                0.0,
                MAX_LEN,
                false,
            )?;
            let guard_spacing = c
                .range(
                    "area.guard_spacing",
                    a.guard_spacing.unwrap_or(detection_range),
                    0.0,
                    2.0 * detection_range,
                    false,
                )
                .map_err(|e| ScenarioError {
                    message: format!("{} (at most 2 x ugv.detection_range, or the fence has gaps)", e.message),
                    ..e
                })?;
            Area { layout, count, column_width, height, guard_spacing }
        }
        Layout::Cells => {
            for (k, v) in [
                ("area.columns", a.columns.is_some()),
                ("area.height", a.height.is_some()),
                ("area.guard_spacing", a.guard_spacing.is_some()),
            ] {
                if v {
                    return Err(c.err(k, "only for layout = \"columns\""));
                }
            }
            let count = c.required("area.cells", &a.cells, " (layout = \"cells\")")?;
            if !(1..=64).contains(&count) {
                return Err(c.err("area.cells", format!("{count} is out of range: allowed [1, 64]")));
            }
            Area { layout, count, column_width, height: column_width * count as f64, guard_spacing: detection_range }
        }
    };
    let sensing_zone =
        c.range("ugv.sensing_zone", g.sensing_zone.unwrap_or(d::UGV_SENSING_ZONE), 0.0, MAX_LEN, false)?;
    let protected_radius = g.protected_radius.unwrap_or(d::UGV_PROTECTED_RADIUS);
    if !(protected_radius > 0.0 && protected_radius < sensing_zone) {
        return Err(c.err(
            "ugv.protected_radius",
            format!("{protected_radius} is out of range: allowed (0, ugv.sensing_zone = {sensing_zone})"),
        ));
    }
    let count = c.required("ugv.count", &g.count, "")?;
    if !(1..=MAX_UGVS).contains(&count) {
        return Err(c.err("ugv.count", format!("{count} is out of range: allowed [1, {MAX_UGVS}]")));
    }
    let ugv = Ugv {
        count,
        max_speed: c.range("ugv.max_speed", g.max_speed.unwrap_or(d::UGV_MAX_SPEED), 0.0, 1e4, false)?,
        detection_range,
        sensing_zone,
        protected_radius,
        length_unit: c.range("ugv.length_unit", g.length_unit.unwrap_or(sensing_zone / 2.0), 0.0, MAX_LEN, false)?,
        k: c.range("ugv.k", g.k.unwrap_or(d::UGV_K), 0.0, 1e3, false)?,
        gain: c.range("ugv.gain", g.gain.unwrap_or(d::UGV_GAIN), 0.0, 1e6, false)?,
        go_threshold: c.range("ugv.go_threshold", g.go_threshold.unwrap_or(d::GO_THRESHOLD), 0.0, 1e9, false)?,
        assignment: g.assignment.unwrap_or(AssignmentKind::Hungarian),
        init_radius: c.range("ugv.init_radius", g.init_radius.unwrap_or(d::UGV_INIT_RADIUS), 0.0, MAX_LEN, false)?,
    };

    let u = &raw.uav;
    let ucount = c.required("uav.count", &u.count, "")?;
    if !(1..=MAX_UAVS).contains(&ucount) {
        return Err(c.err("uav.count", format!("{ucount} is out of range: allowed [1, {MAX_UAVS}]")));
    }
    let nominal = column_width / ucount as f64;
    let footprint_width = c.range("uav.footprint_width", u.footprint_width.unwrap_or(nominal), 0.0, MAX_LEN, false)?;
    if footprint_width * (ucount as f64) < column_width * (1.0 - 1e-12) {
        return Err(c.err(
            "uav.footprint_width",
            format!("strip uav.count x footprint_width = {} m is narrower than the column ({column_width} m): allowed >= {nominal}", footprint_width * ucount as f64),
        ));
    }
    let usz = c.range("uav.sensing_zone", u.sensing_zone.unwrap_or(d::UAV_SENSING_ZONE), 0.0, MAX_LEN, false)?;
    let upr = u.protected_radius.unwrap_or(d::UAV_PROTECTED_RADIUS);
    if !(upr > 0.0 && upr < usz) {
        return Err(
            c.err("uav.protected_radius", format!("{upr} is out of range: allowed (0, uav.sensing_zone = {usz})"))
        );
    }
    let formation_spacing =
        c.range("uav.formation_spacing", u.formation_spacing.unwrap_or(nominal), 0.0, MAX_LEN, false)?;
    if ucount > 1 && formation_spacing <= upr {
        return Err(c.err("uav.formation_spacing", format!("{formation_spacing} puts the formation inside the protected radius: allowed > uav.protected_radius = {upr}")));
    }
    let box_ok = |key: &str, b: [f64; 2]| -> Result<[f64; 2], ScenarioError> {
        if b[0].is_finite() && b[1].is_finite() && b[0] < b[1] && b[0].abs() <= MAX_LEN && b[1].abs() <= MAX_LEN {
            Ok(b)
        } else {
            Err(c.err(key, format!("{b:?}: allowed [lo, hi] with lo < hi, |value| <= {MAX_LEN}")))
        }
    };
    let max_accel = u.max_accel.unwrap_or(f64::INFINITY);
    if !(max_accel > 0.0) {
        return Err(c.err("uav.max_accel", format!("{max_accel} is out of range: allowed (0, inf]")));
    }
    let uav = Uav {
        count: ucount,
        footprint_width,
        formation_spacing,
        cruise_speed: c.range("uav.cruise_speed", u.cruise_speed.unwrap_or(d::UAV_CRUISE_SPEED), 0.0, 1e4, false)?,
        lateral_gain: c.range("uav.lateral_gain", u.lateral_gain.unwrap_or(d::UAV_LATERAL_GAIN), 0.0, 100.0, false)?,
        turn_margin: c.range("uav.turn_margin", u.turn_margin.unwrap_or(d::UAV_TURN_MARGIN), 0.0, MAX_LEN, true)?,
        sensing_zone: usz,
        protected_radius: upr,
        length_unit: c.range("uav.length_unit", u.length_unit.unwrap_or(usz / 2.0), 0.0, MAX_LEN, false)?,
        k: c.range("uav.k", u.k.unwrap_or(d::UAV_K), 0.0, 1e3, false)?,
        gain: c.range("uav.gain", u.gain.unwrap_or(d::UAV_GAIN), 0.0, 1e6, false)?,
        max_accel,
        init_x: box_ok("uav.init_x", u.init_x.unwrap_or(d::UAV_INIT_X))?,
        init_y: box_ok("uav.init_y", u.init_y.unwrap_or(d::UAV_INIT_Y))?,
        init_speed: c.range("uav.init_speed", u.init_speed.unwrap_or(d::UAV_INIT_SPEED), 0.0, 1e4, true)?,
    };

    let t = &raw.target;
    let start = match &t.start {
        None => None,
        Some(Start::Word(w)) if w == "random" => None,
        Some(Start::Word(w)) => return Err(c.err("target.start", format!("{w:?}: allowed \"random\" or [x, y]"))),
        Some(Start::At(p)) => Some(*p),
    };
    let target = TargetSpec {
        motion: t.motion.unwrap_or(Motion::RandomWalk),
        speed: c.range("target.speed", t.speed.unwrap_or(d::TARGET_SPEED), 0.0, 1e4, true)?,
        start,
        turn_rate: c.range("target.turn_rate", t.turn_rate.unwrap_or(d::TARGET_TURN_RATE), 0.0, 100.0, true)?,
    };

    let m = &raw.comm;
    let delay_ticks = m.delay_ticks.unwrap_or(0);
    if delay_ticks > 10_000 {
        return Err(c.err("comm.delay_ticks", format!("{delay_ticks} is out of range: allowed [0, 10000]")));
    }
    let comm = Comm {
        nav: m.nav.unwrap_or(Nav::Central),
        delay_ticks,
        drop_prob: c.range("comm.drop_prob", m.drop_prob.unwrap_or(0.0), 0.0, 1.0, true)?,
        range: c.range("comm.range", m.range.unwrap_or(f64::INFINITY), 0.0, f64::INFINITY, false)?,
    };

    let s = Scenario { run, area, ugv, uav, target, comm };
    // Cross-key checks that need the derived layout.
    let part = s.partition().map_err(|e| c.err("area", e))?;
    let points = part.guard_points.len();
    if (s.ugv.count as usize) < points {
        return Err(c.err(
            "ugv.count",
            format!("{} UGVs for {points} guard points: allowed >= {points} (the fence would have a gap)", s.ugv.count),
        ));
    }
    if let Some(p) = s.target.start {
        if !part.area.contains(crate::V2::new(p[0], p[1])) {
            let a = part.area;
            return Err(c.err(
                "target.start",
                format!(
                    "{p:?} is outside the area: allowed x in [{}, {}], y in [{}, {}]",
                    a.x_min, a.x_max, a.y_min, a.y_max
                ),
            ));
        }
    }
    // Rejection sampling needs room: ~ one eps-disc per vehicle in half the disc area.
    let need = (s.ugv.count as f64) * s.ugv.sensing_zone * s.ugv.sensing_zone;
    if need > 0.5 * s.ugv.init_radius * s.ugv.init_radius {
        return Err(c.err(
            "ugv.init_radius",
            format!(
                "{} m is too small to place {} UGVs farther apart than {} m: allowed >= {:.0}",
                s.ugv.init_radius,
                s.ugv.count,
                s.ugv.sensing_zone,
                (2.0 * need).sqrt()
            ),
        ));
    }
    let box_area = (s.uav.init_x[1] - s.uav.init_x[0]) * (s.uav.init_y[1] - s.uav.init_y[0]);
    if (s.uav.count as f64) * 4.0 * s.uav.sensing_zone * s.uav.sensing_zone > box_area {
        return Err(c.err(
            "uav.init_x",
            format!(
                "the UAV box is too small to place {} UAVs farther apart than {} m",
                s.uav.count, s.uav.sensing_zone
            ),
        ));
    }
    Ok(s)
}

impl Scenario {
    /// The derived partition (DESIGN 2.5).
    pub fn partition(&self) -> Result<Partition, String> {
        let l = match self.area.layout {
            Layout::Columns => PartitionLayout::Columns {
                columns: self.area.count,
                width: self.area.column_width,
                height: self.area.height,
                spacing: self.area.guard_spacing,
            },
            Layout::Cells => PartitionLayout::Cells {
                k: self.area.count,
                width: self.area.column_width,
                detection_range: self.ugv.detection_range,
            },
        };
        Partition::new(l).map_err(|e| e.0)
    }

    /// Back to the file form with every key present (the `resolved.toml`).
    pub fn to_raw(&self) -> RawScenario {
        let (columns, cells, height, guard_spacing) = match self.area.layout {
            Layout::Columns => (Some(self.area.count), None, Some(self.area.height), Some(self.area.guard_spacing)),
            Layout::Cells => (None, Some(self.area.count), None, None),
        };
        RawScenario {
            run: RawRun {
                name: Some(self.run.name.clone()),
                seed: Some(self.run.seed),
                dt: Some(self.run.dt),
                max_time: Some(self.run.max_time),
                stop_on_detection: Some(self.run.stop_on_detection),
                log_every: Some(self.run.log_every),
            },
            area: RawArea {
                layout: Some(self.area.layout),
                columns,
                cells,
                column_width: Some(self.area.column_width),
                height,
                guard_spacing,
            },
            ugv: RawUgv {
                count: Some(self.ugv.count),
                max_speed: Some(self.ugv.max_speed),
                detection_range: Some(self.ugv.detection_range),
                sensing_zone: Some(self.ugv.sensing_zone),
                protected_radius: Some(self.ugv.protected_radius),
                length_unit: Some(self.ugv.length_unit),
                k: Some(self.ugv.k),
                gain: Some(self.ugv.gain),
                go_threshold: Some(self.ugv.go_threshold),
                assignment: Some(self.ugv.assignment),
                init_radius: Some(self.ugv.init_radius),
            },
            uav: RawUav {
                count: Some(self.uav.count),
                footprint_width: Some(self.uav.footprint_width),
                formation_spacing: Some(self.uav.formation_spacing),
                cruise_speed: Some(self.uav.cruise_speed),
                lateral_gain: Some(self.uav.lateral_gain),
                turn_margin: Some(self.uav.turn_margin),
                sensing_zone: Some(self.uav.sensing_zone),
                protected_radius: Some(self.uav.protected_radius),
                length_unit: Some(self.uav.length_unit),
                k: Some(self.uav.k),
                gain: Some(self.uav.gain),
                max_accel: Some(self.uav.max_accel),
                init_x: Some(self.uav.init_x),
                init_y: Some(self.uav.init_y),
                init_speed: Some(self.uav.init_speed),
            },
            target: RawTarget {
                motion: Some(self.target.motion),
                speed: Some(self.target.speed),
                start: Some(match self.target.start {
                    None => Start::Word("random".into()),
                    Some(p) => Start::At(p),
                }),
                turn_rate: Some(self.target.turn_rate),
            },
            comm: RawComm {
                nav: Some(self.comm.nav),
                delay_ticks: Some(self.comm.delay_ticks),
                drop_prob: Some(self.comm.drop_prob),
                range: Some(self.comm.range),
            },
        }
    }

    /// The complete effective scenario as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.to_raw()).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = r#"
[area]
columns = 4
column_width = 375.0
height = 1500.0
[ugv]
count = 38
[uav]
count = 3
"#;

    fn err(src: &str) -> ScenarioError {
        parse(src, "bad.toml", "bad", &[]).unwrap_err()
    }

    #[test]
    fn defaults_fill_in_and_round_trip_through_resolved_toml() {
        let s = parse(PAPER, "p.toml", "p", &[]).unwrap();
        assert_eq!(s.run.name, "p");
        assert_eq!(s.ugv.length_unit, 100.0);
        assert_eq!(s.uav.footprint_width, 125.0);
        assert_eq!(s.partition().unwrap().guard_points.len(), 38);
        let again = parse(&s.to_toml(), "r.toml", "other", &[]).unwrap();
        assert_eq!(again, s);
    }

    #[test]
    fn overrides_apply_and_bad_ones_are_named() {
        let s = parse(
            PAPER,
            "p.toml",
            "p",
            &["comm.nav=local".into(), "run.seed=9".into(), "target.start=[1.0, 2.0]".into()],
        )
        .unwrap();
        assert_eq!(s.comm.nav, Nav::Local);
        assert_eq!(s.run.seed, 9);
        assert_eq!(s.target.start, Some([1.0, 2.0]));
        let e = parse(PAPER, "p.toml", "p", &["nonsense".into()]).unwrap_err();
        assert_eq!(e.file, "--set");
    }

    #[test]
    fn errors_name_file_and_key() {
        let e = err(&format!("{PAPER}\n[comm]\nfoo = 1\n"));
        assert!(e.to_string().starts_with("bad.toml: comm"), "{e}");
        assert!(e.to_string().contains("foo"), "{e}");
        let e = err(&PAPER.replace("count = 38", "count = \"many\""));
        assert_eq!(e.key, "ugv.count", "{e}");
        let e = err(&PAPER.replace("count = 38", "count = -3"));
        assert_eq!(e.key, "ugv.count", "{e}");
        let e = err(&PAPER.replace("count = 38", "count = 30"));
        assert_eq!(e.key, "ugv.count", "{e}");
        assert!(e.message.contains("38"), "{e}");
        let e = err(&PAPER.replace("count = 3\n", "count = 3\nfootprint_width = 100.0\n"));
        assert_eq!(e.key, "uav.footprint_width", "{e}");
        let e = err(&PAPER.replace("count = 38", "count = 38\nprotected_radius = 200.0"));
        assert_eq!(e.key, "ugv.protected_radius", "{e}");
        let e = err(&PAPER.replace("height = 1500.0", "height = -1.0"));
        assert_eq!(e.key, "area.height", "{e}");
        let e = err(&PAPER.replace("height = 1500.0", "height = nan"));
        assert_eq!(e.key, "area.height", "{e}");
        let e = err(&PAPER.replace("columns = 4\n", ""));
        assert_eq!(e.key, "area.columns", "{e}");
        let e = err("[area\ncolumns = 4");
        assert!(e.message.contains("line 1"), "{e}");
        assert!(!e.to_string().contains('\n'));
    }
}
