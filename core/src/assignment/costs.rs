//! Where the solver's costs come from: a stored matrix, or the coordinates themselves
//! (the Euclidean distance computed on the fly, so that no n x n matrix is ever stored).

use crate::geometry::V2;

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Columns come in chunks of 8 to the scan kernels: every per-column array of the solver
/// is this long, the columns past the real ones being "dead" (`v = -inf`).
pub(crate) fn padded(cols: usize) -> usize {
    cols.div_ceil(8) * 8
}

/// The costs of one row, metres, read by the scan kernels.
pub(crate) trait RowCost {
    /// Columns this row has costs for.
    fn len(&self) -> usize;
    /// Cost of column `j < len()`.
    fn at(&self, j: usize) -> f64;
    /// Costs of columns `j0 .. j0 + 8`, each computed exactly as [`RowCost::at`]; the
    /// lanes at `len()` and beyond hold any value (their columns are dead).
    ///
    /// # Safety
    /// `j0 % 8 == 0` and `j0 < len()`, and the CPU has AVX-512F.
    #[cfg(target_arch = "x86_64")]
    unsafe fn at8(&self, j0: usize) -> __m512d;
    /// Lower bounds of [`RowCost::at8`], lane by lane (NaN allowed: "no bound"); cheaper
    /// where a cost is expensive (a sqrt).
    ///
    /// # Safety
    /// As [`RowCost::at8`].
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn lb8(&self, j0: usize) -> __m512d {
        // SAFETY: the caller's contract is that of at8
        unsafe { self.at8(j0) }
    }
    /// Costs of columns `j0 .. j0 + 4`, each computed exactly as [`RowCost::at`]; the
    /// lanes at `len()` and beyond hold any value.
    ///
    /// # Safety
    /// `j0 % 4 == 0` and `j0 < padded(len())`, and the CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    unsafe fn at4(&self, j0: usize) -> __m256d;
}

/// A rows x cols cost source, metres. Rows are guard points, columns vehicles.
pub(crate) trait Costs {
    type Row<'a>: RowCost
    where
        Self: 'a;
    fn rows(&self) -> usize;
    fn cols(&self) -> usize;
    /// Row `i`'s costs.
    fn row(&self, i: usize) -> Self::Row<'_>;
    /// Cost of row `i`, column `j`.
    fn cost(&self, i: usize, j: usize) -> f64 {
        self.row(i).at(j)
    }
}

/// A row of one constant: 0 for the dummy point of a spare vehicle (rectangular problems
/// are squared with such rows).
pub(crate) struct ConstRow(pub f64);

impl RowCost for ConstRow {
    fn len(&self) -> usize {
        usize::MAX
    }
    #[inline(always)]
    fn at(&self, _j: usize) -> f64 {
        self.0
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at8(&self, _j0: usize) -> __m512d {
        _mm512_set1_pd(self.0)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at4(&self, _j0: usize) -> __m256d {
        _mm256_set1_pd(self.0)
    }
}

/// One row of a stored matrix.
pub(crate) struct SliceRow<'a>(pub &'a [f64]);

impl RowCost for SliceRow<'_> {
    fn len(&self) -> usize {
        self.0.len()
    }
    #[inline(always)]
    fn at(&self, j: usize) -> f64 {
        self.0[j]
    }
    /// A masked load past the end of the row (the lanes there read as 0).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at8(&self, j0: usize) -> __m512d {
        let rest = self.0.len() - j0;
        // SAFETY: j0 < len (the caller's contract); past len only masked-off lanes
        unsafe {
            if rest >= 8 {
                _mm512_loadu_pd(self.0.as_ptr().add(j0))
            } else {
                _mm512_maskz_loadu_pd(((1u32 << rest) - 1) as u8, self.0.as_ptr().add(j0))
            }
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at4(&self, j0: usize) -> __m256d {
        let rest = self.0.len().saturating_sub(j0);
        // SAFETY: j0 + 4 <= len, or only the lanes before len are loaded (none if j0 >= len)
        unsafe {
            if rest >= 4 {
                _mm256_loadu_pd(self.0.as_ptr().add(j0))
            } else {
                let lane = |k: usize| if k < rest { -1i64 } else { 0 };
                let mask = _mm256_setr_epi64x(lane(0), lane(1), lane(2), lane(3));
                _mm256_maskload_pd(self.0.as_ptr().wrapping_add(j0), mask)
            }
        }
    }
}

/// A stored, checked matrix: `cost[row][col]`, every row `cols` long.
pub(crate) struct MatrixCosts<'a> {
    pub cost: &'a [Vec<f64>],
    pub cols: usize,
}

impl Costs for MatrixCosts<'_> {
    type Row<'a>
        = SliceRow<'a>
    where
        Self: 'a;
    fn rows(&self) -> usize {
        self.cost.len()
    }
    fn cols(&self) -> usize {
        self.cols
    }
    #[inline]
    fn row(&self, i: usize) -> SliceRow<'_> {
        SliceRow(&self.cost[i][..self.cols])
    }
}

/// Euclidean distances between points (rows) and vehicles (columns), metres, computed
/// exactly as [`super::distance_matrix`] computes them (the same bits).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct EuclidCosts {
    px: Vec<f64>,
    py: Vec<f64>,
    /// Vehicle coordinates, padded to [`padded`] with copies of the last vehicle.
    vx: Vec<f64>,
    vy: Vec<f64>,
    cols: usize,
}

impl EuclidCosts {
    pub fn new(points: &[V2], vehicles: &[V2]) -> Self {
        let cols = vehicles.len();
        let last = vehicles.last().copied().unwrap_or_else(V2::zeros);
        let pad = |f: fn(&V2) -> f64| -> Vec<f64> {
            vehicles.iter().chain(std::iter::repeat_n(&last, padded(cols) - cols)).map(f).collect()
        };
        EuclidCosts {
            px: points.iter().map(|p| p.x).collect(),
            py: points.iter().map(|p| p.y).collect(),
            vx: pad(|v| v.x),
            vy: pad(|v| v.y),
            cols,
        }
    }
}

/// `|(ax, ay) - (bx, by)|` with the operations of nalgebra's `(a - b).norm()`.
#[inline(always)]
pub(crate) fn dist(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let dx = ax - bx;
    let dy = ay - by;
    (dx * dx + dy * dy).sqrt()
}

/// The distances from one point to every vehicle.
pub(crate) struct EuclidRow<'a> {
    x: f64,
    y: f64,
    /// Padded: `padded(cols)` long.
    vx: &'a [f64],
    vy: &'a [f64],
    cols: usize,
}

impl RowCost for EuclidRow<'_> {
    fn len(&self) -> usize {
        self.cols
    }
    #[inline(always)]
    fn at(&self, j: usize) -> f64 {
        dist(self.x, self.y, self.vx[j], self.vy[j])
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at8(&self, j0: usize) -> __m512d {
        // SAFETY: j0 % 8 == 0 and j0 < cols, so j0 + 8 <= padded(cols) = vx.len() = vy.len()
        unsafe {
            let dx = _mm512_sub_pd(_mm512_set1_pd(self.x), _mm512_loadu_pd(self.vx.as_ptr().add(j0)));
            let dy = _mm512_sub_pd(_mm512_set1_pd(self.y), _mm512_loadu_pd(self.vy.as_ptr().add(j0)));
            _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)))
        }
    }
    /// `s * rsqrt14(s) * (1 - 2^-12)` with `s` the squared distance: rsqrt14 is within a
    /// relative 2^-14 of `1 / sqrt(s)` (Intel), so this is below the correctly rounded
    /// sqrt by a relative 2^-13 at least; NaN for s = 0 (no bound).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn lb8(&self, j0: usize) -> __m512d {
        const SHRINK: f64 = 1.0 - 1.0 / 4096.0;
        // SAFETY: j0 % 8 == 0 and j0 < cols, so j0 + 8 <= padded(cols) = vx.len() = vy.len()
        unsafe {
            let dx = _mm512_sub_pd(_mm512_set1_pd(self.x), _mm512_loadu_pd(self.vx.as_ptr().add(j0)));
            let dy = _mm512_sub_pd(_mm512_set1_pd(self.y), _mm512_loadu_pd(self.vy.as_ptr().add(j0)));
            let s = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            _mm512_mul_pd(_mm512_mul_pd(s, _mm512_rsqrt14_pd(s)), _mm512_set1_pd(SHRINK))
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at4(&self, j0: usize) -> __m256d {
        // SAFETY: j0 % 4 == 0 and j0 < padded(cols), so j0 + 4 <= padded(cols) = vx.len()
        unsafe {
            let dx = _mm256_sub_pd(_mm256_set1_pd(self.x), _mm256_loadu_pd(self.vx.as_ptr().add(j0)));
            let dy = _mm256_sub_pd(_mm256_set1_pd(self.y), _mm256_loadu_pd(self.vy.as_ptr().add(j0)));
            _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)))
        }
    }
}

impl Costs for EuclidCosts {
    type Row<'a>
        = EuclidRow<'a>
    where
        Self: 'a;
    fn rows(&self) -> usize {
        self.px.len()
    }
    fn cols(&self) -> usize {
        self.cols
    }
    #[inline]
    fn row(&self, i: usize) -> EuclidRow<'_> {
        let n = padded(self.cols);
        EuclidRow { x: self.px[i], y: self.py[i], vx: &self.vx[..n], vy: &self.vy[..n], cols: self.cols }
    }
}

/// The costs of `inner` with every cost above `limit` replaced by `big` (the bottleneck's
/// "forbidden" pairs).
pub(crate) struct Masked<'c, C> {
    pub inner: &'c C,
    pub limit: f64,
    pub big: f64,
}

/// One row of [`Masked`].
pub(crate) struct MaskedRow<R> {
    inner: R,
    limit: f64,
    big: f64,
}

impl<R: RowCost> RowCost for MaskedRow<R> {
    fn len(&self) -> usize {
        self.inner.len()
    }
    #[inline(always)]
    fn at(&self, j: usize) -> f64 {
        let c = self.inner.at(j);
        if c <= self.limit {
            c
        } else {
            self.big
        }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at8(&self, j0: usize) -> __m512d {
        // SAFETY: the caller's contract is that of inner.at8
        unsafe {
            let c = self.inner.at8(j0);
            _mm512_mask_blend_pd(_mm512_cmple_pd_mask(c, _mm512_set1_pd(self.limit)), _mm512_set1_pd(self.big), c)
        }
    }
    /// `min(big, lb)`: a lower bound of both outcomes (NaN stays NaN: no bound).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn lb8(&self, j0: usize) -> __m512d {
        // SAFETY: the caller's contract is that of inner.lb8
        unsafe { _mm512_min_pd(_mm512_set1_pd(self.big), self.inner.lb8(j0)) }
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn at4(&self, j0: usize) -> __m256d {
        // SAFETY: the caller's contract is that of inner.at4
        unsafe {
            let c = self.inner.at4(j0);
            let le = _mm256_cmp_pd::<_CMP_LE_OQ>(c, _mm256_set1_pd(self.limit));
            _mm256_blendv_pd(_mm256_set1_pd(self.big), c, le)
        }
    }
}

impl<C: Costs> Costs for Masked<'_, C> {
    type Row<'a>
        = MaskedRow<C::Row<'a>>
    where
        Self: 'a;
    fn rows(&self) -> usize {
        self.inner.rows()
    }
    fn cols(&self) -> usize {
        self.inner.cols()
    }
    #[inline]
    fn row(&self, i: usize) -> Self::Row<'_> {
        MaskedRow { inner: self.inner.row(i), limit: self.limit, big: self.big }
    }
}

/// A stored copy of [`EuclidCosts`] for problems small enough (at most
/// [`DenseCosts::MAX_BYTES`]): a load is cheaper than a sqrt. Rows are [`padded`] (the
/// padding holds 0: dead columns).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DenseCosts {
    data: Vec<f64>,
    rows: usize,
    cols: usize,
}

impl DenseCosts {
    /// 32 MiB: n = 2,048 square.
    pub const MAX_BYTES: usize = 32 << 20;

    /// The costs of `e`, if they fit in [`DenseCosts::MAX_BYTES`].
    pub fn of(e: &EuclidCosts) -> Option<Self> {
        let (rows, cols) = (e.rows(), e.cols());
        let stride = padded(cols);
        if rows.checked_mul(stride)?.checked_mul(8)? > Self::MAX_BYTES {
            return None;
        }
        let mut data = vec![0.0; rows * stride];
        for (i, out) in data.chunks_exact_mut(stride.max(1)).enumerate().take(rows) {
            super::kernels::costs_into(&e.row(i), out);
        }
        Some(DenseCosts { data, rows, cols })
    }
}

impl Costs for DenseCosts {
    type Row<'a>
        = SliceRow<'a>
    where
        Self: 'a;
    fn rows(&self) -> usize {
        self.rows
    }
    fn cols(&self) -> usize {
        self.cols
    }
    /// The padded row: its `len()` is `padded(cols)`.
    #[inline]
    fn row(&self, i: usize) -> SliceRow<'_> {
        let stride = padded(self.cols);
        SliceRow(&self.data[i * stride..(i + 1) * stride])
    }
}

/// The costs of a point/vehicle problem: computed on the fly, or stored when small.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PointCosts {
    Euclid(EuclidCosts),
    Dense(DenseCosts),
}

impl PointCosts {
    /// Stored if at most [`DenseCosts::MAX_BYTES`], else on the fly.
    pub fn new(points: &[V2], vehicles: &[V2]) -> Self {
        let e = EuclidCosts::new(points, vehicles);
        match DenseCosts::of(&e) {
            Some(d) => PointCosts::Dense(d),
            None => PointCosts::Euclid(e),
        }
    }
}

/// `$body` with `$c` bound to the concrete costs of a [`PointCosts`] (one
/// monomorphised copy each).
macro_rules! with_costs {
    ($pc:expr, |$c:ident| $body:expr) => {
        match $pc {
            $crate::assignment::costs::PointCosts::Euclid($c) => $body,
            $crate::assignment::costs::PointCosts::Dense($c) => $body,
        }
    };
}
pub(crate) use with_costs;
