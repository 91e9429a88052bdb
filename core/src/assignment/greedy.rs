//! Greedy assignment: the cheapest remaining pair first.

use super::{check, finish, AssignError, Assignment};

/// Greedy: repeatedly take the globally cheapest remaining (point, vehicle) pair.
pub fn greedy(cost: &[Vec<f64>]) -> Result<Assignment, AssignError> {
    let (rows, cols) = check(cost)?;
    let mut pairs: Vec<(f64, usize, usize)> =
        (0..rows).flat_map(|r| (0..cols).map(move |c| (r, c))).map(|(r, c)| (cost[r][c], r, c)).collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut of_point = vec![usize::MAX; rows];
    let mut used = vec![false; cols];
    for (_, r, c) in pairs {
        if of_point[r] == usize::MAX && !used[c] {
            of_point[r] = c;
            used[c] = true;
        }
    }
    Ok(finish(cost, of_point))
}
