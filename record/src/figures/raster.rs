//! The footprint coverage raster of each column, with the world's rule
//! (`cordon_core::coverage`): a `CELL_M` cell is covered when its centre was inside an
//! active UAV's footprint on some tick of the sweep (`Globals::phase` = `Sweep(_)`).
//! core's `Coverage` keeps its bits private, so the figure rebuilds them here, and
//! draws the uncovered cells merged into rectangles.

use crate::runbin::Run;
use cordon_core::coverage::{Coverage, CELL_M};
use cordon_core::geometry::Rect;
use cordon_core::model::Model;
use cordon_core::switching::Phase;
use cordon_core::V2;

/// One column's bit raster, row-major from its south-west corner.
#[derive(Debug, Clone)]
pub struct ColumnRaster {
    pub rect: Rect,
    pub nx: usize,
    pub ny: usize,
    pub bits: Vec<bool>,
}

impl ColumnRaster {
    fn new(rect: Rect) -> Self {
        let nx = (rect.width() / CELL_M).ceil().max(1.0) as usize;
        let ny = (rect.height() / CELL_M).ceil().max(1.0) as usize;
        ColumnRaster { rect, nx, ny, bits: vec![false; nx * ny] }
    }

    fn mark(&mut self, c: V2, width: f64) {
        let (r, nx, ny) = (self.rect, self.nx, self.ny);
        let h = 0.5 * width;
        if c.x + h < r.x_min || c.x - h > r.x_max || c.y + h < r.y_min || c.y - h > r.y_max {
            return;
        }
        let dx = r.width() / nx as f64;
        let dy = r.height() / ny as f64;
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
            self.bits[j * nx + i0..j * nx + i1.max(i0)].iter_mut().for_each(|b| *b = true);
        }
    }

    /// Covered fraction.
    pub fn fraction(&self) -> f64 {
        self.bits.iter().filter(|b| **b).count() as f64 / self.bits.len() as f64
    }

    /// The uncovered cells as rectangles (metres): runs along each row, and rows with
    /// the same runs merged.
    pub fn uncovered(&self) -> Vec<Rect> {
        let dx = self.rect.width() / self.nx as f64;
        let dy = self.rect.height() / self.ny as f64;
        let runs = |j: usize| -> Vec<(usize, usize)> {
            let row = &self.bits[j * self.nx..(j + 1) * self.nx];
            let mut out = Vec::new();
            let mut i = 0;
            while i < row.len() {
                if row[i] {
                    i += 1;
                    continue;
                }
                let s = i;
                while i < row.len() && !row[i] {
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

/// The sweep's rasters (one per column) and core's fractions of the same footprints.
pub fn sweep_coverage(run: &Run, model: &Model) -> (Vec<ColumnRaster>, Vec<f64>) {
    let cols = &model.partition.columns;
    let fw = model.scenario.uav.footprint_width;
    let mut rasters: Vec<ColumnRaster> = cols.iter().map(|c| ColumnRaster::new(*c)).collect();
    let mut core = Coverage::new(cols);
    for k in run.ticks.iter().filter(|k| matches!(k.phase, Phase::Sweep(_))) {
        for v in &k.uavs {
            rasters.iter_mut().for_each(|r| r.mark(v.pos, fw));
            core.mark(v.pos, fw);
        }
    }
    (rasters, core.fractions())
}
