//! AVX-512 and AVX2 versions of the scans of [`super::kernels`], chosen at run time.
//!
//! The column arrays are padded to chunks of 8 (dead columns, `w = -inf`), so there is
//! no scalar tail. Eight lanes each hold a running minimum (and second minimum) with its
//! column over the columns `j` with `j % 8 == lane`; the lanes are merged by (value,
//! column index). Per column the arithmetic is that of the portable loops, so the
//! answers are the same bits.

use std::arch::x86_64::*;

use super::costs::RowCost;
use super::jv::NONE;
use super::kernels::{allowed, Level, Min2};

/// AVX-512F present (and allowed).
#[inline(always)]
fn avx512() -> bool {
    allowed(Level::Avx512) && is_x86_feature_detected!("avx512f")
}

/// Per-lane state of a running minimum pair.
struct Lanes {
    m1: [f64; 8],
    m2: [f64; 8],
    ix: [usize; 8],
}

impl Lanes {
    fn merge(&self) -> Min2 {
        let mut best = 0;
        for k in 1..8 {
            if self.m1[k] < self.m1[best] || (self.m1[k] == self.m1[best] && self.ix[k] < self.ix[best]) {
                best = k;
            }
        }
        let mut u2 = self.m2[best];
        for k in 0..8 {
            if k != best && self.m1[k] < u2 {
                u2 = self.m1[k];
            }
        }
        let u1 = self.m1[best];
        Min2 { u1, j1: if u1 < f64::INFINITY { self.ix[best] } else { NONE }, u2 }
    }
}

/// [`super::kernels::min2`] if the CPU has AVX-512F or AVX2.
#[inline]
pub(crate) fn min2<R: RowCost>(r: &R, w: &[f64]) -> Option<Min2> {
    debug_assert!(w.len().is_multiple_of(8));
    if avx512() {
        // SAFETY: AVX-512F is present; w is padded to r's columns (checked by the caller).
        return Some(unsafe { min2_512(r, w) });
    }
    if is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present; w is padded to r's columns (checked by the caller).
        return Some(unsafe { min2_256(r, w) });
    }
    None
}

/// [`super::kernels::relax`] if the CPU has AVX-512F or AVX2.
#[inline]
pub(crate) fn relax<const MAX: bool, R: RowCost>(
    r: &R,
    base: f64,
    i: usize,
    w: &[f64],
    d: &mut [f64],
    pred: &mut [usize],
) -> Option<(f64, usize)> {
    debug_assert!(w.len().is_multiple_of(8) && d.len() == w.len() && pred.len() == w.len());
    if avx512() {
        // SAFETY: AVX-512F is present; the slices are padded to r's columns (caller).
        return Some(unsafe { relax_512::<MAX, R>(r, base, i, w, d, pred) });
    }
    if is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present; the slices are padded to r's columns (caller).
        return Some(unsafe { relax_256::<MAX, R>(r, base, i, w, d, pred) });
    }
    None
}

/// Sequential semantics (the portable loop's), with chunks of 8 skipped when their
/// lower bounds show that no column in them is below the running second minimum.
#[target_feature(enable = "avx512f")]
unsafe fn min2_512<R: RowCost>(r: &R, w: &[f64]) -> Min2 {
    let full = w.len();
    let mut m = Min2 { u1: f64::INFINITY, j1: NONE, u2: f64::INFINITY };
    let mut t = _mm512_set1_pd(f64::INFINITY);
    let mut h8 = [0.0; 8];
    let mut j0 = 0;
    while j0 < full {
        let wv = _mm512_loadu_pd(w.as_ptr().add(j0));
        let lb = _mm512_sub_pd(r.lb8(j0), wv);
        if _mm512_cmp_pd_mask::<_CMP_NGE_UQ>(lb, t) != 0 {
            let h = _mm512_sub_pd(r.at8(j0), wv);
            let mut cand = _mm512_cmplt_pd_mask(h, t);
            if cand != 0 {
                _mm512_storeu_pd(h8.as_mut_ptr(), h);
                while cand != 0 {
                    let k = cand.trailing_zeros() as usize;
                    cand &= cand - 1;
                    let hk = h8[k];
                    if hk < m.u1 {
                        m.u2 = m.u1;
                        m.u1 = hk;
                        m.j1 = j0 + k;
                    } else if hk < m.u2 {
                        m.u2 = hk;
                    }
                }
                t = _mm512_set1_pd(m.u2);
            }
        }
        j0 += 8;
    }
    m
}

#[target_feature(enable = "avx2")]
unsafe fn min2_256<R: RowCost>(r: &R, w: &[f64]) -> Min2 {
    let full = w.len();
    let inf = _mm256_set1_pd(f64::INFINITY);
    let none = _mm256_set1_epi64x(NONE as i64);
    let (mut m1a, mut m2a, mut ixa) = (inf, inf, none);
    let (mut m1b, mut m2b, mut ixb) = (inf, inf, none);
    let mut ja = _mm256_setr_epi64x(0, 1, 2, 3);
    let mut jb = _mm256_setr_epi64x(4, 5, 6, 7);
    let eight = _mm256_set1_epi64x(8);
    let mut j0 = 0;
    while j0 < full {
        for (half, m1, m2, ix, jv) in
            [(0, &mut m1a, &mut m2a, &mut ixa, &mut ja), (4, &mut m1b, &mut m2b, &mut ixb, &mut jb)]
        {
            let h = _mm256_sub_pd(r.at4(j0 + half), _mm256_loadu_pd(w.as_ptr().add(j0 + half)));
            let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(h, *m1);
            *m2 = _mm256_blendv_pd(_mm256_min_pd(h, *m2), *m1, lt);
            *ix = _mm256_castpd_si256(_mm256_blendv_pd(_mm256_castsi256_pd(*ix), _mm256_castsi256_pd(*jv), lt));
            *m1 = _mm256_blendv_pd(*m1, h, lt);
            *jv = _mm256_add_epi64(*jv, eight);
        }
        j0 += 8;
    }
    let mut l = Lanes { m1: [0.0; 8], m2: [0.0; 8], ix: [0; 8] };
    _mm256_storeu_pd(l.m1.as_mut_ptr(), m1a);
    _mm256_storeu_pd(l.m1.as_mut_ptr().add(4), m1b);
    _mm256_storeu_pd(l.m2.as_mut_ptr(), m2a);
    _mm256_storeu_pd(l.m2.as_mut_ptr().add(4), m2b);
    _mm256_storeu_si256(l.ix.as_mut_ptr().cast(), ixa);
    _mm256_storeu_si256(l.ix.as_mut_ptr().add(4).cast(), ixb);
    l.merge()
}

/// Lanes of a running minimum with its column (the second minimum unused).
fn relax_merge(l: &Lanes) -> (f64, usize) {
    let m = l.merge();
    (m.u1, m.j1)
}

/// `combine::<MAX>` on 8 lanes (`_mm512_max_pd(a, b)` is `a > b ? a : b`, the
/// portable `combine`).
#[inline(always)]
unsafe fn combine8<const MAX: bool>(base: __m512d, c: __m512d, w: __m512d) -> __m512d {
    if MAX {
        _mm512_max_pd(base, _mm512_sub_pd(c, w))
    } else {
        _mm512_sub_pd(_mm512_add_pd(base, c), w)
    }
}

/// `combine::<MAX>` on 4 lanes.
#[inline(always)]
unsafe fn combine4<const MAX: bool>(base: __m256d, c: __m256d, w: __m256d) -> __m256d {
    if MAX {
        _mm256_max_pd(base, _mm256_sub_pd(c, w))
    } else {
        _mm256_sub_pd(_mm256_add_pd(base, c), w)
    }
}

#[target_feature(enable = "avx512f")]
unsafe fn relax_512<const MAX: bool, R: RowCost>(
    r: &R,
    base: f64,
    i: usize,
    w: &[f64],
    d: &mut [f64],
    pred: &mut [usize],
) -> (f64, usize) {
    let full = w.len();
    let basev = _mm512_set1_pd(base);
    let iv = _mm512_set1_epi64(i as i64);
    let mut m = _mm512_set1_pd(f64::INFINITY);
    let mut ix = _mm512_set1_epi64(NONE as i64);
    let mut jv = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7);
    let eight = _mm512_set1_epi64(8);
    let mut j0 = 0;
    while j0 < full {
        let wv = _mm512_loadu_pd(w.as_ptr().add(j0));
        let dp = d.as_mut_ptr().add(j0);
        let mut dv = _mm512_loadu_pd(dp);
        // lanes that may improve: combine is monotone in c and rounding is monotone
        let may = _mm512_cmp_pd_mask::<_CMP_NGE_UQ>(combine8::<MAX>(basev, r.lb8(j0), wv), dv);
        if may != 0 {
            let h = combine8::<MAX>(basev, r.at8(j0), wv);
            let lt = _mm512_cmplt_pd_mask(h, dv);
            dv = _mm512_mask_blend_pd(lt, dv, h);
            _mm512_storeu_pd(dp, dv);
            _mm512_mask_storeu_epi64(pred.as_mut_ptr().add(j0).cast(), lt, iv);
        }
        let better = _mm512_cmplt_pd_mask(dv, m);
        m = _mm512_mask_blend_pd(better, m, dv);
        ix = _mm512_mask_blend_epi64(better, ix, jv);
        jv = _mm512_add_epi64(jv, eight);
        j0 += 8;
    }
    // the smallest value, and the lowest column among the lanes holding it
    let best = _mm512_reduce_min_pd(m);
    if best == f64::INFINITY {
        return (best, NONE);
    }
    let at = _mm512_cmpeq_pd_mask(m, _mm512_set1_pd(best));
    (best, _mm512_mask_reduce_min_epu64(at, ix) as usize)
}

#[target_feature(enable = "avx2")]
unsafe fn relax_256<const MAX: bool, R: RowCost>(
    r: &R,
    base: f64,
    i: usize,
    w: &[f64],
    d: &mut [f64],
    pred: &mut [usize],
) -> (f64, usize) {
    let full = w.len();
    let basev = _mm256_set1_pd(base);
    let iv = _mm256_set1_epi64x(i as i64);
    let inf = _mm256_set1_pd(f64::INFINITY);
    let none = _mm256_set1_epi64x(NONE as i64);
    let (mut ma, mut ixa, mut ja) = (inf, none, _mm256_setr_epi64x(0, 1, 2, 3));
    let (mut mb, mut ixb, mut jb) = (inf, none, _mm256_setr_epi64x(4, 5, 6, 7));
    let eight = _mm256_set1_epi64x(8);
    let mut j0 = 0;
    while j0 < full {
        for (half, m, ix, jv) in [(0, &mut ma, &mut ixa, &mut ja), (4, &mut mb, &mut ixb, &mut jb)] {
            let j = j0 + half;
            let h = combine4::<MAX>(basev, r.at4(j), _mm256_loadu_pd(w.as_ptr().add(j)));
            let dp = d.as_mut_ptr().add(j);
            let mut dv = _mm256_loadu_pd(dp);
            let lt = _mm256_cmp_pd::<_CMP_LT_OQ>(h, dv);
            dv = _mm256_blendv_pd(dv, h, lt);
            _mm256_storeu_pd(dp, dv);
            _mm256_maskstore_epi64(pred.as_mut_ptr().add(j).cast(), _mm256_castpd_si256(lt), iv);
            let better = _mm256_cmp_pd::<_CMP_LT_OQ>(dv, *m);
            *m = _mm256_blendv_pd(*m, dv, better);
            *ix = _mm256_castpd_si256(_mm256_blendv_pd(_mm256_castsi256_pd(*ix), _mm256_castsi256_pd(*jv), better));
            *jv = _mm256_add_epi64(*jv, eight);
        }
        j0 += 8;
    }
    let mut l = Lanes { m1: [0.0; 8], m2: [f64::INFINITY; 8], ix: [0; 8] };
    _mm256_storeu_pd(l.m1.as_mut_ptr(), ma);
    _mm256_storeu_pd(l.m1.as_mut_ptr().add(4), mb);
    _mm256_storeu_si256(l.ix.as_mut_ptr().cast(), ixa);
    _mm256_storeu_si256(l.ix.as_mut_ptr().add(4).cast(), ixb);
    relax_merge(&l)
}

/// [`super::kernels::costs_into`] if the CPU has AVX-512F (true: done).
pub(crate) fn costs_into<R: RowCost>(r: &R, out: &mut [f64]) -> bool {
    debug_assert!(out.len().is_multiple_of(8));
    if !avx512() {
        return false;
    }
    // SAFETY: AVX-512F is present; out is padded to r's columns (checked by the caller).
    unsafe { costs_into_512(r, out) };
    let n = r.len();
    // the padding lanes got costs too: 0 there
    for o in &mut out[n..] {
        *o = 0.0;
    }
    true
}

#[target_feature(enable = "avx512f")]
unsafe fn costs_into_512<R: RowCost>(r: &R, out: &mut [f64]) {
    let mut j0 = 0;
    while j0 < out.len() {
        _mm512_storeu_pd(out.as_mut_ptr().add(j0), r.at8(j0));
        j0 += 8;
    }
}
