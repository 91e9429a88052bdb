//! The two dense scans the solver spends its time in: [`min2`] (a row's cheapest and
//! second cheapest reduced cost: an auction bid) and [`relax`] (a Dijkstra row scan).
//! On x86-64 they run as AVX-512 or AVX2 code when the CPU has it (see `simd_x86`),
//! else as the portable loops below.
//!
//! Every variant computes each column's value with the same IEEE operations in the
//! same order (a sqrt is correctly rounded at any width, and Rust never fuses a multiply
//! and an add), and the answers are defined by (value, column index) alone: the lowest
//! index wins a tie. So the results are bit-identical whichever variant runs.

use super::costs::{padded, RowCost};
use super::jv::NONE;

/// The smallest and the second smallest of `c_j - w_j` over the columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Min2 {
    /// Smallest value.
    pub u1: f64,
    /// Its column, the lowest index among equal values (NONE if every value is +inf).
    pub j1: usize,
    /// Second smallest value (equal to `u1` on a tie; +inf with fewer than two columns).
    pub u2: f64,
}

/// Portable [`min2`].
pub(crate) fn min2_scalar<R: RowCost>(r: &R, w: &[f64]) -> Min2 {
    let mut m = Min2 { u1: f64::INFINITY, j1: NONE, u2: f64::INFINITY };
    for (j, &wj) in w.iter().enumerate().take(r.len()) {
        let h = r.at(j) - wj;
        if h < m.u1 {
            m.u2 = m.u1;
            m.u1 = h;
            m.j1 = j;
        } else if h < m.u2 {
            m.u2 = h;
        }
    }
    m
}

/// How a Dijkstra row scan combines the label `base` of the row with a column's
/// `c_j - w_j`: `(base + c_j) - w_j` (shortest paths) or `max(base, c_j - w_j)` (minimax
/// paths, for the bottleneck). Both are monotone in `c_j`, so a lower bound of `c_j`
/// gives a lower bound of the label.
#[inline(always)]
pub(crate) fn combine<const MAX: bool>(base: f64, c: f64, w: f64) -> f64 {
    if MAX {
        let t = c - w;
        if base > t {
            base
        } else {
            t
        }
    } else {
        base + c - w
    }
}

/// Portable [`relax`].
pub(crate) fn relax_scalar<const MAX: bool, R: RowCost>(
    r: &R,
    base: f64,
    i: usize,
    w: &[f64],
    d: &mut [f64],
    pred: &mut [usize],
) -> (f64, usize) {
    let (mut m, mut jm) = (f64::INFINITY, NONE);
    let n = w.len().min(r.len());
    for (j, ((&wj, dj), pj)) in w.iter().zip(d.iter_mut()).zip(pred.iter_mut()).enumerate().take(n) {
        let h = combine::<MAX>(base, r.at(j), wj);
        if h < *dj {
            *dj = h;
            *pj = i;
        }
        if *dj < m {
            m = *dj;
            jm = j;
        }
    }
    (m, jm)
}

/// The widest instruction set the kernels may use (tests lower it on their thread to
/// check that every variant gives the same bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Level {
    #[cfg_attr(not(test), allow(dead_code))]
    Portable,
    Avx2,
    Avx512,
}

#[cfg(test)]
thread_local! {
    pub(crate) static LEVEL: std::cell::Cell<Level> = const { std::cell::Cell::new(Level::Avx512) };
}

/// Whether the kernels may use `level` (always, outside tests).
#[inline(always)]
pub(crate) fn allowed(level: Level) -> bool {
    #[cfg(test)]
    {
        LEVEL.with(|l| l.get()) >= level
    }
    #[cfg(not(test))]
    {
        let _ = level;
        true
    }
}

/// Whether the vector variants may run.
#[inline(always)]
fn simd_allowed() -> bool {
    allowed(Level::Avx2)
}

/// Whether `n` column slots are the row's columns [`padded`] (any multiple of 8 for a
/// constant row, whose `len()` is `usize::MAX`).
fn fits<R: RowCost>(r: &R, n: usize) -> bool {
    if r.len() == usize::MAX {
        n.is_multiple_of(8)
    } else {
        n == padded(r.len())
    }
}

/// [`Min2`] of `r.at(j) - w[j]` over the columns. `w` is [`padded`] to the row's
/// columns with `-inf`: a column with `w_j = -inf` is never chosen (its value is +inf).
#[inline]
pub(crate) fn min2<R: RowCost>(r: &R, w: &[f64]) -> Min2 {
    assert!(fits(r, w.len()));
    #[cfg(target_arch = "x86_64")]
    if simd_allowed() {
        if let Some(m) = super::simd_x86::min2(r, w) {
            return m;
        }
    }
    min2_scalar(r, w)
}

/// One Dijkstra row scan: `d_j = min(d_j, combine(base, c_j, w_j))` (see [`combine`];
/// `MAX = false`: `base + c_j - w_j`) with `pred_j = i` where it decreases, then the
/// smallest `d_j` and its column (lowest index on ties; NONE if all are +inf). Columns
/// with `w_j = -inf` are never relaxed; give them `d_j = +inf` to keep them out of the
/// minimum too. `w`, `d` and `pred` are [`padded`] to the row's columns (`w = -inf`,
/// `d = +inf` on the padding).
#[inline]
pub(crate) fn relax<const MAX: bool, R: RowCost>(
    r: &R,
    base: f64,
    i: usize,
    w: &[f64],
    d: &mut [f64],
    pred: &mut [usize],
) -> (f64, usize) {
    let n = w.len();
    assert!(fits(r, n) && d.len() == n && pred.len() == n);
    #[cfg(target_arch = "x86_64")]
    if simd_allowed() {
        if let Some(m) = super::simd_x86::relax::<MAX, R>(r, base, i, w, d, pred) {
            return m;
        }
    }
    relax_scalar::<MAX, R>(r, base, i, w, d, pred)
}

/// `out[j] = r.at(j)` for the row's columns, 0 on the padding of `out` (to [`padded`]).
pub(crate) fn costs_into<R: RowCost>(r: &R, out: &mut [f64]) {
    assert!(fits(r, out.len()));
    #[cfg(target_arch = "x86_64")]
    if simd_allowed() && super::simd_x86::costs_into(r, out) {
        return;
    }
    for (j, o) in out.iter_mut().enumerate() {
        *o = if j < r.len() { r.at(j) } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment::costs::{Costs, EuclidCosts, SliceRow};
    use crate::geometry::V2;

    #[test]
    fn min2_and_relax_match_the_portable_loops_with_ties_and_excluded_columns() {
        for level in [Level::Avx512, Level::Avx2] {
            LEVEL.with(|l| l.set(level));
            match_portable();
        }
        LEVEL.with(|l| l.set(Level::Avx512));
    }

    fn match_portable() {
        for n in [1usize, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 64, 100] {
            let np = padded(n);
            let c: Vec<f64> = (0..n).map(|j| ((j * 7919) % 13) as f64).collect();
            let w: Vec<f64> =
                (0..np).map(|j| if j % 5 == 3 || j >= n { f64::NEG_INFINITY } else { (j % 3) as f64 }).collect();
            let pts: Vec<V2> = vec![V2::new(0.3, -1.7)];
            let veh: Vec<V2> = (0..n).map(|j| V2::new((j % 7) as f64, (j % 4) as f64 * 0.5)).collect();
            let e = EuclidCosts::new(&pts, &veh);
            assert_eq!(min2(&SliceRow(&c), &w), min2_scalar(&SliceRow(&c), &w), "n = {n}");
            assert_eq!(min2(&e.row(0), &w), min2_scalar(&e.row(0), &w), "n = {n}");
            let mut vals: Vec<(f64, usize)> = (0..n).map(|j| (c[j] - w[j], j)).collect();
            vals.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let m = min2(&SliceRow(&c), &w);
            assert_eq!((m.u1, m.j1), (vals[0].0, vals[0].1), "n = {n}");
            if n >= 2 {
                assert_eq!(m.u2, vals[1].0, "n = {n}");
            }
            let d0: Vec<f64> = (0..np).map(|j| if j % 4 == 0 && j < n { 1.5 } else { f64::INFINITY }).collect();
            for base in [-2.0, 0.25, 3.0] {
                let (mut d1, mut p1) = (d0.clone(), vec![NONE; np]);
                let (mut d2, mut p2) = (d0.clone(), vec![NONE; np]);
                let a = relax::<false, _>(&e.row(0), base, 42, &w, &mut d1, &mut p1);
                let b = relax_scalar::<false, _>(&e.row(0), base, 42, &w, &mut d2, &mut p2);
                assert_eq!((a, &d1, &p1), (b, &d2, &p2), "n = {n}");
                let a = relax::<false, _>(&SliceRow(&c), base, 7, &w, &mut d1, &mut p1);
                let b = relax_scalar::<false, _>(&SliceRow(&c), base, 7, &w, &mut d2, &mut p2);
                assert_eq!((a, &d1, &p1), (b, &d2, &p2), "n = {n}");
                let a = relax::<true, _>(&e.row(0), base, 5, &w, &mut d1, &mut p1);
                let b = relax_scalar::<true, _>(&e.row(0), base, 5, &w, &mut d2, &mut p2);
                assert_eq!((a, &d1, &p1), (b, &d2, &p2), "n = {n}");
                let a = relax::<true, _>(&SliceRow(&c), base, 9, &w, &mut d1, &mut p1);
                let b = relax_scalar::<true, _>(&SliceRow(&c), base, 9, &w, &mut d2, &mut p2);
                assert_eq!((a, &d1, &p1), (b, &d2, &p2), "n = {n}");
                assert!(d1[n..].iter().all(|x| x.is_infinite()));
            }
        }
    }
}
