//! Target sensing (DESIGN 2.6): each UGV's four axis-aligned rays of length
//! `detection_range` from its actual position, and each UAV's square footprint.

use crate::frame::{AgentId, Vehicle};
use crate::geometry::{Segment, V2};

/// The detection rule (DESIGN 2.6), the one the world applies each tick and a recorded
/// run is checked against: on tick t the target moves from `p0` to `p1`;
///
/// - UGV i sees it when the motion segment `[p0, p1]` crosses one of i's four rays of
///   length `range` from its position at t (alive UGVs only; `p1 = None`, the motion
///   not known, skips the UGVs);
/// - UAV j sees it when the UAVs are active and `p0` is inside j's square footprint of
///   side `footprint`;
/// - a UGV wins over a UAV of the same tick; the lowest index wins.
///
/// `near` optionally narrows the UGVs to check to a superset of those within
/// `range + |p1 - p0|` of `p0` (ascending ids, e.g. from [`crate::index::Grid::near`]):
/// no other UGV's rays can reach the segment, so the answer is the same.
#[allow(clippy::too_many_arguments)]
pub fn detect(
    ugvs: &[Vehicle],
    near: Option<&[usize]>,
    uavs: &[Vehicle],
    p0: V2,
    p1: Option<V2>,
    uavs_active: bool,
    range: f64,
    footprint: f64,
) -> Option<AgentId> {
    if let Some(p1) = p1 {
        let seg = Segment::new(p0, p1);
        let hit = |i: usize| ugvs.get(i).is_some_and(|v| v.alive && rays_hit(v.pos, range, &seg));
        let first = match near {
            Some(ids) => ids.iter().copied().find(|&i| hit(i)),
            None => (0..ugvs.len()).find(|&i| hit(i)),
        };
        if let Some(i) = first {
            return Some(AgentId::ugv(i));
        }
    }
    if uavs_active {
        if let Some(j) = uavs.iter().position(|v| v.alive && footprint_contains(v.pos, footprint, p0)) {
            return Some(AgentId::uav(j));
        }
    }
    None
}

/// The four rays (+x, -x, +y, -y) of a UGV at `p`, metres.
pub fn rays(p: V2, range: f64) -> [Segment; 4] {
    [
        Segment::new(p, p + V2::new(range, 0.0)),
        Segment::new(p, p + V2::new(-range, 0.0)),
        Segment::new(p, p + V2::new(0.0, range)),
        Segment::new(p, p + V2::new(0.0, -range)),
    ]
}

/// Whether the target's motion segment crosses one of the UGV's rays.
pub fn rays_hit(p: V2, range: f64, motion: &Segment) -> bool {
    rays(p, range).iter().any(|r| r.intersects(motion))
}

/// Whether q lies on one of the rays of a UGV at p (used by the no-gap checks).
pub fn ray_covers_point(p: V2, range: f64, q: V2) -> bool {
    let d = q - p;
    let tol = 1e-9 * range.max(1.0);
    (d.y.abs() <= tol && d.x.abs() <= range + tol) || (d.x.abs() <= tol && d.y.abs() <= range + tol)
}

/// Whether q is inside the square footprint of side `width` centred on c.
pub fn footprint_contains(c: V2, width: f64, q: V2) -> bool {
    let h = 0.5 * width;
    (q.x - c.x).abs() <= h && (q.y - c.y).abs() <= h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_a_ray_is_seen_and_passing_beyond_its_end_is_not() {
        let g = V2::new(0.0, 0.0);
        let cross = Segment::new(V2::new(100.0, -1.0), V2::new(100.0, 1.0));
        assert!(rays_hit(g, 300.0, &cross));
        let beyond = Segment::new(V2::new(301.0, -1.0), V2::new(301.0, 1.0));
        assert!(!rays_hit(g, 300.0, &beyond));
        let vertical = Segment::new(V2::new(-1.0, -250.0), V2::new(1.0, -250.0));
        assert!(rays_hit(g, 300.0, &vertical));
        assert!(footprint_contains(V2::new(0.0, 0.0), 125.0, V2::new(62.5, -62.0)));
        assert!(!footprint_contains(V2::new(0.0, 0.0), 125.0, V2::new(62.6, 0.0)));
    }
}
