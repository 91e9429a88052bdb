//! The repair after a vehicle is lost: one augmenting path on the kept duals gives the
//! optimum of the reduced problem.

use super::*;

/// The fresh optimum without the `removed` vehicles, and a solver over the rest.
fn fresh_total(p: &[V2], v: &[V2], removed: &[usize]) -> f64 {
    let kept: Vec<V2> = (0..v.len()).filter(|j| !removed.contains(j)).map(|j| v[j]).collect();
    assign_points(p, &kept).unwrap().total
}

/// Remove `order` one by one from a solve of (p, v), checking each repair.
fn remove_all(p: &[V2], v: &[V2], order: &[usize]) -> Solver {
    let mut s = Solver::new(p, v).unwrap();
    let mut removed = Vec::new();
    for &k in order {
        let before: Vec<Option<usize>> = (0..p.len()).map(|i| s.vehicle_of(i)).collect();
        let held = before.iter().position(|&h| h == Some(k));
        let r = s.remove_vehicle(k).unwrap();
        removed.push(k);
        assert_eq!(r.orphan, held);
        // the points listed moved, and only those; the orphan first
        if let Some(o) = held {
            assert_eq!(r.moved[0].0, o);
        }
        for (i, &was) in before.iter().enumerate() {
            let now = s.vehicle_of(i);
            match r.moved.iter().find(|m| m.0 == i) {
                Some(&(_, j)) => assert_eq!(now, Some(j)),
                None => assert_eq!(now, was),
            }
        }
        let a = s.assignment().unwrap();
        assert!(a.vehicle_of_point.iter().all(|j| !removed.contains(j)));
        assert!(is_injective(&a, v.len()));
        let f = fresh_total(p, v, &removed);
        assert!((a.total - f).abs() <= 1e-9 * f, "after removing {removed:?}: {} vs {f}", a.total);
        assert_certified(p, v, &s, 1e-7);
        assert_eq!(s.duals().v[k], f64::NEG_INFINITY);
    }
    s
}

#[test]
fn repairs_equal_fresh_solves_until_the_spares_run_out() {
    let mut rng = Rng::new(31, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 40, 46);
    let s0 = Solver::new(&p, &v).unwrap();
    let a0 = s0.assignment().unwrap().vehicle_of_point;
    let spare = (0..46).find(|j| !a0.contains(j)).unwrap();
    // 6 spares: holders of points 3, 17, 0, a spare, the holder of 39 (5 spares used)
    let order = [a0[3], a0[17], spare, a0[0], a0[39]];
    let mut s = remove_all(&p, &v, &order);
    // one spare left: remove it, then a holder has no replacement
    let left = (0..46).find(|&j| !order.contains(&j) && (0..40).all(|i| s.vehicle_of(i) != Some(j))).unwrap();
    assert_eq!(s.remove_vehicle(left).unwrap(), Repair { orphan: None, moved: vec![] });
    let holder = s.vehicle_of(5).unwrap();
    assert_eq!(s.remove_vehicle(holder), Err(AssignError::NoSpareVehicle { point: 5 }));
    assert_eq!(s.vehicle_of(5), None);
    assert!(s.assignment().is_none());
    // the others keep theirs, optimally for the points still covered
    let others: Vec<V2> = (0..40).filter(|&i| i != 5).map(|i| p[i]).collect();
    let kept: Vec<V2> = (0..46).filter(|j| (0..40).any(|i| s.vehicle_of(i) == Some(*j))).map(|j| v[j]).collect();
    let total: f64 = (0..40).filter_map(|i| s.vehicle_of(i).map(|j| (p[i] - v[j]).norm())).sum();
    let f = assign_points(&others, &kept).unwrap().total;
    assert!((total - f).abs() <= 1e-9 * f);
    assert_certified(&p, &v, &s, 1e-7);
    assert_eq!(s.remove_vehicle(holder), Err(AssignError::UnknownVehicle { vehicle: holder }));
    assert_eq!(s.remove_vehicle(46), Err(AssignError::UnknownVehicle { vehicle: 46 }));
}

#[test]
fn square_problems_have_no_spare_to_repair_with() {
    let mut rng = Rng::new(32, Stream::Target, 0);
    let (p, v) = random_coords(&mut rng, 10, 10);
    let mut s = Solver::new(&p, &v).unwrap();
    let j = s.vehicle_of(4).unwrap();
    assert_eq!(s.remove_vehicle(j), Err(AssignError::NoSpareVehicle { point: 4 }));
}

#[test]
fn repairs_on_swarm_1k_with_spares() {
    let (p, mut v) = instances::swarm_coords(BENCH_SEED, &instances::SWARMS[0]);
    let mut rng = Rng::new(33, Stream::Target, 0);
    v.extend((0..25).map(|_| V2::new(rng.range(-9e3, 9e3), rng.range(-9e3, 9e3))));
    let s0 = Solver::new(&p, &v).unwrap();
    let a0 = s0.assignment().unwrap().vehicle_of_point;
    let order: Vec<usize> = [7usize, 500, 1000, 250, 3].iter().map(|&i| a0[i]).collect();
    remove_all(&p, &v, &order);
}
