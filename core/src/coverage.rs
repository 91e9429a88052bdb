//! Footprint coverage of each column on a raster (DESIGN 2.6 metrics): a cell counts
//! as covered when its centre was inside an active UAV's footprint at some tick.
//!
//! The raster is [`CELL_M`] = 5 m, made coarser only when the columns together would
//! need more than [`MAX_CELLS`] cells (areas above ~1,700 km^2), so that no area a
//! scenario may ask for makes the raster allocate without bound: one bit per cell,
//! at most `MAX_CELLS / 8` bytes plus one row per column.

use crate::geometry::{Rect, V2};

/// Raster cell size, metres (the finest; see [`Coverage::cell_m`]).
pub const CELL_M: f64 = 5.0;

/// Most cells of all columns together (2^26: 8 MiB of bits).
pub const MAX_CELLS: f64 = (1u64 << 26) as f64;

/// One column's bit raster, row-major from its south-west corner.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnRaster {
    pub rect: Rect,
    pub nx: usize,
    pub ny: usize,
    words: Vec<u64>,
}

impl ColumnRaster {
    fn new(rect: Rect, cell: f64) -> Self {
        let nx = (rect.width() / cell).ceil().max(1.0) as usize;
        let ny = (rect.height() / cell).ceil().max(1.0) as usize;
        ColumnRaster { rect, nx, ny, words: vec![0; (nx * ny).div_ceil(64)] }
    }

    /// Whether cell (i, j) (column i from the west, row j from the south) is covered.
    pub fn covered(&self, i: usize, j: usize) -> bool {
        let k = j * self.nx + i;
        self.words[k / 64] >> (k % 64) & 1 == 1
    }

    fn set_run(&mut self, from: usize, to: usize) {
        for k in from..to {
            self.words[k / 64] |= 1 << (k % 64);
        }
    }

    /// Mark the square footprint of side `width` centred on `c`.
    pub fn mark(&mut self, c: V2, width: f64) {
        let (r, nx, ny) = (self.rect, self.nx, self.ny);
        let h = 0.5 * width;
        if c.x + h < r.x_min || c.x - h > r.x_max || c.y + h < r.y_min || c.y - h > r.y_max {
            return;
        }
        let dx = r.width() / nx as f64;
        let dy = r.height() / ny as f64;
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
        let (i0, i1) = (lo(c.x - h, r.x_min, dx, nx), hi(c.x + h, r.x_min, dx, nx));
        let (j0, j1) = (lo(c.y - h, r.y_min, dy, ny), hi(c.y + h, r.y_min, dy, ny));
        for j in j0..j1 {
            self.set_run(j * nx + i0, j * nx + i1.max(i0));
        }
    }

    /// Covered fraction.
    pub fn fraction(&self) -> f64 {
        let covered: u64 = self.words.iter().map(|w| u64::from(w.count_ones())).sum();
        covered as f64 / (self.nx * self.ny) as f64
    }

    /// The uncovered cells as rectangles (metres): runs along each row, and rows with
    /// the same runs merged.
    pub fn uncovered(&self) -> Vec<Rect> {
        let dx = self.rect.width() / self.nx as f64;
        let dy = self.rect.height() / self.ny as f64;
        let runs = |j: usize| -> Vec<(usize, usize)> {
            let mut out = Vec::new();
            let mut i = 0;
            while i < self.nx {
                if self.covered(i, j) {
                    i += 1;
                    continue;
                }
                let s = i;
                while i < self.nx && !self.covered(i, j) {
                    i += 1;
                }
                out.push((s, i));
            }
            out
        };
        let mut rects = Vec::new();
        let mut j = 0;
        while j < self.ny {
            let r = runs(j);
            let mut j1 = j + 1;
            while j1 < self.ny && runs(j1) == r {
                j1 += 1;
            }
            for (a, b) in r {
                rects.push(Rect {
                    x_min: self.rect.x_min + a as f64 * dx,
                    x_max: self.rect.x_min + b as f64 * dx,
                    y_min: self.rect.y_min + j as f64 * dy,
                    y_max: self.rect.y_min + j1 as f64 * dy,
                });
            }
            j = j1;
        }
        rects
    }
}

/// One bit-raster per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Coverage {
    cell: f64,
    columns: Vec<ColumnRaster>,
}

impl Coverage {
    pub fn new(columns: &[Rect]) -> Self {
        let area: f64 = columns.iter().map(|c| c.width() * c.height()).sum();
        let cell = CELL_M.max((area / MAX_CELLS).sqrt());
        Coverage { cell, columns: columns.iter().map(|c| ColumnRaster::new(*c, cell)).collect() }
    }

    /// The raster's cell size, metres: [`CELL_M`] unless the area is very large.
    pub fn cell_m(&self) -> f64 {
        self.cell
    }

    /// Mark the square footprint of side `width` centred on `c` in every column.
    pub fn mark(&mut self, c: V2, width: f64) {
        for r in &mut self.columns {
            r.mark(c, width);
        }
    }

    /// Covered fraction of each column.
    pub fn fractions(&self) -> Vec<f64> {
        self.columns.iter().map(ColumnRaster::fraction).collect()
    }

    /// Each column's raster, west to east.
    pub fn rasters(&self) -> &[ColumnRaster] {
        &self.columns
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
        assert_eq!(c.rasters()[0].uncovered().len(), 3, "south rows, the east half of the middle rows, north rows");
        c.mark(V2::new(75.0, 50.0), 50.0);
        assert!((c.fractions()[0] - 0.5).abs() < 1e-12);
        c.mark(V2::new(50.0, 50.0), 100.0);
        assert!((c.fractions()[0] - 1.0).abs() < 1e-12);
        assert!(c.rasters()[0].uncovered().is_empty());
        let mut d = Coverage::new(&[col]);
        d.mark(V2::new(500.0, 50.0), 50.0);
        assert_eq!(d.fractions()[0], 0.0);
    }

    #[test]
    fn the_largest_area_stays_within_the_cell_budget() {
        let huge = Rect { x_min: -5e6, x_max: 5e6, y_min: -5e6, y_max: 5e6 };
        let c = Coverage::new(&[huge, huge]);
        let cells: usize = c.rasters().iter().map(|r| r.nx * r.ny).sum();
        assert!(cells as f64 <= MAX_CELLS * 1.01, "{cells} cells");
        assert!(c.cell_m() > CELL_M);
        let paper = Coverage::new(&[Rect { x_min: 0.0, x_max: 375.0, y_min: 0.0, y_max: 1500.0 }]);
        assert_eq!(paper.cell_m(), CELL_M);
    }
}
