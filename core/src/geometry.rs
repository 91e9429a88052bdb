//! Small planar helpers shared by the model.

/// A planar vector or point, metres (or scaled units where stated).
pub type V2 = nalgebra::Vector2<f64>;

/// `sat_v(u) = u * min(1, v / |u|)` (DESIGN 2.2): the vector clipped to length `v`.
pub fn saturate(u: V2, v: f64) -> V2 {
    let n = u.norm();
    if n > v && n > 0.0 {
        u * (v / n)
    } else {
        u
    }
}

/// Axis-aligned rectangle `[x_min, x_max] x [y_min, y_max]`, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
}

impl Rect {
    pub fn width(&self) -> f64 {
        self.x_max - self.x_min
    }
    pub fn height(&self) -> f64 {
        self.y_max - self.y_min
    }
    pub fn contains(&self, p: V2) -> bool {
        p.x >= self.x_min && p.x <= self.x_max && p.y >= self.y_min && p.y <= self.y_max
    }
}

/// Closed segment from `a` to `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub a: V2,
    pub b: V2,
}

fn cross(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

impl Segment {
    pub fn new(a: V2, b: V2) -> Self {
        Segment { a, b }
    }

    /// Whether two closed segments share a point (collinear overlaps included).
    pub fn intersects(&self, o: &Segment) -> bool {
        let d1 = cross(o.b - o.a, self.a - o.a);
        let d2 = cross(o.b - o.a, self.b - o.a);
        let d3 = cross(self.b - self.a, o.a - self.a);
        let d4 = cross(self.b - self.a, o.b - self.a);
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
            return true;
        }
        let on = |p: V2, q: V2, r: V2| {
            // r on segment pq, given collinear
            r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
        };
        (d1 == 0.0 && on(o.a, o.b, self.a))
            || (d2 == 0.0 && on(o.a, o.b, self.b))
            || (d3 == 0.0 && on(self.a, self.b, o.a))
            || (d4 == 0.0 && on(self.a, self.b, o.b))
    }
}

/// The closest pair of `points` at most `within` apart (metres), as `(i, j, distance)`
/// with i < j; None when every pair is farther apart. Cells of side `within` in a hash:
/// O(n) for points that are spread out. Ties go to the lowest (i, j).
pub fn closest_pair_within(points: &[V2], within: f64) -> Option<(usize, usize, f64)> {
    if !(within > 0.0) || !within.is_finite() {
        return None;
    }
    // padded so that rounding in the cell index never separates a pair at `within`
    let cell = within * (1.0 + 1e-9);
    let key = |p: V2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    let mut cells: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
    for (i, p) in points.iter().enumerate() {
        cells.entry(key(*p)).or_default().push(i);
    }
    let mut best: Option<(usize, usize, f64)> = None;
    for (i, p) in points.iter().enumerate() {
        let (cx, cy) = key(*p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(js) = cells.get(&(cx.saturating_add(dx), cy.saturating_add(dy))) else { continue };
                for &j in js.iter().filter(|&&j| j > i) {
                    let d = (p - points[j]).norm();
                    let better = best.is_none_or(|(bi, bj, bd)| d < bd || (d == bd && (i, j) < (bi, bj)));
                    if d <= within && better {
                        best = Some((i, j, d));
                    }
                }
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_pair_within_a_distance() {
        let pts = [V2::new(0.0, 0.0), V2::new(100.0, 0.0), V2::new(250.0, 0.0), V2::new(100.0, 50.0)];
        assert_eq!(closest_pair_within(&pts, 100.0), Some((1, 3, 50.0)));
        assert_eq!(closest_pair_within(&pts, 40.0), None);
        // exactly `within` apart counts
        assert_eq!(closest_pair_within(&pts[..2], 100.0), Some((0, 1, 100.0)));
        assert_eq!(closest_pair_within(&[], 1.0), None);
    }

    #[test]
    fn saturate_clips_only_long_vectors() {
        assert_eq!(saturate(V2::new(3.0, 4.0), 10.0), V2::new(3.0, 4.0));
        let s = saturate(V2::new(30.0, 40.0), 10.0);
        assert!((s.norm() - 10.0).abs() < 1e-12);
        assert_eq!(saturate(V2::zeros(), 1.0), V2::zeros());
    }

    #[test]
    fn segments_cross_touch_and_miss() {
        let s = Segment::new(V2::new(0.0, 0.0), V2::new(2.0, 0.0));
        assert!(s.intersects(&Segment::new(V2::new(1.0, -1.0), V2::new(1.0, 1.0))));
        assert!(s.intersects(&Segment::new(V2::new(2.0, 0.0), V2::new(3.0, 1.0))));
        assert!(!s.intersects(&Segment::new(V2::new(3.0, -1.0), V2::new(3.0, 1.0))));
        assert!(s.intersects(&Segment::new(V2::new(1.0, 0.0), V2::new(5.0, 0.0))));
        assert!(!s.intersects(&Segment::new(V2::new(0.0, 1.0), V2::new(2.0, 1.0))));
    }
}
