//! An MCAP file of a run for Foxglove, in simulated time: every message's log time is
//! the tick's `t` in nanoseconds (so the file starts at 1970-01-01T00:00:00 = t 0).
//!
//! | topic | schema (encoding) | when |
//! | --- | --- | --- |
//! | `/scene` | `foxglove.SceneUpdate` (protobuf) | every `log_every`-th tick, every phase change, the last tick |
//! | `/mission` | `cordon.Mission` (JSON, JSON Schema) | every tick: phi_g, log10_phi_g, gamma, log_beta, gamma_a, log_beta_a, phase_code, column, min_ugv_sep_m |
//! | `/events` | `foxglove.Log` (protobuf) | phase changes and the detection |
//!
//! Scene entities (frame `map`, metres, z up): `columns` and `guard_points` (sent once,
//! and again when the goals change), `ugvs` (cubes), `rays` (each UGV's four sensor rays),
//! `uavs` (spheres, drawn 50 m up), `footprints` (UAV footprint squares while the UAVs
//! are active), `target` (sphere). Chunks are lz4-compressed.
//!
//! The writer uses a private foxglove `Context`, so two exports in one process never
//! mix their channels.

use crate::detection::Tracker;
use crate::error::RecordError;
use crate::output::{Recorder, TickView};
use crate::runbin::Header;
use cordon_core::frame::{Frame, Globals, Goals, Kind};
use cordon_core::metrics::Detection;
use cordon_core::model::Model;
use cordon_core::sensing::rays;
use cordon_core::switching::Phase;
use cordon_core::V2;
use foxglove::schemas::{
    line_primitive, log, Color, CubePrimitive, LinePrimitive, Log, Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, TextPrimitive, Timestamp, Vector3,
};
use foxglove::{
    Channel, ChannelBuilder, Context, McapCompression, McapWriteOptions, McapWriter, McapWriterHandle, PartialMetadata,
    RawChannel, Schema,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

const FRAME: &str = "map";
/// Height at which the UAVs are drawn, m (display only: the model is planar).
const UAV_Z: f64 = 50.0;

const MISSION_SCHEMA: &str = r#"{
  "title": "cordon.Mission",
  "description": "Coordinator globals and world measurements of one tick (DESIGN 2, 5). phi_g, gamma, log_beta, gamma_a, log_beta_a are in the scaled frame.",
  "type": "object",
  "properties": {
    "tick": {"type": "integer"},
    "t": {"type": "number", "description": "simulated time, s"},
    "phase": {"type": "string", "enum": ["assign", "converge", "sweep", "done"]},
    "phase_code": {"type": "integer", "description": "0 assign, 1 converge, 2 sweep, 3 done, 4 transit"},
    "column": {"type": "integer", "description": "1-based leg of the sweep plan (transit or sweep), 0 outside the sweep"},
    "phi_g": {"type": ["number", "null"]},
    "log10_phi_g": {"type": ["number", "null"]},
    "gamma": {"type": ["number", "null"]},
    "log_beta": {"type": ["number", "null"]},
    "gamma_a": {"type": ["number", "null"]},
    "log_beta_a": {"type": ["number", "null"]},
    "min_ugv_sep_m": {"type": ["number", "null"], "description": "minimum pairwise UGV distance, m"},
    "goal_generation": {"type": "integer"}
  }
}"#;

fn ts(t: f64) -> Timestamp {
    let ns = ns(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Simulated time `t` [s] as nanoseconds.
pub(crate) fn ns(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn pose(p: V2, z: f64) -> Option<Pose> {
    Some(Pose {
        position: Some(Vector3 { x: p.x, y: p.y, z }),
        orientation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
    })
}

fn pt(p: V2, z: f64) -> Point3 {
    Point3 { x: p.x, y: p.y, z }
}

fn entity(id: &str, t: f64) -> SceneEntity {
    SceneEntity { timestamp: Some(ts(t)), frame_id: FRAME.into(), id: id.into(), ..Default::default() }
}

fn line_list(points: Vec<Point3>, c: Option<Color>, thickness: f64) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineList as i32,
        pose: pose(V2::zeros(), 0.0),
        thickness,
        scale_invariant: true,
        points,
        color: c,
        ..Default::default()
    }
}

fn square(c: V2, w: f64, z: f64) -> [Point3; 8] {
    let h = 0.5 * w;
    let q =
        [V2::new(c.x - h, c.y - h), V2::new(c.x + h, c.y - h), V2::new(c.x + h, c.y + h), V2::new(c.x - h, c.y + h)];
    [pt(q[0], z), pt(q[1], z), pt(q[1], z), pt(q[2], z), pt(q[2], z), pt(q[3], z), pt(q[3], z), pt(q[0], z)]
}

/// Entities that change rarely: the columns and the guard points (goals).
pub(crate) fn static_entities(g: &Goals, k: &Pending, model: &Model) -> Vec<SceneEntity> {
    let mut cols = entity("columns", k.frame.t);
    let mut pts = Vec::new();
    for (j, c) in model.partition.columns.iter().enumerate() {
        let ctr = V2::new(0.5 * (c.x_min + c.x_max), 0.5 * (c.y_min + c.y_max));
        let q = [
            V2::new(c.x_min, c.y_min),
            V2::new(c.x_max, c.y_min),
            V2::new(c.x_max, c.y_max),
            V2::new(c.x_min, c.y_max),
        ];
        for i in 0..4 {
            pts.push(pt(q[i], 0.0));
            pts.push(pt(q[(i + 1) % 4], 0.0));
        }
        cols.texts.push(TextPrimitive {
            pose: pose(V2::new(ctr.x, c.y_max + 60.0), 0.0),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: color(0.2, 0.2, 0.2, 1.0),
            text: format!("column {}", j + 1),
        });
    }
    cols.lines.push(line_list(pts, color(0.3, 0.3, 0.3, 1.0), 1.5));
    let mut guards = entity("guard_points", k.frame.t);
    for g in &model.partition.guard_points {
        guards.spheres.push(SpherePrimitive {
            pose: pose(*g, 0.0),
            size: Some(Vector3 { x: 12.0, y: 12.0, z: 12.0 }),
            color: color(0.1, 0.6, 0.1, 1.0),
        });
    }
    let mut goals = entity("goals", k.frame.t);
    let mut lines = Vec::new();
    for (v, p) in k.frame.ugvs.iter().zip(&g.points) {
        lines.push(pt(v.pos, 0.2));
        lines.push(pt(*p, 0.2));
    }
    goals.lines.push(line_list(lines, color(0.2, 0.7, 0.2, 0.35), 1.0));
    vec![cols, guards, goals]
}

/// The entities of one tick: vehicles, rays, footprints, the target.
pub(crate) fn tick_entities(k: &Pending, model: &Model) -> Vec<SceneEntity> {
    let s = &model.scenario;
    let mut ugvs = entity("ugvs", k.frame.t);
    let mut ray_pts = Vec::new();
    for v in &k.frame.ugvs {
        let c = if v.alive { color(0.12, 0.35, 0.8, 1.0) } else { color(0.5, 0.5, 0.5, 1.0) };
        ugvs.cubes.push(CubePrimitive {
            pose: pose(v.pos, 5.0),
            size: Some(Vector3 { x: 30.0, y: 30.0, z: 10.0 }),
            color: c,
        });
        if v.alive {
            for r in rays(v.pos, s.ugv.detection_range) {
                ray_pts.push(pt(r.a, 1.0));
                ray_pts.push(pt(r.b, 1.0));
            }
        }
    }
    let mut ray_e = entity("rays", k.frame.t);
    ray_e.lines.push(line_list(ray_pts, color(1.0, 0.55, 0.0, 0.8), 1.0));
    let mut uavs = entity("uavs", k.frame.t);
    let mut fp = Vec::new();
    for v in &k.frame.uavs {
        let c = if v.alive { color(0.85, 0.1, 0.1, 1.0) } else { color(0.5, 0.5, 0.5, 1.0) };
        uavs.spheres.push(SpherePrimitive {
            pose: pose(v.pos, UAV_Z),
            size: Some(Vector3 { x: 25.0, y: 25.0, z: 25.0 }),
            color: c,
        });
        if k.globals.phase.uavs_active() && v.alive {
            fp.extend(square(v.pos, s.uav.footprint_width, 0.5));
        }
    }
    let mut foot = entity("footprints", k.frame.t);
    if !fp.is_empty() {
        foot.lines.push(line_list(fp, color(0.85, 0.1, 0.1, 0.7), 1.5));
    }
    let mut target = entity("target", k.frame.t);
    target.spheres.push(SpherePrimitive {
        pose: pose(k.target, 2.0),
        size: Some(Vector3 { x: 20.0, y: 20.0, z: 20.0 }),
        color: color(0.8, 0.0, 0.8, 1.0),
    });
    vec![ugvs, ray_e, uavs, foot, target]
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

pub(crate) fn mission_json(k: &Pending) -> Vec<u8> {
    let (code, column) = k.globals.phase.code();
    let v = serde_json::json!({
        "tick": k.frame.tick,
        "t": k.frame.t,
        "phase": k.globals.phase.name(),
        "phase_code": code,
        "column": column,
        "phi_g": finite(k.globals.phi_g),
        "log10_phi_g": finite(k.globals.phi_g.log10()),
        "gamma": finite(k.globals.gamma),
        "log_beta": finite(k.globals.log_beta),
        "gamma_a": finite(k.globals.gamma_a),
        "log_beta_a": finite(k.globals.log_beta_a),
        "min_ugv_sep_m": finite(k.min_sep_m),
        "goal_generation": k.globals.goal_generation,
    });
    v.to_string().into_bytes()
}

/// The `/events` text of a new phase; None for the turn between two columns (the
/// next column's sweep follows it, and is the event).
pub(crate) fn phase_message(p: Phase, sw: &cordon_core::switching::Switching) -> Option<String> {
    let leg = |k: u32| sw.columns.get((k as usize).wrapping_sub(1));
    let name = |k: u32| leg(k).map_or(String::new(), |l| format!("column {} {}ward", l.column, l.heading.name()));
    Some(match p {
        Phase::Assign => "assign: UGV goals assigned".into(),
        Phase::Converge => "converge: UGVs drive to their guard points".into(),
        Phase::Transit(1) => format!("go: phi_g below the threshold, UAVs fly to the entry edge of {}", name(1)),
        Phase::Transit(_) => return None,
        Phase::Sweep(1) => format!("UAVs sweep {} (leg 1 of {})", name(1), sw.columns.len()),
        Phase::Sweep(k) => format!("switch: UAVs sweep {} (leg {k} of {})", name(k), sw.columns.len()),
        Phase::Done => "done: the last column's exit edge passed".into(),
    })
}

/// A tick held until the next one comes (the MCAP file), or the one sent now (live).
pub(crate) struct Pending {
    pub(crate) frame: Frame,
    pub(crate) globals: Globals,
    pub(crate) min_sep_m: f64,
    pub(crate) target: V2,
    /// Goal sets seen up to this tick.
    pub(crate) goals: usize,
}

/// The run's three channels (`/scene`, `/events`, `/mission`) on a private foxglove
/// context, whatever the sink: the MCAP file ([`McapRecorder`]) or the live WebSocket
/// server (`crate::live`).
pub(crate) struct Channels {
    /// The private context the channels log into (must live as long as they do).
    _ctx: Arc<Context>,
    scene: Channel<SceneUpdate>,
    events: Channel<Log>,
    mission: Arc<RawChannel>,
}

impl Channels {
    /// The channels on `ctx`.
    pub(crate) fn new(ctx: Arc<Context>) -> Result<Self, foxglove::FoxgloveError> {
        let scene = ChannelBuilder::new("/scene").context(&ctx).build::<SceneUpdate>();
        let events = ChannelBuilder::new("/events").context(&ctx).build::<Log>();
        let mission = ChannelBuilder::new("/mission")
            .message_encoding("json")
            .schema(Schema::new("cordon.Mission", "jsonschema", MISSION_SCHEMA.as_bytes().to_vec()))
            .context(&ctx)
            .build_raw()?;
        Ok(Channels { _ctx: ctx, scene, events, mission })
    }

    /// A line on `/events` at simulated time `t`.
    pub(crate) fn event(&self, t: f64, message: String) {
        let msg = Log {
            timestamp: Some(ts(t)),
            level: log::Level::Info as i32,
            message,
            name: "cordon".into(),
            ..Default::default()
        };
        self.events.log_with_meta(&msg, PartialMetadata::with_log_time(ns(t)));
    }

    /// The detection on `/events`.
    pub(crate) fn detection(&self, d: &Detection) {
        let by = match d.agent.kind {
            Kind::Ugv => "UGV",
            Kind::Uav => "UAV",
        };
        let col = d.column.map(|c| format!(", column {}", c + 1)).unwrap_or_default();
        self.event(
            d.time_s,
            format!("target detected by {by} {} at ({:.1}, {:.1}) m{col}", d.agent.index, d.position.x, d.position.y),
        );
    }

    /// The tick's `/mission` message.
    pub(crate) fn mission(&self, k: &Pending) {
        self.mission.log_with_meta(&mission_json(k), PartialMetadata::with_log_time(ns(k.frame.t)));
    }

    /// A `/scene` update at simulated time `t`.
    pub(crate) fn scene(&self, t: f64, entities: Vec<SceneEntity>) {
        self.scene
            .log_with_meta(&SceneUpdate { deletions: Vec::new(), entities }, PartialMetadata::with_log_time(ns(t)));
    }
}

/// Writes the MCAP file as ticks come (a [`Recorder`]); each tick is written when the
/// next one arrives (the last tick gets a scene of its own), the detection recomputed
/// from the track ([`Tracker`]) or the end record's ([`McapRecorder::finish`]).
pub struct McapRecorder {
    path: PathBuf,
    model: Model,
    writer: McapWriterHandle<BufWriter<File>>,
    ch: Channels,
    every: u64,
    /// The tick not written yet (its buffer is kept when it is written).
    pending: Option<Pending>,
    has_pending: bool,
    goals: Goals,
    goal_sets: usize,
    last_goals: usize,
    last_phase: Option<Phase>,
    tracker: Tracker,
    logged: bool,
}

impl McapRecorder {
    /// Create `out_file` (replaced if it exists) for a run of `model` described by `header`.
    pub fn create(out_file: &Path, model: &Model, header: &Header) -> Result<Self, RecordError> {
        let io = |e: std::io::Error| RecordError::io(out_file, e);
        let fox = |e: foxglove::FoxgloveError| RecordError::Encode {
            what: out_file.display().to_string(),
            why: e.to_string(),
        };
        if let Some(dir) = out_file.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = BufWriter::new(File::create(out_file).map_err(io)?);
        let ctx = Context::new();
        let options = McapWriteOptions::new().compression(Some(McapCompression::Lz4));
        let writer = McapWriter::with_options(options).context(&ctx).create(file).map_err(fox)?;
        let ch = Channels::new(ctx).map_err(fox)?;
        let mut meta = BTreeMap::new();
        meta.insert("scenario_toml".to_string(), header.scenario_toml.clone());
        meta.insert("name".to_string(), header.name.clone());
        meta.insert("seed".to_string(), header.seed.to_string());
        meta.insert("writer".to_string(), header.writer.clone());
        writer.write_metadata("cordon.run", meta).map_err(fox)?;
        Ok(McapRecorder {
            path: out_file.to_path_buf(),
            model: model.clone(),
            writer,
            ch,
            every: header.log_every.max(1),
            pending: None,
            has_pending: false,
            goals: Goals { generation: 0, points: Vec::new() },
            goal_sets: 0,
            last_goals: usize::MAX,
            last_phase: None,
            tracker: Tracker::new(model),
            logged: false,
        })
    }

    fn log_detection(&mut self, d: &Detection) {
        if self.logged {
            return;
        }
        self.logged = true;
        self.ch.detection(d);
    }

    /// Write the pending tick; `last`: it is the run's last.
    fn flush_tick(&mut self, last: bool) {
        if !self.has_pending {
            return;
        }
        self.has_pending = false;
        let Some(k) = self.pending.take() else { return };
        self.ch.mission(&k);
        let changed = self.last_phase != Some(k.globals.phase);
        if changed {
            if let Some(m) = phase_message(k.globals.phase, &self.model.switching) {
                self.ch.event(k.frame.t, m);
            }
            self.last_phase = Some(k.globals.phase);
        }
        if k.frame.tick.is_multiple_of(self.every) || changed || k.goals != self.last_goals || last {
            let mut entities = tick_entities(&k, &self.model);
            if k.goals != self.last_goals {
                entities.extend(static_entities(&self.goals, &k, &self.model));
                self.last_goals = k.goals;
            }
            self.ch.scene(k.frame.t, entities);
        }
        self.pending = Some(k);
    }

    /// Write the last tick and close the file; `detection`: the world's (the end
    /// record's), when known.
    pub fn finish(mut self, detection: Option<Option<Detection>>) -> Result<(), RecordError> {
        self.flush_tick(true);
        let d = match detection {
            Some(d) => d,
            None => self.tracker.finish().cloned(),
        };
        if let Some(d) = d {
            self.log_detection(&d);
        }
        let io = |e: std::io::Error| RecordError::io(&self.path, e);
        let mut out = self
            .writer
            .close()
            .map_err(|e| RecordError::Encode { what: self.path.display().to_string(), why: e.to_string() })?;
        std::io::Write::flush(&mut out).map_err(io)
    }
}

impl Recorder for McapRecorder {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        self.flush_tick(false);
        // the goals of the tick now pending were cloned when it came
        if self.goals != *v.goals {
            self.goals = v.goals.clone();
            self.goal_sets += 1;
        }
        if let Some(d) = self.tracker.push(v.frame, v.globals, v.target).cloned() {
            self.log_detection(&d);
        }
        let mut k = self.pending.take().unwrap_or_else(|| Pending {
            frame: v.frame.clone(),
            globals: *v.globals,
            min_sep_m: v.min_sep_m,
            target: v.target,
            goals: 0,
        });
        k.frame.clone_from(v.frame);
        k.globals = *v.globals;
        k.min_sep_m = v.min_sep_m;
        k.target = v.target;
        k.goals = self.goal_sets;
        self.pending = Some(k);
        self.has_pending = true;
        Ok(())
    }
}
