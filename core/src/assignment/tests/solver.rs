//! The solver on coordinates: optimality (brute force, the matrix API), the dual
//! certificate, determinism, errors.

use super::*;

#[test]
fn assign_points_equals_brute_force_square_and_rectangular() {
    let mut rng = Rng::new(21, Stream::Target, 0);
    for n in 1..=7 {
        for extra in 0..=2 {
            for _ in 0..5 {
                let (p, v) = random_coords(&mut rng, n, n + extra);
                let s = Solver::new(&p, &v).unwrap();
                let a = s.assignment().unwrap();
                assert!(is_injective(&a, n + extra));
                let b = brute(&distance_matrix(&p, &v));
                assert!((a.total - b).abs() <= 1e-9 * b, "n={n}+{extra}: {} vs {b}", a.total);
                assert_certified(&p, &v, &s, 1e-9);
            }
        }
    }
}

#[test]
fn assign_points_agrees_with_hungarian_on_the_matrix() {
    let mut rng = Rng::new(22, Stream::Target, 0);
    for (rows, cols) in [(1, 1), (2, 5), (40, 40), (50, 70), (120, 121), (300, 300)] {
        let (p, v) = random_coords(&mut rng, rows, cols);
        let a = assign_points(&p, &v).unwrap();
        let h = hungarian(&distance_matrix(&p, &v)).unwrap();
        assert!(is_injective(&a, cols));
        assert!((a.total - h.total).abs() <= 1e-9 * h.total, "{rows}x{cols}: {} vs {}", a.total, h.total);
        // the reported total is the matrix's, summed in point order
        assert_eq!(evaluate(&distance_matrix(&p, &v), a.vehicle_of_point.clone()).unwrap(), a);
    }
}

#[test]
fn certificate_holds_on_the_benchmark_geometry_and_swarm_1k() {
    let (p, v) = instances::assignment_coords(BENCH_SEED, 1000);
    assert_certified(&p, &v, &Solver::new(&p, &v).unwrap(), 1e-7);
    let (p, v) = instances::swarm_coords(BENCH_SEED, &instances::SWARMS[0]);
    assert_eq!((p.len(), v.len()), (1012, 1012));
    assert_certified(&p, &v, &Solver::new(&p, &v).unwrap(), 1e-7);
    // with spares: every spare's dual is 0, every dual <= 0
    let mut rng = Rng::new(23, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 300, 345);
    let s = Solver::new(&p, &v).unwrap();
    assert_certified(&p, &v, &s, 1e-7);
    assert!(s.duals().v.iter().all(|&x| x <= 1e-9));
}

#[test]
fn certify_detects_a_suboptimal_assignment() {
    let mut rng = Rng::new(24, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 30, 30);
    let s = Solver::new(&p, &v).unwrap();
    let mut x = s.assignment().unwrap().vehicle_of_point;
    x.swap(0, 1);
    assert!(certify(&p, &v, &x, &s.duals()).worst() > 1e-3);
}

#[test]
fn same_input_same_bits_and_every_kernel_variant_agrees() {
    use super::super::kernels::{Level, LEVEL};
    let mut rng = Rng::new(25, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 203, 229);
    let (sp, sv) = instances::swarm_coords(BENCH_SEED, &instances::SWARMS[0]);
    // more than 32 MiB of costs: computed on the fly
    let (bp, bv) = random_coords(&mut rng, 2050, 2061);
    let bits = |d: &Duals| d.u.iter().chain(&d.v).map(|x| x.to_bits()).collect::<Vec<u64>>();
    for (p, v) in [(&p, &v), (&sp, &sv), (&bp, &bv)] {
        let a = Solver::new(p, v).unwrap();
        assert_eq!(a, Solver::new(p, v).unwrap());
        let c = distance_matrix(&p[..150], &v[..170]);
        let h = hungarian(&c).unwrap();
        for level in [Level::Avx2, Level::Portable] {
            LEVEL.with(|l| l.set(level));
            let b = Solver::new(p, v);
            let hb = hungarian(&c);
            LEVEL.with(|l| l.set(Level::Avx512));
            let b = b.unwrap();
            assert_eq!(a, b, "{level:?}");
            assert_eq!(bits(&a.duals()), bits(&b.duals()));
            assert_eq!(hb.unwrap(), h, "{level:?}");
        }
    }
}

#[test]
fn degenerate_layouts_are_solved_and_certified() {
    let same = vec![V2::new(5.0, 5.0); 20];
    let mut rng = Rng::new(26, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 20, 23);
    // every vehicle at one spot; every point at one spot; vehicles on the points
    let on_points: Vec<V2> = p.iter().rev().copied().chain([V2::new(0.0, 0.0)]).collect();
    for (p, v) in [(&p, &same), (&same, &v), (&p, &on_points)] {
        let s = Solver::new(p, v).unwrap();
        let a = s.assignment().unwrap();
        assert!(is_injective(&a, v.len()));
        assert!((a.total - brute_greedy_free(p, v)).abs() <= 1e-9 * a.total.max(1.0));
        assert_certified(p, v, &s, 1e-9);
    }
    let s = Solver::new(&p, &on_points).unwrap();
    assert_eq!(s.assignment().unwrap().total, 0.0);
}

/// The optimum by the matrix solver (independent of the coordinate path).
fn brute_greedy_free(p: &[V2], v: &[V2]) -> f64 {
    hungarian(&distance_matrix(p, v)).unwrap().total
}

#[test]
fn rejects_bad_coordinates() {
    let p = vec![V2::new(0.0, 0.0), V2::new(1.0, f64::NAN)];
    let v = vec![V2::new(0.0, 0.0), V2::new(2.0, 0.0), V2::new(3.0, 0.0)];
    assert_eq!(assign_points(&p, &v), Err(AssignError::NonFiniteCost { row: 1, col: 0 }));
    // 1e300 squared overflows: that distance is not finite (nor is distance_matrix's)
    let far = vec![V2::new(0.0, 0.0), V2::new(1e300, 0.0), V2::new(-1e300, 0.0)];
    assert_eq!(assign_points(&p[..1], &far), Err(AssignError::NonFiniteCost { row: 0, col: 1 }));
    // every distance finite though the bounding box is not: solved (no auction)
    let wide = vec![V2::new(1e154, 0.0), V2::new(-1e154, 0.0)];
    let a = assign_points(&[V2::new(1e153, 0.0)], &wide).unwrap();
    assert_eq!(a.vehicle_of_point, vec![0]);
    assert_eq!(assign_points(&v, &p[..1]), Err(AssignError::TooFewVehicles { points: 3, vehicles: 1 }));
    assert!(matches!(
        Solver::new(&[V2::new(f64::INFINITY, 0.0)], &v),
        Err(AssignError::NonFiniteCost { row: 0, col: 0 })
    ));
}

#[test]
fn stored_and_on_the_fly_costs_give_the_same_solve() {
    use crate::assignment::costs::{DenseCosts, EuclidCosts};
    let mut rng = Rng::new(27, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 150, 163);
    let scale = super::super::solver::check_coordinates(&p, &v).unwrap();
    let e = EuclidCosts::new(&p, &v);
    let d = DenseCosts::of(&e).unwrap();
    let (a, _) = super::super::solver::solve(&e, scale).unwrap();
    let (b, _) = super::super::solver::solve(&d, scale).unwrap();
    assert_eq!(a, b);
    // and the stored form is kept only up to 32 MiB
    let many = vec![V2::new(0.0, 0.0); 2100];
    assert!(DenseCosts::of(&EuclidCosts::new(&many, &many)).is_none());
    assert!(DenseCosts::of(&EuclidCosts::new(&many[..2000], &many[..2000])).is_some());
}
