//! Checks across keys, and against the derived layout: the scenarios that cannot
//! succeed by construction, as a class (each has a file in tests/bad):
//!
//! - the layout's keys contradict it (a cells layout with columns, a columns layout
//!   without a height);
//! - the run is absurdly long (more than 1e8 ticks);
//! - the fence cannot be built: more guard points than any fleet (checked on the
//!   count, before a single point is made), fewer UGVs than points (a gap);
//! - the goal configuration is itself a collision: two guard points at most R apart;
//! - the sweep cannot cover a column: the UAV formation inside its own protected
//!   radius, footprints narrower than the spacing (gaps between them), a strip
//!   narrower than the column;
//! - the navigation function cannot be evaluated: the protected radius so small in
//!   the scaled frame that beta_ij(R) underflows (DESIGN 2: distances must be O(1));
//! - the initial positions cannot be drawn (no room for the required separations);
//! - the target starts outside the area;
//! - the decentralised auction would replicate an n x n cost matrix in every agent
//!   for thousands of UGVs, or the greedy assignment sort millions of pairs.

use super::check::num;
use super::{AssignmentKind, Ctx, Layout, Scenario, ScenarioError, UavStart, UgvStart, MAX_UGVS};
use crate::collision::Shell;
use crate::geometry::closest_pair_within;
use crate::partition::guard_point_count;

/// Most UGVs the decentralised auction handles: every UGV agent holds the whole cost
/// matrix (n^2 f64; 8 MiB at 1024).
pub const MAX_AUCTION_UGVS: u32 = 1024;

/// Most UGVs the greedy assignment handles: it sorts every (point, UGV) pair (24 bytes
/// each; 100 MiB at 2048).
pub const MAX_GREEDY_UGVS: u32 = 2048;

/// Largest exponent `1/s^2 - 1/a^2` of beta_ij at the protected radius (scaled): above
/// ~709, `exp` overflows and beta(R) is 0 (DESIGN 2.1).
const MAX_SHELL_EXPONENT: f64 = 700.0;

pub(super) fn check(s: &mut Scenario, c: &Ctx) -> Result<(), ScenarioError> {
    layout_keys(s, c)?;
    let r = &s.run;
    if r.max_time / r.dt > 1e8 {
        return Err(c.err("run.max_time", format!("{} s at dt {} is more than 1e8 ticks", r.max_time, r.dt)));
    }
    fence(s, c)?;
    formation(s, c)?;
    shell(c, "ugv", s.ugv.sensing_zone, s.ugv.protected_radius, s.ugv.length_unit)?;
    shell(c, "uav", s.uav.sensing_zone, s.uav.protected_radius, s.uav.length_unit)?;
    room(s, c)?;
    if s.ugv.assignment == AssignmentKind::Greedy && s.ugv.count > MAX_GREEDY_UGVS {
        return Err(c.err(
            "ugv.assignment",
            format!(
                "\"greedy\" with {} UGVs sorts every (point, UGV) pair; allowed up to {MAX_GREEDY_UGVS} UGVs (use \"hungarian\")",
                s.ugv.count
            ),
        ));
    }
    if s.ugv.assignment == AssignmentKind::Auction && s.ugv.count > MAX_AUCTION_UGVS {
        return Err(c.err(
            "ugv.assignment",
            format!(
                "\"auction\" with {} UGVs: every UGV agent would hold the {0} x {0} cost matrix; allowed up to \
                 {MAX_AUCTION_UGVS} UGVs (use \"hungarian\")",
                s.ugv.count
            ),
        ));
    }
    Ok(())
}

/// Keys of one layout are errors in the other; the columns layout needs its own.
fn layout_keys(s: &mut Scenario, c: &Ctx) -> Result<(), ScenarioError> {
    let a = &mut s.area;
    match a.layout {
        Layout::Columns => {
            if a.cells.is_some() {
                return Err(c.err("area.cells", "only for layout = \"cells\"; use area.columns"));
            }
            if a.columns.is_none() {
                return Err(c.err("area.columns", "required (layout = \"columns\")"));
            }
            if a.height.is_none() {
                return Err(c.err("area.height", "required (layout = \"columns\")"));
            }
            a.guard_spacing.get_or_insert(s.ugv.detection_range);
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
            if a.cells.is_none() {
                return Err(c.err("area.cells", "required (layout = \"cells\")"));
            }
        }
    }
    Ok(())
}

fn count_text(n: f64) -> String {
    if n < 1e9 {
        format!("{n}")
    } else {
        format!("{n:.3e}")
    }
}

/// The guard points: their number before anything is built, then enough UGVs, then no
/// two of them inside R of each other; the target's start inside the area.
fn fence(s: &Scenario, c: &Ctx) -> Result<(), ScenarioError> {
    let a = &s.area;
    let n = guard_point_count(&s.layout());
    if !(n <= MAX_UGVS as f64) {
        let (key, detail) = match a.layout {
            Layout::Columns => (
                "area.guard_spacing",
                format!(
                    "area.columns = {}, area.column_width = {} m, area.height = {} m, guard_spacing = {} m",
                    a.count(),
                    num(a.column_width),
                    num(a.height.unwrap_or(0.0)),
                    num(a.guard_spacing.unwrap_or(0.0))
                ),
            ),
            Layout::Cells => (
                "ugv.detection_range",
                format!(
                    "area.cells = {}, area.column_width = {} m, detection_range = {} m: \
                     ceil(column_width / (2 x detection_range)) guards per edge",
                    a.count(),
                    num(a.column_width),
                    num(s.ugv.detection_range)
                ),
            ),
        };
        return Err(c.err(
            key,
            format!("{detail} give {} guard points: allowed at most {MAX_UGVS} (one UGV each)", count_text(n)),
        ));
    }
    let part = s.partition().map_err(|e| c.err("area", e.to_string()))?;
    let points = part.guard_points.len();
    if (s.ugv.count as usize) < points {
        return Err(c.err(
            "ugv.count",
            format!("{} UGVs for {points} guard points: allowed >= {points} (the fence would have a gap)", s.ugv.count),
        ));
    }
    let r = s.ugv.protected_radius;
    if let Some((i, j, d)) = closest_pair_within(&part.guard_points, r) {
        let (p, q) = (part.guard_points[i], part.guard_points[j]);
        return Err(c.err(
            "ugv.protected_radius",
            format!(
                "guard points ({}, {}) and ({}, {}) are {d} m apart: the fence itself would breach the protected \
                 radius; allowed (0, {d}) (or space the guard points wider)",
                p.x, p.y, q.x, q.y
            ),
        ));
    }
    if let Some(p) = s.target.start.point() {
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
    Ok(())
}

/// The line formation sweeps a strip `(n - 1) spacing + footprint` wide with no gap
/// between footprints, outside its own protected radius.
fn formation(s: &Scenario, c: &Ctx) -> Result<(), ScenarioError> {
    let u = &s.uav;
    let w = s.area.column_width;
    let n = u.count as f64;
    if u.count > 1 && u.formation_spacing <= u.protected_radius {
        return Err(c.err(
            "uav.formation_spacing",
            format!(
                "{} puts the formation inside the protected radius: allowed > uav.protected_radius = {}",
                u.formation_spacing, u.protected_radius
            ),
        ));
    }
    if u.count > 1 && u.footprint_width < u.formation_spacing {
        return Err(c.err(
            "uav.footprint_width",
            format!(
                "{} m is narrower than the formation spacing ({} m): the footprints leave gaps; allowed >= \
                 uav.formation_spacing = {}",
                u.footprint_width, u.formation_spacing, u.formation_spacing
            ),
        ));
    }
    let strip = (n - 1.0) * u.formation_spacing + u.footprint_width;
    if strip < w * (1.0 - 1e-12) {
        return Err(c.err(
            "uav.footprint_width",
            format!(
                "strip (uav.count - 1) x formation_spacing + footprint_width = {strip} m is narrower than the column \
                 ({w} m): allowed >= {}",
                w - (n - 1.0) * u.formation_spacing
            ),
        ));
    }
    Ok(())
}

/// beta_ij(R) must be representable in the group's scaled frame.
fn shell(c: &Ctx, group: &str, eps: f64, r: f64, l: f64) -> Result<(), ScenarioError> {
    let (rs, es) = (r / l, eps / l);
    let a = es * es - rs * rs;
    let g = 1.0 / (rs * rs * rs * rs) - 1.0 / (a * a);
    if g <= MAX_SHELL_EXPONENT && Shell::new(eps, r, l).b0 > 0.0 {
        return Ok(());
    }
    // g scales as L^4: the largest L with g <= MAX_SHELL_EXPONENT.
    let per_l4 = 1.0 / r.powi(4) - 1.0 / (eps * eps - r * r).powi(2);
    let l_max = (MAX_SHELL_EXPONENT / per_l4).powf(0.25);
    Err(c.err(
        &format!("{group}.length_unit"),
        format!(
            "{l} m makes the protected radius {rs:.3} in the scaled frame: beta_ij(R) underflows (DESIGN 2: scaled \
             distances must be O(1)); allowed (0, {l_max:.1}]"
        ),
    ))
}

/// Rejection sampling of the initial positions needs room.
fn room(s: &Scenario, c: &Ctx) -> Result<(), ScenarioError> {
    // the eps/2-discs cover at most 1/4 of the region (r >= sqrt(n) eps for a disc), far
    // below the 0.547 at which random sequential placement jams
    let (n, eps) = (s.ugv.count as f64, s.ugv.sensing_zone);
    let need = n * eps * eps;
    match s.ugv.start() {
        UgvStart::Disc { radius, .. } if need > radius * radius => {
            return Err(c.err(
                "ugv.init_radius",
                format!(
                    "{radius} m is too small to place {} UGVs farther apart than {eps} m: allowed >= {:.0}",
                    s.ugv.count,
                    need.sqrt()
                ),
            ));
        }
        UgvStart::Box { size, .. } if std::f64::consts::PI * need > size[0] * size[1] => {
            return Err(c.err(
                "ugv.init_box",
                format!(
                    "{size:?} is too small to place {} UGVs farther apart than {eps} m: allowed width x height >= \
                     pi x ugv.count x ugv.sensing_zone^2 = {:.0} m^2 (a square of {:.0} m)",
                    s.ugv.count,
                    std::f64::consts::PI * need,
                    (std::f64::consts::PI * need).sqrt()
                ),
            ));
        }
        _ => {}
    }
    let u = &s.uav;
    if let UavStart::Box { x, y } = u.start() {
        let box_area = (x[1] - x[0]) * (y[1] - y[0]);
        if (u.count as f64) * 4.0 * u.sensing_zone * u.sensing_zone > box_area {
            return Err(c.err(
                "uav.init_x",
                format!("the UAV box is too small to place {} UAVs farther apart than {} m", u.count, u.sensing_zone),
            ));
        }
    }
    Ok(())
}
