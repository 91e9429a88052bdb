//! The run directory (DESIGN 5): `resolved.toml`, `summary.json`, `mission.csv`,
//! `agents.csv`. Floats are written in shortest round-trip form (Rust's `{}`), so a
//! reader can recompute phi_g exactly.

use cordon_core::frame::{Frame, Globals, Goals, Kind};
use cordon_core::metrics::{Fault, Metrics};
use cordon_core::model::Model;
use cordon_core::switching::Switching;
use serde::{Deserialize, Serialize};

use crate::error::RecordError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub const MISSION_HEADER: &str = "tick,t,phase,column,heading,phi_g,gamma,log_beta,min_ugv_sep_m";
pub const AGENTS_HEADER: &str = "tick,t,id,kind,x,y,vx,vy,goal_x,goal_y";

/// One tick as the recorders see it: frame(t), globals(t), the goals in force, and what
/// the world measured on that tick.
#[derive(Debug, Clone, Copy)]
pub struct TickView<'a> {
    pub frame: &'a Frame,
    pub globals: &'a Globals,
    pub goals: &'a Goals,
    /// Minimum pairwise UGV distance of frame(t), m.
    pub min_sep_m: f64,
    /// Target position at t (known to the world only), m.
    pub target: cordon_core::V2,
}

/// Something that keeps ticks as the run goes (CSV log, run.bin).
pub trait Recorder {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError>;
}

/// Writes `mission.csv` and `agents.csv` as the run goes.
pub struct CsvLog {
    mission: BufWriter<File>,
    agents: BufWriter<File>,
    every: u64,
    /// Each leg of the sweep plan: its column (1-based, west to east) and heading.
    legs: Vec<(u32, &'static str)>,
}

fn io(path: &Path, e: std::io::Error) -> RecordError {
    RecordError::io(path, e)
}

impl CsvLog {
    /// `mission.csv` names the column and heading of each leg of `switching`'s plan.
    pub fn create(dir: &Path, every: u64, switching: &Switching) -> Result<Self, RecordError> {
        let mp = dir.join("mission.csv");
        let ap = dir.join("agents.csv");
        let mut mission = BufWriter::new(File::create(&mp).map_err(|e| io(&mp, e))?);
        let mut agents = BufWriter::new(File::create(&ap).map_err(|e| io(&ap, e))?);
        writeln!(mission, "{MISSION_HEADER}").map_err(|e| io(&mp, e))?;
        writeln!(agents, "{AGENTS_HEADER}").map_err(|e| io(&ap, e))?;
        let legs = switching.columns.iter().map(|l| (l.column, l.heading.name())).collect();
        Ok(CsvLog { mission, agents, every: every.max(1), legs })
    }

    /// Rows of tick t (only every `log_every`-th tick): frame(t), globals(t), the goals.
    pub fn rows(&mut self, f: &Frame, g: &Globals, goals: &Goals, min_sep: f64) -> Result<(), RecordError> {
        if !f.tick.is_multiple_of(self.every) {
            return Ok(());
        }
        let e = |e: std::io::Error| io(Path::new("the CSV log"), e);
        let (column, heading) = self.legs.get((g.phase.leg() as usize).wrapping_sub(1)).copied().unwrap_or((0, ""));
        writeln!(
            self.mission,
            "{},{},{},{},{},{},{},{},{}",
            f.tick,
            f.t,
            g.phase.name(),
            column,
            heading,
            g.phi_g,
            g.gamma,
            g.log_beta,
            min_sep
        )
        .map_err(e)?;
        for (id, v) in f.ugvs.iter().enumerate() {
            let goal = goals.points.get(id).copied().unwrap_or(v.pos);
            writeln!(
                self.agents,
                "{},{},{},ugv,{},{},{},{},{},{}",
                f.tick, f.t, id, v.pos.x, v.pos.y, v.vel.x, v.vel.y, goal.x, goal.y
            )
            .map_err(e)?;
        }
        for (id, v) in f.uavs.iter().enumerate() {
            writeln!(self.agents, "{},{},{},uav,{},{},{},{},,", f.tick, f.t, id, v.pos.x, v.pos.y, v.vel.x, v.vel.y)
                .map_err(e)?;
        }
        Ok(())
    }

    pub fn finish(&mut self) -> Result<(), RecordError> {
        self.mission.flush().map_err(|e| io(Path::new("mission.csv"), e))?;
        self.agents.flush().map_err(|e| io(Path::new("agents.csv"), e))
    }
}

impl Recorder for CsvLog {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        self.rows(v.frame, v.globals, v.goals, v.min_sep_m)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetSummary {
    pub motion: String,
    pub detected: bool,
    pub by: Option<String>,
    pub agent: Option<usize>,
    pub time_s: Option<f64>,
    pub position: Option<[f64; 2]>,
    /// 1-based column.
    pub column: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Latency {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

/// A column below the swept coverage (`summary.columns_not_swept`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnShort {
    pub column: u32,
    pub coverage: f64,
}

/// `summary.sweep_plan`: the first column and heading, and every leg in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    /// `"west"` or `"east"`.
    pub first_column: String,
    /// `"north"` or `"south"`: the first leg's heading.
    pub first_heading: String,
    /// The legs: the column flown (1-based, west to east) and its heading.
    pub legs: Vec<PlanLeg>,
    /// How far the formation's mean was at the go from the first leg's staging point
    /// (its centreline, `uav.entry_run_up` plus half a footprint before its entry edge), m.
    pub transit_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanLeg {
    pub column: u32,
    pub heading: String,
}

impl PlanSummary {
    pub fn new(model: &Model) -> Self {
        use cordon_core::switching::{mean, Side};
        let sw = &model.switching;
        // the formation at the go is where it started (UAVs are inert until then)
        let start = cordon_core::init::uav_start(&model.scenario).map(|(p, _)| mean(p)).ok();
        let staging = sw.columns.first().map(|l| l.staging_point(sw.run_up + 0.5 * sw.footprint));
        let transit_m = match (start, staging) {
            (Some(a), Some(b)) => (b - a).norm(),
            _ => f64::NAN,
        };
        PlanSummary {
            transit_m,
            first_column: match sw.plan.first_column {
                Side::West => "west",
                Side::East => "east",
            }
            .into(),
            first_heading: sw.plan.first_heading.name().into(),
            legs: sw.columns.iter().map(|l| PlanLeg { column: l.column, heading: l.heading.name().into() }).collect(),
        }
    }
}

/// `summary.json` (DESIGN 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub scenario: String,
    pub seed: u64,
    pub mode: String,
    pub guard_points: usize,
    pub ugv_count: usize,
    pub uav_count: usize,
    pub assignment_total_m: Option<f64>,
    pub go_time_s: Option<f64>,
    pub go_time_lower_bound_s: Option<f64>,
    pub sweep_end_time_s: Option<f64>,
    /// Columns whose footprint coverage is at least 99.9 % (`coverage`).
    pub columns_swept: u32,
    /// Every column below that: its number (1-based, west to east) and coverage.
    pub columns_not_swept: Vec<ColumnShort>,
    /// The order the formation flew the columns in, fixed at the go from where it was.
    pub sweep_plan: PlanSummary,
    /// Sweep time of each column (west to east), s (null if not swept to its end).
    pub column_sweep_s: Vec<Option<f64>>,
    pub coverage: Vec<f64>,
    pub min_ugv_separation_m: f64,
    pub shell_breaches: u64,
    pub ugv_distance_m: f64,
    pub uav_distance_m: f64,
    pub target: TargetSummary,
    pub ticks: u64,
    pub wall_time_s: f64,
    /// Every guard point held by a live UGV at the end.
    pub fence_complete: bool,
    /// Guard points without a live UGV at the end.
    pub fence_gaps: Vec<[f64; 2]>,
    pub faults: Vec<Fault>,
    pub rejected_controls: u64,
    /// The run was stopped by SIGINT / SIGTERM before the mission ended.
    pub interrupted: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub processes: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tick_latency_us: Option<Latency>,
    /// Who took each decision of the mission.
    #[serde(default)]
    pub decisions: Decisions,
    /// The neighbour messages and the decentralised run's checks (a run with
    /// `comm.messages` or `run.decentralised`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decentralised: Option<DecentralisedSummary>,
    /// A run on the wall clock (`--clock real`): command ages, stale commands, the
    /// world's schedule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realtime: Option<crate::realtime::RealtimeSummary>,
}

/// Who took each decision (summary.json `decisions`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Decisions {
    pub assignment: String,
    pub go: String,
    pub column_switches: String,
}

/// summary.json `decentralised`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DecentralisedSummary {
    /// `run.decentralised`.
    pub enforced: bool,
    /// Samples of the coordinator's (globals, newer goal sets) that reached an agent
    /// after the assignment, all agents together: 0 in a decentralised run.
    pub coordinator_samples_after_assignment: u64,
    /// When the coordinator, only observing phi_g, would have given the go, s.
    pub observer_go_time_s: Option<f64>,
    /// Messages each live agent sent per tick (1 when it sends every tick).
    pub messages_sent_per_agent_tick: f64,
    /// Messages each live agent perceived per tick (its neighbours', after the knobs).
    pub messages_heard_per_agent_tick: f64,
    /// Message bytes the agents sent per tick (64 each, in their control samples).
    pub message_bytes_sent_per_tick: f64,
    /// Message bytes the agents read per tick from the world's relay.
    pub message_bytes_read_per_tick: f64,
    /// Relative error of the UGVs' phi_g estimates against the coordinator's phi_g
    /// (p50, p99 over every UGV and tick; 1/20-decade bins), if the law makes them.
    pub phi_error_p50: Option<f64>,
    pub phi_error_p99: Option<f64>,
    pub phi_error_samples: u64,
}

impl Summary {
    /// The sweep in words: how many columns were swept (coverage >= 99.9 %), every
    /// other by its number and coverage (the first six), and when the sweep ended.
    pub fn sweep_words(&self) -> String {
        let n = self.coverage.len();
        let end = match self.sweep_end_time_s {
            Some(t) => format!("sweep ended at {t:.1} s"),
            None => "sweep not finished".into(),
        };
        if self.columns_not_swept.is_empty() {
            return format!("all {n} columns swept, {end}");
        }
        const SHOWN: usize = 6;
        let short: Vec<String> = self
            .columns_not_swept
            .iter()
            .take(SHOWN)
            .map(|c| format!("{} ({:.1} %)", c.column, 100.0 * c.coverage))
            .collect();
        let more = self.columns_not_swept.len().saturating_sub(SHOWN);
        let more = if more > 0 { format!(" and {more} more") } else { String::new() };
        let word = if self.columns_not_swept.len() == 1 { "column" } else { "columns" };
        format!("{} of {n} columns swept, {word} {}{more} not, {end}", self.columns_swept, short.join(", "))
    }

    /// The summary of a run from the world's metrics and the fence's gaps at the end.
    pub fn new(model: &Model, m: &Metrics, gaps: &[cordon_core::V2], mode: &str, wall_time_s: f64) -> Self {
        let s = &model.scenario;
        let d = m.detection.as_ref();
        Summary {
            scenario: s.run.name.clone(),
            seed: s.run.seed,
            mode: mode.to_string(),
            guard_points: model.partition.guard_points.len(),
            ugv_count: model.n_ugv(),
            uav_count: model.n_uav(),
            assignment_total_m: m.assignment_total_m,
            go_time_s: m.go_time_s,
            go_time_lower_bound_s: m.go_time_lower_bound_s,
            sweep_end_time_s: m.sweep_end_time_s,
            columns_swept: m.columns_swept(),
            columns_not_swept: m
                .columns_short()
                .into_iter()
                .map(|(column, coverage)| ColumnShort { column, coverage })
                .collect(),
            sweep_plan: PlanSummary::new(model),
            column_sweep_s: m.column_times.iter().map(|(a, b)| a.zip(*b).map(|(a, b)| b - a)).collect(),
            coverage: m.coverage.clone(),
            min_ugv_separation_m: m.min_ugv_separation_m,
            shell_breaches: m.shell_breaches,
            ugv_distance_m: m.ugv_distance_m,
            uav_distance_m: m.uav_distance_m,
            target: TargetSummary {
                motion: serde_json::to_value(s.target.motion)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default(),
                detected: d.is_some(),
                by: d.map(|d| d.agent.kind.name().to_string()),
                agent: d.map(|d| d.agent.index),
                time_s: d.map(|d| d.time_s),
                position: d.map(|d| [d.position.x, d.position.y]),
                column: d.and_then(|d| d.column.map(|c| c + 1)),
            },
            ticks: m.ticks,
            wall_time_s,
            fence_complete: gaps.is_empty(),
            fence_gaps: gaps.iter().map(|p| [p.x, p.y]).collect(),
            faults: m.faults.clone(),
            rejected_controls: m.rejected_controls,
            interrupted: false,
            processes: None,
            tick_latency_us: None,
            decisions: decisions(model),
            decentralised: (model.messages() || s.run.decentralised).then(|| {
                let x = &m.exchange;
                let per = |v: u64| if x.agent_ticks == 0 { 0.0 } else { v as f64 / x.agent_ticks as f64 };
                let ticks = m.ticks.max(1) as f64;
                let bytes = std::mem::size_of::<cordon_core::frame::Msg>() as f64;
                DecentralisedSummary {
                    enforced: s.run.decentralised,
                    coordinator_samples_after_assignment: x.central.iter().map(|&c| u64::from(c)).sum(),
                    observer_go_time_s: x.observer_go_s,
                    messages_sent_per_agent_tick: per(x.sent),
                    messages_heard_per_agent_tick: per(x.heard),
                    message_bytes_sent_per_tick: x.sent as f64 * bytes / ticks,
                    message_bytes_read_per_tick: x.heard as f64 * bytes / ticks,
                    phi_error_p50: x.phi_error.quantile(0.5),
                    phi_error_p99: x.phi_error.quantile(0.99),
                    phi_error_samples: x.phi_error.count(),
                }
            }),
            realtime: None,
        }
    }

    /// Read `dir/summary.json` back.
    pub fn read(dir: &Path) -> Result<Self, RecordError> {
        let p = dir.join("summary.json");
        let text = std::fs::read_to_string(&p).map_err(|e| io(&p, e))?;
        serde_json::from_str(&text)
            .map_err(|e| RecordError::RunBin { file: p.display().to_string(), why: e.to_string() })
    }

    pub fn write(&self, dir: &Path) -> Result<PathBuf, RecordError> {
        let p = dir.join("summary.json");
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| RecordError::Encode { what: "summary.json".into(), why: e.to_string() })?;
        write_atomic(&p, text.as_bytes())?;
        Ok(p)
    }
}

/// Write a file through a temporary sibling and a rename: never a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// `resolved.toml`: the complete effective scenario.
pub fn write_resolved(dir: &Path, model: &Model) -> Result<(), RecordError> {
    write_atomic(&dir.join("resolved.toml"), model.scenario.to_toml().as_bytes())
}

/// Kind names as written in agents.csv.
pub fn kind_name(k: Kind) -> &'static str {
    k.name()
}

/// Who decides what in a run of `model`.
fn decisions(model: &Model) -> Decisions {
    let s = &model.scenario;
    let assignment = match s.ugv.assignment {
        cordon_core::scenario::AssignmentKind::Auction => "ugv agents (auction)".to_string(),
        k => format!(
            "coordinator ({})",
            serde_json::to_value(k).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
        ),
    };
    if s.run.decentralised {
        Decisions {
            assignment,
            go: "ugv agents (max-consensus on their not-yet ticks)".into(),
            column_switches: "uav agents (C_k on the UAVs they perceive)".into(),
        }
    } else {
        Decisions { assignment, go: "coordinator (global phi_g)".into(), column_switches: "coordinator (C_k)".into() }
    }
}
