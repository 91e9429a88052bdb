//! Seeded initial conditions (DESIGN 4: `ugv.init_radius`, `uav.init_x/init_y`,
//! `uav.init_speed`, `target.start`).

use crate::geometry::V2;
use crate::rng::{Rng, Stream};
use crate::scenario::Scenario;

/// Everything drawn from the seed before tick 0.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    pub ugv_pos: Vec<V2>,
    pub uav_pos: Vec<V2>,
    pub uav_vel: Vec<V2>,
    pub target_start: V2,
    pub target_heading: f64,
}

/// Points drawn by `draw` until every pair is farther apart than `min_sep`.
/// None when 100 000 draws in a row failed (the scenario validation makes that rare).
/// A draw is tested against the points in the 3 x 3 cells of side `min_sep` around it
/// only: the same decision as testing every point, in O(1).
fn place(n: usize, min_sep: f64, rng: &mut Rng, mut draw: impl FnMut(&mut Rng) -> V2) -> Option<Vec<V2>> {
    let mut pts: Vec<V2> = Vec::with_capacity(n);
    let min2 = min_sep * min_sep;
    let cell = min_sep * (1.0 + 1e-9);
    let key = |p: V2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    while pts.len() < n {
        let mut placed = false;
        for _ in 0..100_000 {
            let c = draw(rng);
            let (cx, cy) = key(c);
            let clear = (-1..=1).all(|dx: i64| {
                (-1..=1).all(|dy: i64| {
                    cells
                        .get(&(cx.saturating_add(dx), cy.saturating_add(dy)))
                        .is_none_or(|v| v.iter().all(|&j| (pts[j] - c).norm_squared() > min2))
                })
            });
            if clear {
                cells.entry((cx, cy)).or_default().push(pts.len());
                pts.push(c);
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(pts)
}

/// Why the initial state cannot be drawn (the scenario's room checks make it rare).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InitError {
    #[error("ugv.init_radius: could not place the UGVs farther apart than ugv.sensing_zone")]
    Ugvs,
    #[error("uav.init_x: could not place the UAVs farther apart than uav.sensing_zone")]
    Uavs,
    #[error(transparent)]
    Partition(#[from] crate::partition::PartitionError),
}

/// The UAVs' initial positions [m] and velocities [m/s], by UAV number: the UAV part of
/// [`initial_state`] on its own stream, so a process that needs only the formation's
/// start (the sweep plan, `crate::switching::SweepPlan`) does not draw the UGVs.
pub fn uav_start(s: &Scenario) -> Result<(Vec<V2>, Vec<V2>), InitError> {
    let mut ra = Rng::new(s.run.seed, Stream::UavInit, 0);
    let (bx, by) = (s.uav.init_x, s.uav.init_y);
    let uav_pos = place(s.uav.count as usize, s.uav.sensing_zone, &mut ra, |r| {
        V2::new(r.range(bx[0], bx[1]), r.range(by[0], by[1]))
    })
    .ok_or(InitError::Uavs)?;
    let v = s.uav.init_speed;
    let uav_vel = (0..s.uav.count).map(|_| V2::new(ra.range(-v, v), ra.range(-v, v))).collect();
    Ok((uav_pos, uav_vel))
}

/// Draw the initial state of `s` (pure function of the scenario and its seed).
pub fn initial_state(s: &Scenario) -> Result<InitialState, InitError> {
    let seed = s.run.seed;
    let mut rg = Rng::new(seed, Stream::UgvInit, 0);
    let r0 = s.ugv.init_radius;
    let ugv_pos = place(s.ugv.count as usize, s.ugv.sensing_zone, &mut rg, |r| {
        // uniform in the disc: sqrt of a uniform radius
        let rad = r0 * r.uniform().sqrt();
        let th = r.range(0.0, std::f64::consts::TAU);
        V2::new(rad * th.cos(), rad * th.sin())
    })
    .ok_or(InitError::Ugvs)?;
    let (uav_pos, uav_vel) = uav_start(s)?;
    let mut rt = Rng::new(seed, Stream::Target, 0);
    let part = s.partition()?;
    let a = part.area;
    let drawn = V2::new(rt.range(a.x_min, a.x_max), rt.range(a.y_min, a.y_max));
    let target_start = s.target.start.point().map(|p| V2::new(p[0], p[1])).unwrap_or(drawn);
    let target_heading = rt.range(0.0, std::f64::consts::TAU);
    Ok(InitialState { ugv_pos, uav_pos, uav_vel, target_start, target_heading })
}
