//! Every scenario key, declared once (DESIGN 4): its section, name, type, default and
//! check. The [`section!`] macro turns each declaration into the resolved struct (what
//! the model reads, and what `resolved.toml` writes), the raw struct (the file as
//! written: every key optional, unknown keys rejected), the key list and the
//! resolution (default, then check). Checks that involve several keys or the derived
//! layout live in `super::cross`.
//!
//! All lengths metres, speeds m/s, times s (README "Scenario keys").

use super::check::{self, *};
use super::{Ctx, ScenarioError};
use crate::target::Motion;
use serde::{Deserialize, Serialize};

/// Most UGVs a scenario may have.
pub const MAX_UGVS: u32 = 16384;
/// Most UAVs a scenario may have.
pub const MAX_UAVS: u32 = 1024;
/// Largest length, metres (10 000 km).
pub const MAX_LEN: f64 = 1e7;

/// Defaults of the tuned keys (DESIGN 6 calibration; see README "Scenario keys").
pub mod defaults {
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
    pub const UAV_LATERAL_LOOKAHEAD: f64 = 1.5;
    pub const UAV_ENTRY_TOLERANCE: f64 = 2.0;
    pub const UAV_ENTRY_RUN_UP: f64 = 250.0;
    pub const UAV_ENTRY_WAIT: f64 = 120.0;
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
    /// `ugv.controller` and `uav.controller`: the paper's laws.
    pub const CONTROLLER: &str = "paper";
}
use defaults as d;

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

impl Start {
    /// The fixed start point, None for `"random"`.
    pub fn point(&self) -> Option<[f64; 2]> {
        match self {
            Start::At(p) => Some(*p),
            Start::Word(_) => None,
        }
    }
}

/// Declares one section: see the module docs. Each key reads
/// `name: Type = default => check;` where the default is `required` or a
/// parenthesised expression that may use the keys declared before it and the
/// section's parameters.
macro_rules! section {
    (@default $c:ident, $key:ident, required) => {
        return Err($c.required($key))
    };
    (@default $c:ident, $key:ident, ($e:expr)) => {
        $e
    };
    (
        $(#[$smeta:meta])*
        $name:ident / $raw:ident = $sname:literal ( $($dep:ident : $depty:ty),* ) {
            $(
                $(#[$fmeta:meta])*
                $field:ident : $ty:ty = $default:tt => $check:expr;
            )*
        }
    ) => {
        $(#[$smeta])*
        #[derive(Debug, Clone, PartialEq, Serialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        #[doc = concat!("`[", $sname, "]` as written: every key optional, unknown keys rejected.")]
        #[derive(Debug, Clone, Default, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $raw {
            $( #[serde(default)] pub $field: Option<$ty>, )*
        }

        impl $name {
            /// The section's name in the file.
            pub const SECTION: &'static str = $sname;
            /// Its keys, in declaration order.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Defaults filled in and every value checked, in declaration order.
            #[allow(unused_variables, clippy::redundant_closure_call)]
            pub(super) fn resolve(raw: &$raw, c: &Ctx, $($dep: $depty),*) -> Result<Self, ScenarioError> {
                $(
                    let key = concat!($sname, ".", stringify!($field));
                    let $field: $ty = match raw.$field.clone() {
                        Some(v) => v,
                        None => section!(@default c, key, $default),
                    };
                    c.check(key, &$field, &$check)?;
                )*
                Ok($name { $($field),* })
            }
        }
    };
}

section! {
    /// `[run]`.
    Run / RawRun = "run" (stem: &str) {
        /// Run name, `[A-Za-z0-9-_.]{1,100}`; default: the file stem.
        name: String = (stem.to_string()) => rule(|n: &String| {
            if !n.is_empty() && n.len() <= 100 && n.chars().all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch)) {
                Ok(())
            } else {
                Err(format!("{n:?}: allowed 1-100 characters of [A-Za-z0-9-_.]"))
            }
        });
        /// RNG seed (initial positions, target).
        seed: u64 = (0) => any();
        /// Integration step, s.
        dt: f64 = (d::DT) => range(open(0.0), closed(1.0));
        /// Simulated time limit, s.
        max_time: f64 = (d::MAX_TIME) => range(open(0.0), closed(1e6));
        /// End the mission when the target is found.
        stop_on_detection: bool = (true) => any();
        /// CSV row every N ticks.
        log_every: u64 = (d::LOG_EVERY) => int(1, 1_000_000_000);
        /// No decision and no sample of the coordinator's reaches an agent after the
        /// assignment: the UGVs agree on the go, the UAVs switch the columns, the laws
        /// need no globals (docs/laws.md "Decentralised decisions").
        decentralised: bool = (false) => any();
    }
}

section! {
    /// `[ugv]`: the ground vehicles.
    Ugv / RawUgv = "ugv" () {
        /// Number of UGVs (>= guard points; the extra are spares).
        count: u32 = required => int(1, MAX_UGVS as u64);
        /// Speed limit, m/s.
        max_speed: f64 = (d::UGV_MAX_SPEED) => range(open(0.0), closed(1e4));
        /// Length of each of the four sensor rays, m.
        detection_range: f64 = (d::UGV_DETECTION_RANGE) => range(open(0.0), closed(MAX_LEN));
        /// eps, collision-avoidance range, m.
        sensing_zone: f64 = (d::UGV_SENSING_ZONE) => range(open(0.0), closed(MAX_LEN));
        /// R, m.
        protected_radius: f64 = (d::UGV_PROTECTED_RADIUS)
            => range(open(0.0), open_key(sensing_zone, "ugv.sensing_zone"));
        /// L of the scaled frame, m.
        length_unit: f64 = (sensing_zone / 2.0) => range(open(0.0), closed(MAX_LEN));
        /// k_g.
        k: f64 = (d::UGV_K) => range(open(0.0), closed(1e3));
        /// K_g, 1/s.
        gain: f64 = (d::UGV_GAIN) => range(open(0.0), closed(1e6));
        /// phi_g of the go (scaled frame).
        go_threshold: f64 = (d::GO_THRESHOLD) => range(open(0.0), closed(1e9));
        /// Who assigns the guard points.
        assignment: AssignmentKind = (AssignmentKind::Hungarian) => any();
        /// The start region's centre, m (default [0, 0], none with start positions;
        /// `super::start`).
        #[serde(skip_serializing_if = "Option::is_none")]
        init_centre: Option<[f64; 2]> = (None) => opt(point(MAX_LEN));
        /// Start positions uniform in this disc around `init_centre`, m (the default
        /// start: 4500).
        #[serde(skip_serializing_if = "Option::is_none")]
        init_radius: Option<f64> = (None) => opt(range(open(0.0), closed(MAX_LEN)));
        /// Start positions uniform in a box `[width, height]` centred on `init_centre`
        /// instead, m.
        #[serde(skip_serializing_if = "Option::is_none")]
        init_box: Option<[f64; 2]> = (None) => opt(size(2.0 * MAX_LEN));
        /// A CSV file of start positions (header `x,y`, one row a UGV), relative to the
        /// scenario file's folder: read into `init_positions`, never written back.
        #[serde(skip_serializing)]
        init_file: Option<String> = (None) => any();
        /// Start positions `[[x, y], ...]` by UGV number, m.
        #[serde(skip_serializing_if = "Option::is_none")]
        init_positions: Option<Vec<[f64; 2]>> = (None) => any();
        /// The UGV control law, by its name in the agent crate's registry
        /// (`cordon_agent::laws`; its own keys in `[ugv.<name>]`).
        controller: String = (d::CONTROLLER.to_string()) => rule(|n: &String| law_name(n));
    }
}

section! {
    /// `[area]`: the partition (DESIGN 2.5). `columns`, `height` and `guard_spacing`
    /// belong to the columns layout, `cells` to the cells layout (`super::cross`).
    Area / RawArea = "area" (ugv: &Ugv) {
        /// `"columns"` (paper IV) or `"cells"` (paper III-A).
        layout: Layout = (Layout::Columns) => any();
        /// Number of columns (columns layout).
        #[serde(skip_serializing_if = "Option::is_none")]
        columns: Option<u32> = (None) => opt(int(1, 1024));
        /// k, for k x k cells (cells layout).
        #[serde(skip_serializing_if = "Option::is_none")]
        cells: Option<u32> = (None) => opt(int(1, 128));
        /// Column width or cell side, m.
        column_width: f64 = required => range(open(0.0), closed(MAX_LEN));
        /// Area height, m (columns layout).
        #[serde(skip_serializing_if = "Option::is_none")]
        height: Option<f64> = (None) => opt(range(open(0.0), closed(MAX_LEN)));
        /// Largest spacing of guard points on an edge, m (columns layout; default
        /// `ugv.detection_range`, at most twice it or the fence has gaps).
        #[serde(skip_serializing_if = "Option::is_none")]
        guard_spacing: Option<f64> = (None) => opt(range(
            open(0.0),
            Bound::Closed(2.0 * ugv.detection_range, Some("2 x ugv.detection_range, or the fence has gaps:"))
        ));
    }
}

section! {
    /// `[uav]`: the aerial vehicles (DESIGN 2.3).
    Uav / RawUav = "uav" (column_width: f64) {
        /// Number of UAVs.
        count: u32 = required => int(1, MAX_UAVS as u64);
        /// Side of each UAV's square footprint, m.
        footprint_width: f64 = (column_width / count as f64) => range(open(0.0), closed(MAX_LEN));
        /// Spacing of the line formation, m.
        formation_spacing: f64 = (column_width / count as f64) => range(open(0.0), closed(MAX_LEN));
        /// V, m/s.
        cruise_speed: f64 = (d::UAV_CRUISE_SPEED) => range(open(0.0), closed(1e4));
        /// kappa, 1/s.
        lateral_gain: f64 = (d::UAV_LATERAL_GAIN) => range(open(0.0), closed(100.0));
        /// tau, s: the lateral error l_k steers on is the one predicted tau ahead from
        /// the mean lateral velocity (docs/laws.md "UAV guidance: the entry-edge
        /// correction"); 0 is the paper's l_k.
        lateral_lookahead: f64 = (d::UAV_LATERAL_LOOKAHEAD) => range(closed(0.0), closed(100.0));
        /// Steer for the next column's centreline as soon as every footprint has left
        /// the column being swept (docs/laws.md "UAV guidance: the entry-edge
        /// correction"); false: at the switch C_k > 0, the paper's.
        early_lateral: bool = (true) => any();
        /// m: the formation flies into the first column at full speed only once its
        /// worst edge and its mean's offset from the centreline are within this; before,
        /// at V tol / error (docs/laws.md "UAV guidance: into formation before the first
        /// column"); inf: at V from the go, the paper's.
        entry_tolerance: f64 = (d::UAV_ENTRY_TOLERANCE) => range(open(0.0), closed(f64::INFINITY));
        /// D, m: how far before the first column's entry edge the formation starts to
        /// slow down for `uav.entry_tolerance` (docs/laws.md "UAV guidance: into formation
        /// before the first column").
        entry_run_up: f64 = (d::UAV_ENTRY_RUN_UP) => range(open(0.0), closed(MAX_LEN));
        /// s: how long a UAV that does not see every other UAV waits in that run-up for
        /// them before it goes on (same section).
        entry_wait: f64 = (d::UAV_ENTRY_WAIT) => range(closed(0.0), closed(1e6));
        /// m of C_k: how far past the edge before the next column, m.
        turn_margin: f64 = (d::UAV_TURN_MARGIN) => range(closed(0.0), closed(MAX_LEN));
        /// eps of the UAV shell, m.
        sensing_zone: f64 = (d::UAV_SENSING_ZONE) => range(open(0.0), closed(MAX_LEN));
        /// R of the UAV shell, m.
        protected_radius: f64 = (d::UAV_PROTECTED_RADIUS)
            => range(open(0.0), open_key(sensing_zone, "uav.sensing_zone"));
        /// L of the UAV scaled frame, m.
        length_unit: f64 = (sensing_zone / 2.0) => range(open(0.0), closed(MAX_LEN));
        /// k_a.
        k: f64 = (d::UAV_K) => range(open(0.0), closed(1e3));
        /// K_a, 1/s^2.
        gain: f64 = (d::UAV_GAIN) => range(open(0.0), closed(1e6));
        /// Limit on |w|, m/s^2; inf = none.
        max_accel: f64 = (f64::INFINITY) => range(open(0.0), closed(f64::INFINITY));
        /// Start position box, x, m (the default start; `super::start`).
        #[serde(skip_serializing_if = "Option::is_none")]
        init_x: Option<[f64; 2]> = (None) => opt(interval(MAX_LEN));
        /// Start position box, y, m.
        #[serde(skip_serializing_if = "Option::is_none")]
        init_y: Option<[f64; 2]> = (None) => opt(interval(MAX_LEN));
        /// Largest absolute initial velocity component, m/s (drawn velocities are
        /// uniform within it; given ones must keep to it).
        init_speed: f64 = (d::UAV_INIT_SPEED) => range(closed(0.0), closed(1e4));
        /// A CSV file of start positions (header `x,y` or `x,y,vx,vy`, one row a UAV),
        /// relative to the scenario file's folder: read into `init_positions`, never
        /// written back.
        #[serde(skip_serializing)]
        init_file: Option<String> = (None) => any();
        /// Start rows `[[x, y], ...]` or `[[x, y, vx, vy], ...]` by UAV number, m and m/s.
        #[serde(skip_serializing_if = "Option::is_none")]
        init_positions: Option<Vec<Vec<f64>>> = (None) => any();
        /// The UAV guidance law, by its name in the agent crate's registry
        /// (`cordon_agent::laws`; its own keys in `[uav.<name>]`).
        controller: String = (d::CONTROLLER.to_string()) => rule(|n: &String| law_name(n));
    }
}

section! {
    /// `[target]` (DESIGN 2.6).
    TargetSpec / RawTarget = "target" () {
        /// How the target moves.
        motion: Motion = (Motion::RandomWalk) => any();
        /// Speed, m/s.
        speed: f64 = (d::TARGET_SPEED) => range(closed(0.0), closed(1e4));
        /// `"random"` (uniform in the area, seeded) or `[x, y]`.
        start: Start = (Start::Word("random".into())) => rule(|s: &Start| match s {
            Start::Word(w) if w != "random" => Err(format!("{w:?}: allowed \"random\" or [x, y]")),
            _ => Ok(()),
        });
        /// Heading diffusion of `random_walk`, rad/sqrt(s).
        turn_rate: f64 = (d::TARGET_TURN_RATE) => range(closed(0.0), closed(100.0));
    }
}

section! {
    /// `[comm]`: what agents see of the other vehicles of their kind.
    Comm / RawComm = "comm" () {
        /// `"central"` or `"local"` (DESIGN 2.2).
        nav: Nav = (Nav::Central) => any();
        /// How many ticks old the neighbours' states are.
        delay_ticks: u32 = (0) => int(0, 10_000);
        /// Probability that one neighbour's update is dropped (the last one is kept).
        drop_prob: f64 = (0.0) => range(closed(0.0), closed(1.0));
        /// No neighbour farther than this is seen, m; inf = unlimited.
        range: f64 = (f64::INFINITY) => check::range(open(0.0), closed(f64::INFINITY));
        /// What a UAV sees of the other UAVs: none farther than this, m (air-to-air links
        /// reach farther than ground ones); default `comm.range`.
        uav_range: f64 = (range) => check::range(open(0.0), closed(f64::INFINITY));
        /// Agents exchange neighbour messages (relayed by the world, one tick late):
        /// set by a law that needs them and by `run.decentralised`.
        messages: bool = (false) => any();
        /// Wall time each agent process spends on top of its step before it publishes
        /// its control, us (to sweep latency with `--clock real`; in lockstep it only
        /// costs wall time; the in-process runner has no wall clock and ignores it).
        compute_delay_us: u32 = (0) => int(0, 10_000_000);
    }
}

/// A law's name as a scenario may spell it (`ugv.controller`, `[ugv.<name>]`): 1-40
/// characters of `[a-z0-9_-]`. Whether a law of that name exists is the registry's
/// check (`cordon_agent::laws::Registry::resolve`), which core cannot see.
pub fn law_name(n: &str) -> Result<(), String> {
    if !n.is_empty()
        && n.len() <= 40
        && n.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "_-".contains(c))
    {
        Ok(())
    } else {
        Err(format!("{n:?}: a controller name is 1-40 characters of [a-z0-9_-]"))
    }
}

/// The file as written: every section and key optional.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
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

/// Every key as `section.key`, in file order (the fuzz tests mutate these).
pub fn all_keys() -> Vec<String> {
    let sections: [(&str, &[&str]); 6] = [
        (Run::SECTION, Run::KEYS),
        (Area::SECTION, Area::KEYS),
        (Ugv::SECTION, Ugv::KEYS),
        (Uav::SECTION, Uav::KEYS),
        (TargetSpec::SECTION, TargetSpec::KEYS),
        (Comm::SECTION, Comm::KEYS),
    ];
    sections.iter().flat_map(|(s, keys)| keys.iter().map(move |k| format!("{s}.{k}"))).collect()
}
