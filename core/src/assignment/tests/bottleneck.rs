//! The bottleneck assignment against enumeration and against the previous algorithm
//! (binary search over the sorted costs with a matching test per candidate).

use super::*;

/// The previous `bottleneck`'s threshold: the smallest cost value under which every row
/// can be matched.
fn reference_bottleneck(cost: &[Vec<f64>]) -> f64 {
    fn perfect_under(cost: &[Vec<f64>], limit: f64) -> bool {
        let cols = cost[0].len();
        let mut owner = vec![usize::MAX; cols];
        fn augment(r: usize, cost: &[Vec<f64>], limit: f64, seen: &mut [bool], owner: &mut [usize]) -> bool {
            for c in 0..seen.len() {
                if cost[r][c] <= limit && !seen[c] {
                    seen[c] = true;
                    if owner[c] == usize::MAX || augment(owner[c], cost, limit, seen, owner) {
                        owner[c] = r;
                        return true;
                    }
                }
            }
            false
        }
        (0..cost.len()).all(|r| augment(r, cost, limit, &mut vec![false; cols], &mut owner))
    }
    let mut values: Vec<f64> = cost.iter().flatten().copied().collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let (mut lo, mut hi) = (0usize, values.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if perfect_under(cost, values[mid]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    values[lo]
}

#[test]
fn bottleneck_equals_brute_force() {
    let mut rng = Rng::new(41, Stream::Target, 0);
    for n in 1..=7 {
        for extra in 0..=2 {
            for _ in 0..4 {
                let c = random(&mut rng, n, n + extra);
                let b = bottleneck(&c).unwrap();
                assert!(is_injective(&b, n + extra));
                let (_, (mx, tot)) = brute_both(&c);
                assert_eq!(b.max, mx, "n={n}+{extra}");
                assert!((b.total - tot).abs() <= 1e-9 * tot, "n={n}+{extra}: {} vs {tot}", b.total);
            }
        }
    }
    // ties and negative costs
    for _ in 0..20 {
        let c: Vec<Vec<f64>> = (0..5).map(|_| (0..6).map(|_| rng.range(-3.0, 3.0).round()).collect()).collect();
        let b = bottleneck(&c).unwrap();
        let (_, (mx, tot)) = brute_both(&c);
        assert_eq!((b.max, b.total), (mx, tot), "{c:?}");
    }
}

#[test]
fn bottleneck_matches_the_previous_algorithm_and_the_coordinate_version() {
    let mut rng = Rng::new(42, Stream::Target, 0);
    for (rows, cols) in [(30, 30), (45, 50), (60, 60)] {
        let (p, v) = random_coords(&mut rng, rows, cols);
        let c = distance_matrix(&p, &v);
        let b = bottleneck(&c).unwrap();
        assert_eq!(b.max, reference_bottleneck(&c));
        let h = hungarian(&c).unwrap();
        assert!(b.max <= h.max && h.total <= b.total + 1e-9 * h.total);
        let bp = bottleneck_points(&p, &v).unwrap();
        assert_eq!(bp.max, b.max);
        assert!((bp.total - b.total).abs() <= 1e-9 * b.total);
    }
    let (p, v) = instances::assignment_coords(BENCH_SEED, 200);
    let c = distance_matrix(&p, &v);
    assert_eq!(bottleneck(&c).unwrap().max, reference_bottleneck(&c));
}

#[test]
fn a_bottleneck_above_the_lower_bound_is_found() {
    // the lower bound max(row minima, column minima) is 3; the bottleneck is 9
    let c = vec![vec![1.0, 9.0, 9.0], vec![1.0, 9.0, 9.0], vec![1.0, 2.0, 3.0]];
    let b = bottleneck(&c).unwrap();
    let (_, (mx, tot)) = brute_both(&c);
    assert_eq!((b.max, b.total), (9.0, tot));
    assert_eq!(mx, 9.0);
    // the same with a spare column, and on random instances where it happens often
    let c = vec![vec![1.0, 9.0, 9.0, 20.0], vec![1.0, 9.0, 9.0, 20.0], vec![1.0, 2.0, 3.0, 0.5]];
    assert_eq!(bottleneck(&c).unwrap().max, brute_both(&c).1 .0);
    let mut rng = Rng::new(43, Stream::Target, 0);
    let mut raised = 0;
    for _ in 0..200 {
        let c: Vec<Vec<f64>> = (0..6).map(|_| (0..6).map(|_| rng.range(0.0, 1.0).powi(3)).collect()).collect();
        let b = bottleneck(&c).unwrap();
        let (_, (mx, tot)) = brute_both(&c);
        assert_eq!(b.max, mx);
        assert!((b.total - tot).abs() <= 1e-12);
        let rows = (0..6).map(|i| c[i].iter().copied().fold(f64::INFINITY, f64::min)).fold(0.0, f64::max);
        let cols = (0..6).map(|j| (0..6).map(|i| c[i][j]).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max);
        raised += usize::from(mx > rows.max(cols));
    }
    assert!(raised > 10, "only {raised} instances exercise the raise");
}
