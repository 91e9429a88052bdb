//! Seeded initial conditions (DESIGN 4: the start of each kind of vehicle,
//! `crate::scenario::start`; `uav.init_speed`, `target.start`).

use crate::geometry::V2;
use crate::rng::{Rng, Stream};
use crate::scenario::{Scenario, UavStart, UgvStart};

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
    #[error("ugv.init_box: could not place the UGVs farther apart than ugv.sensing_zone")]
    UgvBox,
    #[error("uav.init_x: could not place the UAVs farther apart than uav.sensing_zone")]
    Uavs,
    #[error(transparent)]
    Partition(#[from] crate::partition::PartitionError),
}

/// The UAVs' initial positions [m] and velocities [m/s], by UAV number: the UAV part of
/// [`initial_state`] on its own stream, so a process that needs only the formation's
/// start (the sweep plan, `crate::switching::SweepPlan`) does not draw the UGVs.
/// Positions are drawn in the box or given (`uav.init_file`, `uav.init_positions`);
/// velocities not given are drawn after them.
pub fn uav_start(s: &Scenario) -> Result<(Vec<V2>, Vec<V2>), InitError> {
    let mut ra = Rng::new(s.run.seed, Stream::UavInit, 0);
    let v = s.uav.init_speed;
    match s.uav.start() {
        UavStart::Box { x: bx, y: by } => {
            let uav_pos = place(s.uav.count as usize, s.uav.sensing_zone, &mut ra, |r| {
                V2::new(r.range(bx[0], bx[1]), r.range(by[0], by[1]))
            })
            .ok_or(InitError::Uavs)?;
            let uav_vel = (0..s.uav.count).map(|_| V2::new(ra.range(-v, v), ra.range(-v, v))).collect();
            Ok((uav_pos, uav_vel))
        }
        UavStart::At(rows) => {
            let uav_pos = rows.iter().map(|r| V2::new(r[0], r[1])).collect();
            let uav_vel = rows
                .iter()
                .map(|r| match r[..] {
                    [_, _, vx, vy] => V2::new(vx, vy),
                    _ => V2::new(ra.range(-v, v), ra.range(-v, v)),
                })
                .collect();
            Ok((uav_pos, uav_vel))
        }
    }
}

/// The UGVs' initial positions [m], by UGV number: drawn in the disc or the box, or given
/// (`ugv.init_file`, `ugv.init_positions`).
pub fn ugv_start(s: &Scenario) -> Result<Vec<V2>, InitError> {
    let mut rg = Rng::new(s.run.seed, Stream::UgvInit, 0);
    let (n, eps) = (s.ugv.count as usize, s.ugv.sensing_zone);
    // the default centre adds nothing, not even to the sign of a zero: the disc at the
    // origin gives the very bits it gave before it had a centre
    let around = |c: V2, p: V2| if c == V2::zeros() { p } else { c + p };
    match s.ugv.start() {
        UgvStart::Disc { centre, radius } => place(n, eps, &mut rg, |r| {
            // uniform in the disc: sqrt of a uniform radius
            let rad = radius * r.uniform().sqrt();
            let th = r.range(0.0, std::f64::consts::TAU);
            around(centre, V2::new(rad * th.cos(), rad * th.sin()))
        })
        .ok_or(InitError::Ugvs),
        UgvStart::Box { centre, size: [w, h] } => {
            place(n, eps, &mut rg, |r| around(centre, V2::new(r.range(-w / 2.0, w / 2.0), r.range(-h / 2.0, h / 2.0))))
                .ok_or(InitError::UgvBox)
        }
        UgvStart::At(p) => Ok(p.iter().map(|q| V2::new(q[0], q[1])).collect()),
    }
}

/// Draw the initial state of `s` (pure function of the scenario and its seed).
pub fn initial_state(s: &Scenario) -> Result<InitialState, InitError> {
    let seed = s.run.seed;
    let ugv_pos = ugv_start(s)?;
    let (uav_pos, uav_vel) = uav_start(s)?;
    let mut rt = Rng::new(seed, Stream::Target, 0);
    let part = s.partition()?;
    let a = part.area;
    let drawn = V2::new(rt.range(a.x_min, a.x_max), rt.range(a.y_min, a.y_max));
    let target_start = s.target.start.point().map(|p| V2::new(p[0], p[1])).unwrap_or(drawn);
    let target_heading = rt.range(0.0, std::f64::consts::TAU);
    Ok(InitialState { ugv_pos, uav_pos, uav_vel, target_start, target_heading })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::parse;

    const PAPER: &str =
        "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 38\n[uav]\ncount = 3\n";

    fn scenario(sets: &[&str]) -> Scenario {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        parse(PAPER, "p.toml", "p", &sets).unwrap()
    }

    /// The disc's draw as it was before the start had a centre, written out.
    fn disc_at_origin(s: &Scenario) -> Vec<V2> {
        let mut rg = Rng::new(s.run.seed, Stream::UgvInit, 0);
        place(s.ugv.count as usize, s.ugv.sensing_zone, &mut rg, |r| {
            let rad = 4500.0 * r.uniform().sqrt();
            let th = r.range(0.0, std::f64::consts::TAU);
            V2::new(rad * th.cos(), rad * th.sin())
        })
        .unwrap()
    }

    fn apart(p: &[V2], eps: f64) -> bool {
        crate::geometry::closest_pair_within(p, eps).is_none()
    }

    #[test]
    fn the_default_disc_draws_the_same_bits_as_before() {
        for seed in 0..5 {
            let s = scenario(&[&format!("run.seed={seed}")]);
            let got = ugv_start(&s).unwrap();
            let want = disc_at_origin(&s);
            assert!(got
                .iter()
                .zip(&want)
                .all(|(a, b)| a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()));
        }
    }

    #[test]
    fn a_disc_and_a_box_around_a_centre_draw_inside_and_apart() {
        let s = scenario(&["ugv.init_centre=[15000.0, -2000.0]", "ugv.init_radius=1500.0"]);
        let p = ugv_start(&s).unwrap();
        assert!(p.iter().all(|q| (q - V2::new(15000.0, -2000.0)).norm() <= 1500.0));
        assert!(apart(&p, 200.0));
        let s = scenario(&["ugv.init_centre=[3000.0, 0.0]", "ugv.init_box=[2200.0, 3000.0]"]);
        let p = ugv_start(&s).unwrap();
        assert!(p.iter().all(|q| (q.x - 3000.0).abs() <= 1100.0 && q.y.abs() <= 1500.0), "{p:?}");
        assert!(apart(&p, 200.0));
        // the whole box is used, not a corner of it
        assert!(p.iter().any(|q| q.x < 2500.0) && p.iter().any(|q| q.x > 3500.0));
        assert!(p.iter().any(|q| q.y < -750.0) && p.iter().any(|q| q.y > 750.0));
    }

    #[test]
    fn given_positions_and_velocities_are_the_start() {
        let ugv: Vec<String> = (0..38).map(|i| format!("[{:?}, 7.0]", i as f64 * 250.0)).collect();
        let s = scenario(&[
            &format!("ugv.init_positions=[{}]", ugv.join(",")),
            "uav.init_positions=[[0.0, -3000.0, 1.0, -2.0], [100.0, -3000.0, 0.0, 0.0], [200.0, -3000.0, 3.0, 4.0]]",
        ]);
        let st = initial_state(&s).unwrap();
        assert_eq!(st.ugv_pos[5], V2::new(1250.0, 7.0));
        assert_eq!(st.uav_pos[2], V2::new(200.0, -3000.0));
        assert_eq!(st.uav_vel, vec![V2::new(1.0, -2.0), V2::zeros(), V2::new(3.0, 4.0)]);
        // positions only: the velocities are drawn within init_speed, and the same each time
        let s = scenario(&["uav.init_positions=[[0.0, -3000.0], [100.0, -3000.0], [200.0, -3000.0]]"]);
        let (p, v) = uav_start(&s).unwrap();
        assert_eq!(p[1], V2::new(100.0, -3000.0));
        assert!(v.iter().all(|w| w.x.abs() <= 22.2 && w.y.abs() <= 22.2) && v.iter().any(|w| w.x != 0.0));
        assert_eq!(uav_start(&s).unwrap().1, v);
    }
}
