//! Support for the tests of this crate and of the crates built on it: never used by a run.

use crate::geometry::V2;
use crate::rng::Rng;

/// `n` points drawn uniformly in the square `[-box_m, box_m]^2` (metres), every pair
/// farther apart than `min_sep_m`: an admissible configuration for the navigation
/// functions when `min_sep_m` exceeds the protected radius. Loops forever if `n` such
/// points do not fit.
pub fn admissible(rng: &mut Rng, n: usize, box_m: f64, min_sep_m: f64) -> Vec<V2> {
    let mut v: Vec<V2> = Vec::new();
    while v.len() < n {
        let c = V2::new(rng.range(-box_m, box_m), rng.range(-box_m, box_m));
        if v.iter().all(|q| (q - c).norm() > min_sep_m) {
            v.push(c);
        }
    }
    v
}
