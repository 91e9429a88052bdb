//! The moving target (DESIGN 2.6). It is known to the world only.
//!
//! Every motion stays inside the search area (reflecting at its boundary: the problem
//! is to locate a target *in* the area); `evasive` additionally never leaves the
//! column it starts in (it never crosses a fenced edge: the worst case for the sweep).

use crate::geometry::{Rect, Segment, V2};
use crate::rng::{Rng, Stream};

/// How the target moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// Never moves.
    Static,
    /// Constant heading, reflecting at the area boundary.
    Straight,
    /// Heading random walk (`target.turn_rate` rad/sqrt(s)), reflecting.
    RandomWalk,
    /// Runs straight away from the nearest active UAV; confined to its start column,
    /// and it knows where the UGV sensors look: it never moves across a ray (it holds
    /// still instead), so only the UAV sweep can find it.
    Evasive,
    /// Heads east or west for the nearest interior column edge, crosses it, goes on.
    Crossing,
}

/// Constant data of the target's motion.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetParams {
    pub motion: Motion,
    /// m/s.
    pub speed: f64,
    /// Heading diffusion of `random_walk`, rad / sqrt(s).
    pub turn_rate: f64,
    pub area: Rect,
    pub columns: Vec<Rect>,
}

/// Inset (m) that keeps an evasive target strictly inside its column.
const EVASIVE_INSET: f64 = 0.5;

/// Target state.
#[derive(Debug, Clone)]
pub struct Target {
    pub pos: V2,
    /// Heading, radians from +x.
    pub heading: f64,
    bounds: Rect,
    rng: Rng,
}

fn reflect(pos: &mut V2, heading: &mut f64, r: &Rect) {
    // Fold back into the rectangle (at most a few steps for sane speeds).
    for _ in 0..4 {
        let mut folded = false;
        if pos.x < r.x_min {
            pos.x = 2.0 * r.x_min - pos.x;
            *heading = std::f64::consts::PI - *heading;
            folded = true;
        } else if pos.x > r.x_max {
            pos.x = 2.0 * r.x_max - pos.x;
            *heading = std::f64::consts::PI - *heading;
            folded = true;
        }
        if pos.y < r.y_min {
            pos.y = 2.0 * r.y_min - pos.y;
            *heading = -*heading;
            folded = true;
        } else if pos.y > r.y_max {
            pos.y = 2.0 * r.y_max - pos.y;
            *heading = -*heading;
            folded = true;
        }
        if !folded {
            return;
        }
    }
    pos.x = pos.x.clamp(r.x_min, r.x_max);
    pos.y = pos.y.clamp(r.y_min, r.y_max);
}

impl Target {
    /// A target at `start` with initial `heading`; `seed` feeds its own RNG stream.
    pub fn new(start: V2, heading: f64, p: &TargetParams, seed: u64) -> Self {
        let mut bounds = p.area;
        let mut heading = heading;
        match p.motion {
            Motion::Evasive => {
                let col = p.columns.iter().find(|c| c.contains(start)).copied().unwrap_or(p.area);
                bounds = Rect {
                    x_min: col.x_min + EVASIVE_INSET,
                    x_max: col.x_max - EVASIVE_INSET,
                    y_min: col.y_min + EVASIVE_INSET,
                    y_max: col.y_max - EVASIVE_INSET,
                };
            }
            Motion::Crossing => {
                let mut edges: Vec<f64> = p.columns.iter().skip(1).map(|c| c.x_min).collect();
                if edges.is_empty() {
                    edges = vec![p.area.x_min, p.area.x_max];
                }
                let nearest = edges
                    .iter()
                    .copied()
                    .min_by(|a, b| (a - start.x).abs().total_cmp(&(b - start.x).abs()))
                    .unwrap_or(start.x);
                heading = if nearest >= start.x { 0.0 } else { std::f64::consts::PI };
            }
            _ => {}
        }
        let mut pos = start;
        pos.x = pos.x.clamp(bounds.x_min, bounds.x_max);
        pos.y = pos.y.clamp(bounds.y_min, bounds.y_max);
        Target { pos, heading, bounds, rng: Rng::new(seed, Stream::Target, 1) }
    }

    /// Advance by `dt` seconds. `active_uavs` are the positions of UAVs already flying;
    /// `seen(segment)` tells whether a motion segment would cross a UGV ray (only the
    /// evasive target asks). Returns the new position.
    pub fn step(&mut self, dt: f64, active_uavs: &[V2], p: &TargetParams, seen: impl Fn(&Segment) -> bool) -> V2 {
        let step = p.speed * dt;
        let before = (self.pos, self.heading);
        match p.motion {
            Motion::Static => {}
            Motion::Straight | Motion::Crossing => self.advance(step),
            Motion::RandomWalk => {
                self.heading += p.turn_rate * dt.sqrt() * self.rng.normal();
                self.advance(step);
            }
            Motion::Evasive => {
                let nearest = active_uavs
                    .iter()
                    .copied()
                    .min_by(|a, b| (a - self.pos).norm_squared().total_cmp(&(b - self.pos).norm_squared()));
                match nearest {
                    Some(u) if (self.pos - u).norm() > 0.0 => {
                        let away = (self.pos - u).normalize();
                        let mut q = self.pos + away * step;
                        // slide along the column boundary instead of crossing it
                        q.x = q.x.clamp(self.bounds.x_min, self.bounds.x_max);
                        q.y = q.y.clamp(self.bounds.y_min, self.bounds.y_max);
                        self.heading = away.y.atan2(away.x);
                        self.pos = q;
                    }
                    _ => {
                        self.heading += p.turn_rate * dt.sqrt() * self.rng.normal();
                        self.advance(step);
                    }
                }
                if seen(&Segment::new(before.0, self.pos)) {
                    (self.pos, self.heading) = before;
                }
            }
        }
        self.pos
    }

    fn advance(&mut self, step: f64) {
        self.pos += V2::new(self.heading.cos(), self.heading.sin()) * step;
        reflect(&mut self.pos, &mut self.heading, &self.bounds);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(motion: Motion) -> TargetParams {
        let area = Rect { x_min: -750.0, x_max: 750.0, y_min: -750.0, y_max: 750.0 };
        let columns = (0..4)
            .map(|j| Rect { x_min: -750.0 + 375.0 * j as f64, x_max: -375.0 + 375.0 * j as f64, ..area })
            .collect();
        TargetParams { motion, speed: 5.0, turn_rate: 0.3, area, columns }
    }

    #[test]
    fn every_motion_stays_in_the_area() {
        for m in [Motion::Static, Motion::Straight, Motion::RandomWalk, Motion::Evasive, Motion::Crossing] {
            let p = params(m);
            let mut t = Target::new(V2::new(100.0, 200.0), 0.7, &p, 5);
            let uav = [V2::new(0.0, 0.0)];
            for i in 0..20000 {
                let u: &[V2] = if i > 5000 { &uav } else { &[] };
                let q = t.step(0.05, u, &p, |_| false);
                assert!(p.area.contains(q), "{m:?} left the area at {q:?}");
            }
        }
    }

    #[test]
    fn evasive_never_leaves_its_column_and_runs_away() {
        let p = params(Motion::Evasive);
        let mut t = Target::new(V2::new(100.0, 0.0), 0.0, &p, 9);
        let col = p.columns[2];
        let start = t.pos;
        t.step(1.0, &[V2::new(100.0, -100.0)], &p, |_| false);
        assert!(t.pos.y > start.y + 4.9);
        for _ in 0..5000 {
            let q = t.step(0.05, &[V2::new(0.0, -700.0)], &p, |_| false);
            assert!(q.x > col.x_min && q.x < col.x_max && q.y > col.y_min && q.y < col.y_max);
        }
    }

    #[test]
    fn evasive_holds_still_rather_than_cross_a_ray() {
        let p = params(Motion::Evasive);
        let mut t = Target::new(V2::new(100.0, 0.0), 0.0, &p, 9);
        let start = t.pos;
        for _ in 0..100 {
            t.step(0.05, &[V2::new(100.0, -100.0)], &p, |s| s.b.y > 2.0);
        }
        assert!(t.pos.y <= 2.0 && t.pos.y > start.y);
    }

    #[test]
    fn crossing_heads_for_the_nearest_interior_edge() {
        let p = params(Motion::Crossing);
        let mut t = Target::new(V2::new(-300.0, 0.0), 0.0, &p, 1);
        let x0 = t.pos.x;
        t.step(1.0, &[], &p, |_| false);
        assert!(t.pos.x < x0, "the nearest interior edge of x = -300 is x = -375, to the west");
        let mut t = Target::new(V2::new(-100.0, 0.0), 0.0, &p, 1);
        t.step(1.0, &[], &p, |_| false);
        assert!(t.pos.x > -100.0); // x = 0 is nearest
    }
}
