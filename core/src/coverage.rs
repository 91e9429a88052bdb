//! Footprint coverage of each column on a raster (DESIGN 2.6 metrics): a cell counts
//! as covered when its centre was inside an active UAV's footprint at some tick.

use crate::geometry::{Rect, V2};

/// Raster cell size, metres.
pub const CELL_M: f64 = 5.0;

/// One bit-raster per column.
#[derive(Debug, Clone)]
pub struct Coverage {
    columns: Vec<(Rect, usize, usize, Vec<bool>)>,
}

impl Coverage {
    pub fn new(columns: &[Rect]) -> Self {
        let columns = columns
            .iter()
            .map(|c| {
                let nx = (c.width() / CELL_M).ceil().max(1.0) as usize;
                let ny = (c.height() / CELL_M).ceil().max(1.0) as usize;
                (*c, nx, ny, vec![false; nx * ny])
            })
            .collect();
        Coverage { columns }
    }

    /// Mark the square footprint of side `width` centred on `c`.
    pub fn mark(&mut self, c: V2, width: f64) {
        let h = 0.5 * width;
        for (r, nx, ny, bits) in &mut self.columns {
            if c.x + h < r.x_min || c.x - h > r.x_max || c.y + h < r.y_min || c.y - h > r.y_max {
                continue;
            }
            let dx = r.width() / *nx as f64;
            let dy = r.height() / *ny as f64;
            // cell i has centre x_min + (i + 0.5) dx; inside when |centre - c.x| <= h
            let lo = |v: f64, o: f64, d: f64, n: usize| (((v - o) / d - 0.5).ceil().max(0.0) as usize).min(n);
            let hi = |v: f64, o: f64, d: f64, n: usize| {
                let x = ((v - o) / d - 0.5).floor();
                if x < 0.0 {
                    0
                } else {
                    ((x as usize) + 1).min(n)
                }
            };
            let (i0, i1) = (lo(c.x - h, r.x_min, dx, *nx), hi(c.x + h, r.x_min, dx, *nx));
            let (j0, j1) = (lo(c.y - h, r.y_min, dy, *ny), hi(c.y + h, r.y_min, dy, *ny));
            for j in j0..j1 {
                bits[j * *nx + i0..j * *nx + i1.max(i0)].iter_mut().for_each(|b| *b = true);
            }
        }
    }

    /// Covered fraction of each column.
    pub fn fractions(&self) -> Vec<f64> {
        self.columns.iter().map(|(_, _, _, b)| b.iter().filter(|x| **x).count() as f64 / b.len() as f64).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_footprint_covers_its_share() {
        let col = Rect { x_min: 0.0, x_max: 100.0, y_min: 0.0, y_max: 100.0 };
        let mut c = Coverage::new(&[col]);
        c.mark(V2::new(25.0, 50.0), 50.0);
        assert!((c.fractions()[0] - 0.25).abs() < 1e-12, "{:?}", c.fractions());
        c.mark(V2::new(75.0, 50.0), 50.0);
        assert!((c.fractions()[0] - 0.5).abs() < 1e-12);
        c.mark(V2::new(50.0, 50.0), 100.0);
        assert!((c.fractions()[0] - 1.0).abs() < 1e-12);
        let mut d = Coverage::new(&[col]);
        d.mark(V2::new(500.0, 50.0), 50.0);
        assert_eq!(d.fractions()[0], 0.0);
    }
}
