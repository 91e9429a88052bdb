//! swarm-10k: 9,940 guard points of the cells layout (k = 70, a 42 km square) and 9,940
//! UGVs in the 30 km disc, solved from the coordinates and proven optimal by the dual
//! certificate (every reduced cost >= 0 within 1e-6 m over all 98.8 million pairs).
//! A few seconds in --release; skipped in debug builds (minutes there).

use super::*;

#[test]
#[cfg_attr(debug_assertions, ignore = "release only (cargo test --release): minutes in a debug build")]
fn swarm_10k_is_solved_optimally_with_a_dual_certificate() {
    let (p, v) = instances::swarm_coords(BENCH_SEED, &instances::SWARMS[1]);
    assert_eq!((p.len(), v.len()), (9940, 9940));
    let s = Solver::new(&p, &v).unwrap();
    let a = s.assignment().unwrap();
    assert!(is_injective(&a, v.len()));
    let x = a.vehicle_of_point.clone();
    let violation = certify(&p, &v, &x, &s.duals());
    assert!(violation.worst() <= 1e-6, "{violation:?}");
    // LP duality: the dual objective equals the total (square problem: no spares)
    let d = s.duals();
    let dual: f64 = d.u.iter().chain(&d.v).sum();
    assert!((dual - a.total).abs() <= 1e-9 * a.total, "dual {dual} vs total {}", a.total);
}
