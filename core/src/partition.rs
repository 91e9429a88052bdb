//! Workspace partition (paper section III-A and IV, DESIGN 2.5): the columns the UAVs
//! sweep, the fenced edges and the guard points the UGVs hold.

use crate::geometry::{Rect, Segment, V2};

/// How the area is cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layout {
    /// Paper section IV: `columns` columns of width `width`, height `height`; guard
    /// points at most `spacing` apart on every edge.
    Columns { columns: u32, width: f64, height: f64, spacing: f64 },
    /// Paper section III-A: k x k square cells of side `width`; `a = ceil(W / (2 r_d))`
    /// guards evenly spaced on each of the 2k(k+1) edges.
    Cells { k: u32, width: f64, detection_range: f64 },
}

/// The derived layout: everything is centred on the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    pub layout: Layout,
    pub area: Rect,
    /// Columns west to east (the sweep order).
    pub columns: Vec<Rect>,
    /// Fenced edges (every cell or column boundary).
    pub edges: Vec<Segment>,
    pub guard_points: Vec<V2>,
}

/// Why a layout cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PartitionError(pub String);

/// Most guard points a partition may have; [`Partition::new`] refuses more before it
/// allocates anything (the scenario's own limit, one UGV per point, is lower).
pub const MAX_GUARD_POINTS: f64 = (1u64 << 20) as f64;

/// The number of guard points `layout` would have, computed without building it (in
/// f64, so that absurd inputs give a large number or NaN, never an overflow):
/// columns: `(columns + 1)(ceil(H / s) + 1) + 2 columns (ceil(W / s) - 1)`;
/// cells: `2 a k (k + 1)` with `a = ceil(W / (2 r_d))`.
pub fn guard_point_count(layout: &Layout) -> f64 {
    match *layout {
        Layout::Columns { columns, width, height, spacing } => {
            let c = f64::from(columns);
            let per_edge = (height / spacing).ceil() + 1.0;
            let per_row = (width / spacing).ceil();
            (c + 1.0) * per_edge + 2.0 * c * (per_row - 1.0).max(0.0)
        }
        Layout::Cells { k, width, detection_range } => {
            let k = f64::from(k);
            2.0 * (width / (2.0 * detection_range)).ceil() * k * (k + 1.0)
        }
    }
}

/// `n` evenly spaced points from a to b, both ends included (n >= 2).
fn spaced_inclusive(a: V2, b: V2, n: usize) -> impl Iterator<Item = V2> {
    (0..n).map(move |i| a + (b - a) * (i as f64 / (n - 1) as f64))
}

impl Partition {
    pub fn new(layout: Layout) -> Result<Self, PartitionError> {
        let n = guard_point_count(&layout);
        if !(n <= MAX_GUARD_POINTS) {
            return Err(PartitionError(format!("{n} guard points: allowed at most {MAX_GUARD_POINTS}")));
        }
        match layout {
            Layout::Columns { columns, width, height, spacing } => {
                if columns == 0 || !(width > 0.0) || !(height > 0.0) || !(spacing > 0.0) {
                    return Err(PartitionError("columns, width, height and spacing must be positive".into()));
                }
                let c = columns as usize;
                let x0 = -0.5 * width * columns as f64;
                let (y0, y1) = (-0.5 * height, 0.5 * height);
                let area = Rect { x_min: x0, x_max: -x0, y_min: y0, y_max: y1 };
                let per_edge = (height / spacing).ceil() as usize + 1;
                let per_row = (width / spacing).ceil() as usize;
                let mut guard_points = Vec::new();
                let mut edges = Vec::new();
                for j in 0..=c {
                    let x = x0 + j as f64 * width;
                    guard_points.extend(spaced_inclusive(V2::new(x, y0), V2::new(x, y1), per_edge));
                    edges.push(Segment::new(V2::new(x, y0), V2::new(x, y1)));
                }
                let mut cols = Vec::new();
                for j in 0..c {
                    let xa = x0 + j as f64 * width;
                    let xb = xa + width;
                    cols.push(Rect { x_min: xa, x_max: xb, y_min: y0, y_max: y1 });
                    for y in [y1, y0] {
                        for i in 1..per_row {
                            guard_points.push(V2::new(xa + width * i as f64 / per_row as f64, y));
                        }
                        edges.push(Segment::new(V2::new(xa, y), V2::new(xb, y)));
                    }
                }
                Ok(Partition { layout, area, columns: cols, edges, guard_points })
            }
            Layout::Cells { k, width, detection_range } => {
                if k == 0 || !(width > 0.0) || !(detection_range > 0.0) {
                    return Err(PartitionError("cells, width and detection range must be positive".into()));
                }
                let kk = k as usize;
                let a = (width / (2.0 * detection_range)).ceil() as usize;
                let half = 0.5 * width * k as f64;
                let area = Rect { x_min: -half, x_max: half, y_min: -half, y_max: half };
                let mut guard_points = Vec::new();
                let mut edges = Vec::new();
                // a guards at the centres of a equal sub-segments of each edge.
                let mut edge = |p: V2, q: V2| {
                    for i in 0..a {
                        guard_points.push(p + (q - p) * ((i as f64 + 0.5) / a as f64));
                    }
                    edges.push(Segment::new(p, q));
                };
                for line in 0..=kk {
                    let c = -half + line as f64 * width;
                    for cell in 0..kk {
                        let s0 = -half + cell as f64 * width;
                        edge(V2::new(c, s0), V2::new(c, s0 + width)); // vertical
                        edge(V2::new(s0, c), V2::new(s0 + width, c)); // horizontal
                    }
                }
                let columns = (0..kk)
                    .map(|j| {
                        let xa = -half + j as f64 * width;
                        Rect { x_min: xa, x_max: xa + width, y_min: -half, y_max: half }
                    })
                    .collect();
                Ok(Partition { layout, area, columns, edges, guard_points })
            }
        }
    }

    /// Column width W (the UAV strip must cover it).
    pub fn column_width(&self) -> f64 {
        self.columns[0].width()
    }

    /// Index of the column holding p, if p is inside the area.
    pub fn column_of(&self, p: V2) -> Option<usize> {
        if !self.area.contains(p) {
            return None;
        }
        let w = self.column_width();
        let j = ((p.x - self.area.x_min) / w).floor() as usize;
        Some(j.min(self.columns.len() - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensing::ray_covers_point;

    fn paper() -> Partition {
        Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap()
    }

    #[test]
    fn paper_layout_has_38_points() {
        let p = paper();
        assert_eq!(p.guard_points.len(), 38);
        assert_eq!(p.columns.len(), 4);
        assert_eq!(p.area, Rect { x_min: -750.0, x_max: 750.0, y_min: -750.0, y_max: 750.0 });
        // closest pair: 187.5 m (the interior north/south points)
        let mut dmin = f64::INFINITY;
        for (i, a) in p.guard_points.iter().enumerate() {
            for b in &p.guard_points[i + 1..] {
                dmin = dmin.min((a - b).norm());
            }
        }
        assert!((dmin - 187.5).abs() < 1e-9);
    }

    #[test]
    fn the_count_is_known_before_anything_is_built() {
        for l in [
            Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 },
            Layout::Columns { columns: 3, width: 700.0, height: 1000.0, spacing: 250.0 },
            Layout::Columns { columns: 1, width: 100.0, height: 100.0, spacing: 300.0 },
            Layout::Cells { k: 3, width: 1000.0, detection_range: 300.0 },
            Layout::Cells { k: 70, width: 600.0, detection_range: 300.0 },
        ] {
            assert_eq!(guard_point_count(&l), Partition::new(l).unwrap().guard_points.len() as f64, "{l:?}");
        }
        // 1500 m / 1e-5 m: ~7.5e8 points; refused without allocating them
        let absurd = Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 1e-5 };
        assert!(guard_point_count(&absurd) > 7e8);
        assert!(Partition::new(absurd).is_err());
        let tiny_range = Layout::Cells { k: 64, width: 1e7, detection_range: 1e-300 };
        assert!(Partition::new(tiny_range).is_err());
    }

    #[test]
    fn cells_layout_has_2ak_k_plus_1_points() {
        for (k, w, rd) in [(1u32, 600.0, 300.0), (2, 600.0, 300.0), (3, 1000.0, 300.0), (4, 250.0, 300.0)] {
            let p = Partition::new(Layout::Cells { k, width: w, detection_range: rd }).unwrap();
            let a = (w / (2.0 * rd)).ceil() as usize;
            let k = k as usize;
            assert_eq!(p.guard_points.len(), 2 * a * k * (k + 1));
            assert_eq!(p.edges.len(), 2 * k * (k + 1));
        }
    }

    fn assert_no_gap(p: &Partition, range: f64) {
        for e in &p.edges {
            let n = 400;
            for i in 0..=n {
                let q = e.a + (e.b - e.a) * (i as f64 / n as f64);
                assert!(p.guard_points.iter().any(|g| ray_covers_point(*g, range, q)), "gap at {q:?} on {e:?}");
            }
        }
    }

    #[test]
    fn no_fence_gap() {
        assert_no_gap(&paper(), 300.0);
        assert_no_gap(
            &Partition::new(Layout::Columns { columns: 3, width: 700.0, height: 1000.0, spacing: 250.0 }).unwrap(),
            250.0,
        );
        assert_no_gap(&Partition::new(Layout::Cells { k: 3, width: 1000.0, detection_range: 300.0 }).unwrap(), 300.0);
        assert_no_gap(&Partition::new(Layout::Cells { k: 2, width: 500.0, detection_range: 300.0 }).unwrap(), 300.0);
    }

    #[test]
    fn column_lookup() {
        let p = paper();
        assert_eq!(p.column_of(V2::new(-700.0, 0.0)), Some(0));
        assert_eq!(p.column_of(V2::new(750.0, 0.0)), Some(3));
        assert_eq!(p.column_of(V2::new(0.1, 0.0)), Some(2));
        assert_eq!(p.column_of(V2::new(0.0, 800.0)), None);
    }
}
