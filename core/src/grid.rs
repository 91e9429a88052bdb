//! Uniform-grid neighbour search: the pairs closer than eps without visiting all N^2.
//!
//! [`crate::navigation::global_log_beta`] and a [`crate::navigation::neighbour_terms`]
//! call given every vehicle cost O(N^2) per tick. Pairs at r >= eps contribute exactly
//! nothing (DESIGN 2.1), so bucketing the vehicles into square cells of side eps and
//! looking only at the 3 x 3 cells around each vehicle finds every contributing pair in
//! O(N) for a bounded density.
//!
//! Results are *bit-identical* to the brute-force functions, not just close: neighbour
//! lists are sorted by id, so [`log_beta`] adds the same terms in the same order as
//! `global_log_beta`, and `neighbour_terms` fed a list adds the same terms as when fed
//! every vehicle (the far ones add nothing).
//!
//! The cells are kept as a sorted list of occupied cells, not a dense array, so a
//! stray vehicle kilometres away costs nothing. Non-finite positions fall back to the
//! brute-force definition so that even then the answers agree.

use crate::collision::Shell;
use crate::geometry::V2;
use crate::navigation::{NavParams, NavTerms};
use crate::par::{Par, Serial};

/// For every vehicle, the ids of the others closer than eps, ascending (compressed rows).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct NeighbourLists {
    /// `ids[start[i]..start[i + 1]]` are vehicle i's neighbours.
    start: Vec<usize>,
    ids: Vec<usize>,
}

impl NeighbourLists {
    /// Vehicle i's neighbours: alive j != i with scaled `|x^_i - x^_j|^2 < eps^2`
    /// (exactly the pairs `neighbour_terms` does not treat as far), ascending.
    /// Empty for a vehicle that is not alive.
    pub fn of(&self, i: usize) -> &[usize] {
        &self.ids[self.start[i]..self.start[i + 1]]
    }

    /// Number of vehicles (alive or not) the lists were built for.
    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of ordered neighbour pairs (twice the number of close pairs).
    pub fn total(&self) -> usize {
        self.ids.len()
    }
}

/// Whether j is a neighbour of i in the sense of `neighbour_terms` (scaled, not Far).
fn is_near(xi: V2, xj: V2, shell: &Shell, length_unit: f64) -> bool {
    let s = ((xi - xj) / length_unit).norm_squared();
    // `Shell::pair` returns Far exactly when `s >= eps2`; NaN is never Far.
    !(s >= shell.eps2)
}

/// The brute-force lists (O(N^2)), what the grid must give.
#[cfg(test)]
fn brute_lists(pos: &[V2], alive: &[bool], shell: &Shell, length_unit: f64) -> NeighbourLists {
    brute_by(pos, alive, |p, q| is_near(p, q, shell, length_unit))
}

/// Sorts `order` — `(row, column, id)` with rows and columns >= 0, ids ascending as
/// pushed — by (row, column, id): the very order `sort_unstable` gives (the ids are
/// distinct), in O(N). A stable LSD radix sort on the packed cell number
/// `row * (columns + 1) + column`, 11 bits a pass; ties keep their ascending ids. Keys
/// that do not pack into 44 bits (saturated or very sparse cells) take the comparison
/// sort.
fn sort_by_cell(order: &mut [(i64, i64, usize)]) {
    const BITS: u32 = 11;
    let (mut rmax, mut cmax) = (0i64, 0i64);
    for e in order.iter() {
        if e.0 < 0 || e.1 < 0 {
            order.sort_unstable();
            return;
        }
        rmax = rmax.max(e.0);
        cmax = cmax.max(e.1);
    }
    let width = (cmax as u64).checked_add(1);
    let top = width.and_then(|w| (rmax as u64).checked_mul(w)).and_then(|x| x.checked_add(cmax as u64));
    let (Some(width), Some(top)) = (width, top) else {
        order.sort_unstable();
        return;
    };
    let bits = u64::BITS - top.leading_zeros();
    if bits > 4 * BITS {
        order.sort_unstable();
        return;
    }
    let packed = |e: &(i64, i64, usize)| e.0 as u64 * width + e.1 as u64;
    let mut keyed: Vec<(u64, (i64, i64, usize))> = order.iter().map(|e| (packed(e), *e)).collect();
    let mut tmp = keyed.clone();
    let mut count = vec![0usize; 1 << BITS];
    let mut shift = 0;
    while shift < bits {
        count.iter_mut().for_each(|c| *c = 0);
        let digit = |k: u64| ((k >> shift) & ((1 << BITS) - 1)) as usize;
        for e in &keyed {
            count[digit(e.0)] += 1;
        }
        let mut at = 0;
        for c in count.iter_mut() {
            (*c, at) = (at, at + *c);
        }
        for e in &keyed {
            let d = digit(e.0);
            tmp[count[d]] = *e;
            count[d] += 1;
        }
        std::mem::swap(&mut keyed, &mut tmp);
        shift += BITS;
    }
    for (o, e) in order.iter_mut().zip(&keyed) {
        *o = e.1;
    }
}

/// Neighbour lists of all vehicles through a uniform grid of cell side eps (metres).
///
/// `pos` in metres; `shell` and the neighbour criterion in the group's scaled frame
/// (`length_unit` metres per unit), as in `neighbour_terms`.
pub fn neighbour_lists(pos: &[V2], alive: &[bool], shell: &Shell, length_unit: f64) -> NeighbourLists {
    neighbour_lists_on(pos, alive, shell, length_unit, &Serial)
}

/// [`neighbour_lists`] with its cells searched on `par` (the same lists).
pub fn neighbour_lists_on(
    pos: &[V2],
    alive: &[bool],
    shell: &Shell,
    length_unit: f64,
    par: &dyn Par,
) -> NeighbourLists {
    // Cell side eps, padded so that rounding in the cell index can never put two
    // vehicles closer than eps two cells apart.
    let cell = shell.eps2.sqrt() * length_unit * (1.0 + 1e-9);
    lists_by(pos, alive, cell, |p, q| is_near(p, q, shell, length_unit), par)
}

/// For every vehicle, the others (every one, alive or not) within `radius` metres of it
/// (`|x_i - x_j| <= radius`, inclusive), ascending: the vehicles an agent must be given
/// around itself ([`crate::index::Grid::near`] per agent gives a superset of the same),
/// for all agents at once in O(N) at bounded density instead of one O(log N) index
/// query per agent. A non-finite radius or position falls back to comparing every pair
/// (a NaN distance counts as within, as an index returns non-finite points to every
/// query).
pub fn within(pos: &[V2], radius: f64) -> NeighbourLists {
    within_on(pos, radius, &Serial)
}

/// [`within`] with its cells searched on `par` (the same lists).
pub fn within_on(pos: &[V2], radius: f64, par: &dyn Par) -> NeighbourLists {
    let all = vec![true; pos.len()];
    let r2 = radius * radius;
    let near = |p: V2, q: V2| !((p - q).norm_squared() > r2);
    if !(radius > 0.0 && radius.is_finite()) {
        return brute_by(pos, &all, near);
    }
    lists_by(pos, &all, radius * (1.0 + 1e-9), near, par)
}

fn brute_by(pos: &[V2], alive: &[bool], near: impl Fn(V2, V2) -> bool) -> NeighbourLists {
    let mut start = Vec::with_capacity(pos.len() + 1);
    let mut ids = Vec::new();
    start.push(0);
    for i in 0..pos.len() {
        if alive[i] {
            for j in 0..pos.len() {
                if j != i && alive[j] && near(pos[i], pos[j]) {
                    ids.push(j);
                }
            }
        }
        start.push(ids.len());
    }
    NeighbourLists { start, ids }
}

/// The lists of the pairs `near(x_i, x_j)` through cells of side `cell` metres: `near`
/// must hold only for pairs closer than `cell` on both axes. The occupied cells are
/// split into `par.pieces()` runs searched independently; the lists are the same bits on
/// any executor.
fn lists_by(
    pos: &[V2],
    alive: &[bool],
    cell: f64,
    near: impl Fn(V2, V2) -> bool + Sync,
    par: &dyn Par,
) -> NeighbourLists {
    assert_eq!(pos.len(), alive.len(), "pos and alive differ in length");
    let n = pos.len();
    if !(0..n).all(|i| !alive[i] || (pos[i].x.is_finite() && pos[i].y.is_finite())) {
        return brute_by(pos, alive, near);
    }
    if !(cell > 0.0) || !cell.is_finite() {
        return brute_by(pos, alive, near);
    }
    let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
    for i in (0..n).filter(|&i| alive[i]) {
        x0 = x0.min(pos[i].x);
        y0 = y0.min(pos[i].y);
    }
    // `as i64` saturates; saturated keys only merge far-away cells (more candidates,
    // each still checked exactly), never separate close vehicles.
    let key = |p: V2| (((p.y - y0) / cell).floor() as i64, ((p.x - x0) / cell).floor() as i64);
    // Alive vehicles sorted by (row, column) of their cell, then id; their positions in
    // the same order, so the 3 x 3 block around a cell is three contiguous runs.
    let mut order: Vec<(i64, i64, usize)> = (0..n)
        .filter(|&i| alive[i])
        .map(|i| {
            let (r, c) = key(pos[i]);
            (r, c, i)
        })
        .collect();
    sort_by_cell(&mut order);
    let sorted_pos: Vec<V2> = order.iter().map(|e| pos[e.2]).collect();
    // Occupied cells: (row, column, first index into `order`), plus an end sentinel.
    let mut cells: Vec<(i64, i64, usize)> = Vec::new();
    for (k, e) in order.iter().enumerate() {
        if cells.last().is_none_or(|l| (l.0, l.1) != (e.0, e.1)) {
            cells.push((e.0, e.1, k));
        }
    }
    let occupied = cells.len();
    cells.push((i64::MAX, i64::MAX, order.len()));
    let pieces = par.pieces().clamp(1, occupied.max(1));
    let bounds = |p: usize| (occupied * p / pieces, occupied * (p + 1) / pieces);
    // Each piece's neighbours, in the order its cells are visited, and (id, first, count).
    let out: Vec<std::sync::Mutex<Piece>> = (0..pieces).map(|_| Default::default()).collect();
    let search = |p: usize| {
        let (c0, c1) = bounds(p);
        let mut piece = Piece::default();
        search_cells(&cells, occupied, c0..c1, &order, &sorted_pos, &near, &mut piece);
        if let Ok(mut slot) = out[p].lock() {
            *slot = piece;
        }
    };
    par.run(pieces, &search);
    let out: Vec<Piece> = out.into_iter().map(|m| m.into_inner().unwrap_or_default()).collect();
    // Compressed rows in id order.
    let mut span = vec![(0usize, 0usize, 0usize); n];
    let mut total = 0;
    for (p, piece) in out.iter().enumerate() {
        for &(i, at, len) in &piece.spans {
            span[i] = (p, at, len);
        }
        total += piece.found.len();
    }
    let mut start = Vec::with_capacity(n + 1);
    let mut ids = Vec::with_capacity(total);
    start.push(0);
    for &(p, at, len) in &span {
        ids.extend_from_slice(&out[p].found[at..at + len]);
        start.push(ids.len());
    }
    NeighbourLists { start, ids }
}

/// One piece's lists: the neighbours found, and per vehicle `(id, first, count)`.
#[derive(Debug, Default)]
struct Piece {
    found: Vec<usize>,
    spans: Vec<(usize, usize, usize)>,
}

/// The neighbours of the vehicles in occupied cells `range` (see [`lists_by`]).
fn search_cells(
    cells: &[(i64, i64, usize)],
    occupied: usize,
    range: std::ops::Range<usize>,
    order: &[(i64, i64, usize)],
    sorted_pos: &[V2],
    near: &impl Fn(V2, V2) -> bool,
    out: &mut Piece,
) {
    let Some(&(r0, c0, _)) = cells.get(range.start).filter(|_| range.start < occupied) else { return };
    let first_at = |from: (i64, i64)| cells[..occupied].partition_point(|c| (c.0, c.1) < from);
    // For the rows below, at and above the visited cell: the first occupied cell at or
    // after (row, column - 1) and the first after (row, column + 1). Both only move
    // forward as the visited cell does (keys ascend; saturating steps are monotone), so
    // they start where the piece's first cell puts them.
    let rows0 = [r0.saturating_sub(1), r0, r0.saturating_add(1)];
    let mut lo = rows0.map(|rr| first_at((rr, c0.saturating_sub(1))));
    let mut hi = lo;
    out.found.reserve(8 * (cells[range.end].2 - cells[range.start].2));
    for ci in range {
        let (r, c, first) = cells[ci];
        let end = cells[ci + 1].2;
        let mut runs = [(0usize, 0usize); 3];
        for (d, rr) in [r.saturating_sub(1), r, r.saturating_add(1)].into_iter().enumerate() {
            let from = (rr, c.saturating_sub(1));
            let to = (rr, c.saturating_add(1));
            while lo[d] < occupied && (cells[lo[d]].0, cells[lo[d]].1) < from {
                lo[d] += 1;
            }
            hi[d] = hi[d].max(lo[d]);
            while hi[d] < occupied && (cells[hi[d]].0, cells[hi[d]].1) <= to {
                hi[d] += 1;
            }
            runs[d] = (cells[lo[d]].2, cells[hi[d]].2);
        }
        for k in first..end {
            let (i, p) = (order[k].2, sorted_pos[k]);
            let at = out.found.len();
            for &(a, b) in &runs {
                for m in a..b {
                    if m != k && near(p, sorted_pos[m]) {
                        out.found.push(order[m].2);
                    }
                }
            }
            let mine = &mut out.found[at..];
            mine.sort_unstable();
            // saturated rows may repeat a run; keep each id once
            let mut len = 0;
            for q in 0..mine.len() {
                if q == 0 || mine[q] != mine[len - 1] {
                    mine[len] = mine[q];
                    len += 1;
                }
            }
            out.found.truncate(at + len);
            out.spans.push((i, at, len));
        }
    }
}

/// B = ln beta over all pairs from neighbour lists: bit-identical to
/// [`crate::navigation::global_log_beta`] (same pairs, same order, same arithmetic).
pub fn log_beta(pos: &[V2], alive: &[bool], lists: &NeighbourLists, shell: &Shell, length_unit: f64) -> (f64, u32) {
    let mut b = 0.0;
    let mut breaches = 0;
    let reach2 = shell.eps2 * length_unit * length_unit;
    for i in 0..pos.len() {
        if !alive[i] {
            continue;
        }
        for &j in lists.of(i) {
            if j <= i {
                continue;
            }
            crate::navigation::add_pair(&mut b, &mut breaches, pos[i] - pos[j], shell, length_unit, reach2);
        }
    }
    (b, breaches)
}

/// `global_log_beta` through the grid: the same (B, breaches), bit for bit.
pub fn global_log_beta(pos: &[V2], alive: &[bool], shell: &Shell, length_unit: f64) -> (f64, u32) {
    let lists = neighbour_lists(pos, alive, shell, length_unit);
    log_beta(pos, alive, &lists, shell, length_unit)
}

/// `navigation::ugv_terms` from precomputed neighbour lists: the same terms, bit for bit.
pub fn ugv_terms(pos: &[V2], goals: &[V2], alive: &[bool], lists: &NeighbourLists, p: &NavParams) -> NavTerms {
    let gamma = crate::navigation::ugv_gamma(pos, goals, alive, p.length_unit);
    let (log_beta, breaches) = log_beta(pos, alive, lists, &p.shell, p.length_unit);
    NavTerms { gamma, log_beta, breaches }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigation::{self, neighbour_terms};
    use crate::rng::{Rng, Stream};

    fn params() -> NavParams {
        NavParams { length_unit: 100.0, shell: Shell::new(200.0, 100.0, 100.0), k: 4.0, gain: 0.5 }
    }

    /// n vehicles uniform in a square of side `side` metres around `centre`.
    fn cloud(rng: &mut Rng, n: usize, side: f64, centre: V2) -> Vec<V2> {
        (0..n).map(|_| centre + V2::new(rng.range(-0.5, 0.5) * side, rng.range(-0.5, 0.5) * side)).collect()
    }

    fn check(pos: &[V2], alive: &[bool], p: &NavParams) -> usize {
        let lists = neighbour_lists(pos, alive, &p.shell, p.length_unit);
        let brute = brute_lists(pos, alive, &p.shell, p.length_unit);
        assert_eq!(lists, brute, "neighbour sets differ from brute force");
        // B: bit-identical in fact; the contract asked for is 1e-12 relative.
        let (b_grid, br_grid) = global_log_beta(pos, alive, &p.shell, p.length_unit);
        let (b_ref, br_ref) = navigation::global_log_beta(pos, alive, &p.shell, p.length_unit);
        assert_eq!(br_grid, br_ref);
        assert!((b_grid - b_ref).abs() <= 1e-12 * b_ref.abs(), "B {b_grid} vs {b_ref}");
        assert_eq!(b_grid.to_bits(), b_ref.to_bits(), "B not bit-identical: {b_grid} vs {b_ref}");
        // neighbour_terms fed the list equals neighbour_terms fed every alive vehicle
        for i in (0..pos.len()).filter(|&i| alive[i]) {
            let all = pos.iter().copied().enumerate().filter(|&(j, _)| alive[j]);
            let want = neighbour_terms(i, pos[i], all, &p.shell, p.length_unit);
            let got = neighbour_terms(i, pos[i], lists.of(i).iter().map(|&j| (j, pos[j])), &p.shell, p.length_unit);
            assert_eq!(got, want, "vehicle {i}");
        }
        lists.total()
    }

    #[test]
    fn same_neighbours_and_b_as_brute_force() {
        let p = params();
        let mut rng = Rng::new(5, Stream::Target, 0);
        let mut pairs = 0;
        for &(n, side) in &[(2usize, 150.0), (38, 1000.0), (300, 3000.0), (1000, 5400.0), (500, 600.0)] {
            let centre = V2::new(rng.range(-1e4, 1e4), rng.range(-1e4, 1e4));
            let pos = cloud(&mut rng, n, side, centre);
            let alive: Vec<bool> = (0..n).map(|i| i % 7 != 3).collect();
            pairs += check(&pos, &alive, &p);
            pairs += check(&pos, &vec![true; n], &p);
        }
        assert!(pairs > 1000, "too few close pairs exercised: {pairs}");
    }

    #[test]
    fn exact_eps_boundaries_coincident_and_far_outliers() {
        let p = params();
        // on cell boundaries, exactly eps apart, coincident, and one stray 1e7 m away
        let mut pos = vec![
            V2::new(0.0, 0.0),
            V2::new(200.0, 0.0),
            V2::new(400.0, 0.0),
            V2::new(199.999_999_999, 0.0),
            V2::new(0.0, 200.0),
            V2::new(0.0, 0.0),
            V2::new(141.421_356_237, 141.421_356_237),
            V2::new(1e7, -1e7),
            V2::new(1e7 + 150.0, -1e7),
        ];
        let mut rng = Rng::new(6, Stream::Target, 0);
        pos.extend(cloud(&mut rng, 60, 600.0, V2::zeros()));
        let n = pos.len();
        check(&pos, &vec![true; n], &p);
        // keys saturating at i64::MAX (rows and columns repeat): coincident giants still pair
        let huge = vec![
            V2::new(-1e300, -1e300),
            V2::new(1e300, 0.0),
            V2::new(1e300, 0.0),
            V2::new(1e300, 1e300),
            V2::new(1e300, 1e300),
            V2::new(0.0, 0.0),
            V2::new(50.0, 0.0),
        ];
        assert!(check(&huge, &[true; 7], &p) >= 6);
        // vehicles strung on a lattice of pitch exactly eps: every neighbour is on a cell edge
        let lattice: Vec<V2> = (0..100).map(|k| V2::new((k % 10) as f64 * 200.0, (k / 10) as f64 * 200.0)).collect();
        check(&lattice, &[true; 100], &p);
    }

    /// Runs the pieces last first, on as many pieces as asked: what a pool may do.
    struct Backwards(usize);

    impl crate::par::Par for Backwards {
        fn run(&self, n: usize, job: &(dyn Fn(usize) + Sync)) {
            (0..n).rev().for_each(job);
        }

        fn pieces(&self) -> usize {
            self.0
        }
    }

    /// The cells searched in pieces, in any order, give the lists of one piece: more
    /// pieces than cells, a piece per cell, pieces splitting rows, dead vehicles, points
    /// on cell edges and coincident ones.
    #[test]
    fn lists_in_pieces_equal_the_lists_of_one_piece() {
        let mut rng = Rng::new(5, Stream::Target, 0);
        let r = 200.0;
        let mut pos = cloud(&mut rng, 900, 5000.0, V2::new(-100.0, 50.0));
        pos.extend((0..49).map(|k| V2::new((k % 7) as f64 * r, (k / 7) as f64 * r)));
        pos.push(pos[3]);
        let alive: Vec<bool> = (0..pos.len()).map(|i| i % 11 != 4).collect();
        let p = params();
        let one = within(&pos, r);
        let nb = neighbour_lists(&pos, &alive, &p.shell, p.length_unit);
        assert!(one.total() > 500 && nb.total() > 300, "too few pairs: {} {}", one.total(), nb.total());
        for pieces in [2, 3, 7, 64, 5000] {
            assert_eq!(within_on(&pos, r, &Backwards(pieces)), one, "{pieces} pieces");
            let on = neighbour_lists_on(&pos, &alive, &p.shell, p.length_unit, &Backwards(pieces));
            assert_eq!(on, nb, "{pieces} pieces");
        }
        assert_eq!(within_on(&[], r, &Backwards(4)), within(&[], r));
    }

    #[test]
    fn within_equals_every_pair_and_is_inside_the_index_s_superset() {
        let mut rng = Rng::new(12, Stream::Target, 0);
        let r = 200.0;
        let mut pos = cloud(&mut rng, 700, 4000.0, V2::new(300.0, -200.0));
        // exactly r apart, on cell edges (multiples of r from the smallest coordinates),
        // coincident, and a lattice of pitch exactly r
        let o = V2::new(-3000.0, -3000.0);
        pos.extend([o, o + V2::new(r, 0.0), o + V2::new(0.0, r), o + V2::new(2.0 * r, r), o + V2::new(r, 0.0)]);
        pos.extend((0..36).map(|k| V2::new((k % 6) as f64 * r, (k / 6) as f64 * r)));
        let all = vec![true; pos.len()];
        let near = |p: V2, q: V2| !((p - q).norm_squared() > r * r);
        let lists = within(&pos, r);
        assert_eq!(lists, brute_by(&pos, &all, near));
        assert!(lists.total() > 500, "too few pairs exercised: {}", lists.total());
        let grid = crate::index::Grid::build(&pos, |_| true, r);
        let mut sup = Vec::new();
        for (i, p) in pos.iter().enumerate() {
            grid.near(*p, r, &mut sup);
            assert!(lists.of(i).iter().all(|j| sup.binary_search(j).is_ok()), "vehicle {i}");
        }
        // non-finite: the brute-force definition
        let odd = [V2::zeros(), V2::new(f64::NAN, 0.0), V2::new(150.0, 0.0)];
        assert_eq!(within(&odd, r), brute_by(&odd, &[true; 3], near));
        assert_eq!(within(&odd, f64::INFINITY).total(), 6);
    }

    #[test]
    fn the_radix_sort_gives_the_comparison_sorts_order() {
        let mut rng = Rng::new(8, Stream::Target, 0);
        for &(n, rows, cols) in
            &[(0usize, 1i64, 1i64), (1, 1, 1), (500, 3, 3), (5000, 400, 300), (3000, 1 << 20, 1 << 23)]
        {
            // ids ascending as pushed; many ties of cells
            let mut v: Vec<(i64, i64, usize)> = (0..n)
                .map(|i| ((rng.uniform() * rows as f64) as i64, (rng.uniform() * cols as f64) as i64, i))
                .collect();
            let mut want = v.clone();
            want.sort_unstable();
            sort_by_cell(&mut v);
            assert_eq!(v, want, "n={n} rows={rows} cols={cols}");
        }
        // saturated keys and cells that do not pack take the comparison sort
        let mut v = vec![(i64::MAX, 0, 0), (0, i64::MAX, 1), (0, 0, 2), (i64::MAX, i64::MAX, 3), (5, 1 << 40, 4)];
        let mut want = v.clone();
        want.sort_unstable();
        sort_by_cell(&mut v);
        assert_eq!(v, want);
    }

    #[test]
    fn non_finite_and_empty_fall_back_consistently() {
        let p = params();
        let pos = vec![V2::new(0.0, 0.0), V2::new(f64::NAN, 0.0), V2::new(150.0, 0.0)];
        let lists = neighbour_lists(&pos, &[true; 3], &p.shell, p.length_unit);
        assert_eq!(lists, brute_lists(&pos, &[true; 3], &p.shell, p.length_unit));
        let empty = neighbour_lists(&[], &[], &p.shell, p.length_unit);
        assert!(empty.is_empty() && empty.total() == 0);
        assert_eq!(global_log_beta(&[], &[], &p.shell, p.length_unit), (0.0, 0));
    }

    #[test]
    fn ugv_terms_match_navigation() {
        let p = params();
        let mut rng = Rng::new(7, Stream::Target, 0);
        let pos = cloud(&mut rng, 400, 3400.0, V2::zeros());
        let goals = cloud(&mut rng, 400, 3400.0, V2::zeros());
        let alive = vec![true; 400];
        let lists = neighbour_lists(&pos, &alive, &p.shell, p.length_unit);
        assert_eq!(ugv_terms(&pos, &goals, &alive, &lists, &p), navigation::ugv_terms(&pos, &goals, &alive, &p));
    }
}
