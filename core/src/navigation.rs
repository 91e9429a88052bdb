//! Multi-robot navigation functions: the UGV function phi_g of paper eq. (1) and the
//! gradient machinery shared with the UAV formation function phi_a (section III-D).
//!
//! Log-domain form of DESIGN 2.1–2.2, all in the scaled frame `x^ = x / L`:
//!
//! ```text
//! B          = ln beta = 2 sum_{i<j, r_ij < eps} ln beta~_ij
//! phi        = gamma * exp(-exp(B / k))
//! grad_i phi = exp(-exp(B/k)) [ grad_i gamma - (gamma / k) exp(B/k) grad_i B ]
//! grad_i B   = 2 sum_{j: r_ij < eps} grad_i beta_ij / (beta_ij - b0)
//! ```
//!
//! The same functions serve the coordinator (global gamma, B), the agents (their own
//! neighbour terms) and both `comm.nav` modes: "central" uses the global (gamma, B),
//! "local" the agent's own (gamma_i, B_i) — the only difference between the two.

use crate::collision::{PairTerm, Shell};
use crate::geometry::{saturate, V2};

/// Parameters of one group's navigation function.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavParams {
    /// L, metres per scaled unit.
    pub length_unit: f64,
    /// The group's shell (eps, R; scaled).
    pub shell: Shell,
    /// k, the tuning exponent (k_g or k_a).
    pub k: f64,
    /// K, the control gain (K_g in 1/s for UGVs, K_a in 1/s^2 for UAVs).
    pub gain: f64,
}

/// Global value terms of a navigation function: gamma and B = ln beta.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavTerms {
    /// gamma, scaled square metres.
    pub gamma: f64,
    /// B = ln beta (normalised beta, DESIGN 2.1); 0 when no pair is closer than eps.
    pub log_beta: f64,
    /// Pairs with r <= R (shell breaches) at this configuration.
    pub breaches: u32,
}

/// phi = gamma * exp(-exp(B / k)) (paper eq. 1 as written in the seed).
pub fn phi(gamma: f64, log_beta: f64, k: f64) -> f64 {
    gamma * (-(log_beta / k).exp()).exp()
}

/// grad_i phi (scaled) from (gamma, B) — global or local — and the agent's own
/// gradient terms `grad_i gamma` and `grad_i B` (both scaled).
pub fn grad_phi(gamma: f64, log_beta: f64, grad_gamma_i: V2, grad_log_beta_i: V2, k: f64) -> V2 {
    let e = (log_beta / k).exp();
    let f = (-e).exp();
    (grad_gamma_i - grad_log_beta_i * (gamma / k * e)) * f
}

/// What agent i knows of its neighbours (r < eps), DESIGN 2.2.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Neighbourhood {
    /// grad_i B, scaled.
    pub grad_log_beta: V2,
    /// B_i = 2 sum_{j in N_i} ln beta~_ij (the local variant's B).
    pub log_beta: f64,
    /// Number of neighbours inside the protected radius.
    pub breaches: u32,
    /// Sum of unit vectors pointing away from breaching neighbours (metres-free).
    pub escape: V2,
}

/// Neighbour terms of a vehicle at `x_i` (metres) given the others' positions
/// `(id, x_j)` (metres). Pairs at r >= eps contribute nothing and cost one distance.
/// `id` breaks the tie of exactly coincident vehicles deterministically.
pub fn neighbour_terms(
    id: usize,
    x_i: V2,
    others: impl IntoIterator<Item = (usize, V2)>,
    shell: &Shell,
    length_unit: f64,
) -> Neighbourhood {
    let mut n = Neighbourhood::default();
    for (j, x_j) in others {
        if j == id {
            continue;
        }
        let d = (x_i - x_j) / length_unit;
        let s = d.norm_squared();
        match shell.pair(s) {
            PairTerm::Far => {}
            PairTerm::Near { ln_beta_tilde, dln_ds } => {
                n.log_beta += 2.0 * ln_beta_tilde;
                // grad_i ln(beta_ij - b0) = dln/ds * 2 d; both ordered pairs count.
                n.grad_log_beta += d * (4.0 * dln_ds);
            }
            PairTerm::Breach => {
                n.breaches += 1;
                let norm = d.norm();
                n.escape += if norm > 0.0 {
                    d / norm
                } else if id < j {
                    V2::new(-1.0, 0.0)
                } else {
                    V2::new(1.0, 0.0)
                };
            }
        }
    }
    n
}

/// B over all pairs i < j of `pos` (metres), the coordinator's view; breached pairs
/// are counted and contribute nothing (they are never a number to feed on).
/// Entries with `alive[i] == false` are skipped.
pub fn global_log_beta(pos: &[V2], alive: &[bool], shell: &Shell, length_unit: f64) -> (f64, u32) {
    let mut b = 0.0;
    let mut breaches = 0;
    let reach2 = shell.eps2 * length_unit * length_unit;
    for i in 0..pos.len() {
        if !alive[i] {
            continue;
        }
        for j in (i + 1)..pos.len() {
            if !alive[j] {
                continue;
            }
            add_pair(&mut b, &mut breaches, pos[i] - pos[j], shell, length_unit, reach2);
        }
    }
    (b, breaches)
}

/// One unordered pair's share of B (both ordered pairs) for the metric offset `dm`,
/// with `reach2 = eps^2 L^2`: a metric test first (cheap), then the scaled shell.
/// Shared by [`global_log_beta`] and the grid version, so both give the same bits.
pub(crate) fn add_pair(b: &mut f64, breaches: &mut u32, dm: V2, shell: &Shell, length_unit: f64, reach2: f64) {
    if dm.norm_squared() >= reach2 {
        return;
    }
    let d = dm / length_unit;
    match shell.pair(d.norm_squared()) {
        PairTerm::Far => {}
        PairTerm::Near { ln_beta_tilde, .. } => *b += 2.0 * ln_beta_tilde,
        PairTerm::Breach => *breaches += 1,
    }
}

/// gamma = sum_i |x^_i - x^_di|^2 over the live UGVs (scaled, DESIGN 2.2), in id order.
pub fn ugv_gamma(pos: &[V2], goals: &[V2], alive: &[bool], length_unit: f64) -> f64 {
    let mut gamma = 0.0;
    for i in 0..pos.len() {
        if alive[i] {
            gamma += ((pos[i] - goals[i]) / length_unit).norm_squared();
        }
    }
    gamma
}

/// Global UGV terms: gamma = sum_i |x^_i - x^_di|^2 and B (DESIGN 2.2).
pub fn ugv_terms(pos: &[V2], goals: &[V2], alive: &[bool], p: &NavParams) -> NavTerms {
    let gamma = ugv_gamma(pos, goals, alive, p.length_unit);
    let (log_beta, breaches) = global_log_beta(pos, alive, &p.shell, p.length_unit);
    NavTerms { gamma, log_beta, breaches }
}

/// Whether the agent uses the coordinator's global (gamma, B) or only its own data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavMode {
    Central,
    Local,
}

/// One UGV's velocity command u_i = sat_vmax(-K_g L grad_i phi_g) [m/s] (DESIGN 2.2).
///
/// `global` is the coordinator's (gamma, B) for this tick (used in `NavMode::Central`);
/// in `NavMode::Local` the agent uses gamma_i = |x^_i - x^_di|^2 and its own B_i.
/// A breached shell overrides everything: full speed straight away from the intruders.
pub fn ugv_velocity(
    x_i: V2,
    goal_i: V2,
    nb: &Neighbourhood,
    global: Option<&NavTerms>,
    p: &NavParams,
    max_speed: f64,
) -> V2 {
    if nb.breaches > 0 {
        let n = nb.escape.norm();
        return if n > 0.0 { nb.escape * (max_speed / n) } else { V2::zeros() };
    }
    let err = (x_i - goal_i) / p.length_unit;
    let (gamma, log_beta) = match global {
        Some(g) => (g.gamma, g.log_beta),
        None => (err.norm_squared(), nb.log_beta),
    };
    let grad = grad_phi(gamma, log_beta, err * 2.0, nb.grad_log_beta, p.k);
    saturate(-grad * (p.gain * p.length_unit), max_speed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Rng, Stream};
    use crate::testing::admissible;

    fn params() -> NavParams {
        NavParams { length_unit: 100.0, shell: Shell::new(200.0, 100.0, 100.0), k: 4.0, gain: 0.5 }
    }

    fn phi_of(pos: &[V2], goals: &[V2], p: &NavParams) -> f64 {
        let alive = vec![true; pos.len()];
        let t = ugv_terms(pos, goals, &alive, p);
        assert_eq!(t.breaches, 0);
        phi(t.gamma, t.log_beta, p.k)
    }

    fn analytic_grad(i: usize, pos: &[V2], goals: &[V2], p: &NavParams) -> V2 {
        let alive = vec![true; pos.len()];
        let t = ugv_terms(pos, goals, &alive, p);
        let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.shell, p.length_unit);
        grad_phi(t.gamma, t.log_beta, (pos[i] - goals[i]) / p.length_unit * 2.0, nb.grad_log_beta, p.k)
    }

    #[test]
    fn gradient_matches_central_finite_differences() {
        let p = params();
        let mut rng = Rng::new(42, Stream::Target, 0);
        let mut checked_near = 0;
        for _ in 0..30 {
            let pos = admissible(&mut rng, 6, 180.0, 115.0); // 1.15 R
            let goals: Vec<V2> = (0..6).map(|_| V2::new(rng.range(-300.0, 300.0), rng.range(-300.0, 300.0))).collect();
            for i in 0..pos.len() {
                let an = analytic_grad(i, &pos, &goals, &p);
                let h = 1e-5 * p.length_unit; // metres; 1e-5 in the scaled frame
                let mut fd = V2::zeros();
                for c in 0..2 {
                    let mut plus = pos.clone();
                    let mut minus = pos.clone();
                    plus[i][c] += h;
                    minus[i][c] -= h;
                    fd[c] = (phi_of(&plus, &goals, &p) - phi_of(&minus, &goals, &p)) / (2e-5);
                }
                let rel = (fd - an).norm() / an.norm();
                assert!(rel < 1e-6, "rel err {rel}: fd {fd:?} an {an:?}");
                let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.shell, p.length_unit);
                if nb.grad_log_beta.norm() > 0.0 {
                    checked_near += 1;
                }
            }
        }
        assert!(checked_near > 30, "too few configurations exercised the collision term");
    }

    #[test]
    fn hessian_at_goal_is_two_exp_minus_beta_root_identity() {
        let p = params();
        // Guard-point-like goals with some pairs closer than eps (B != 0 at the goal).
        let goals = vec![
            V2::new(0.0, 0.0),
            V2::new(187.5, 0.0),
            V2::new(375.0, 0.0),
            V2::new(0.0, 150.0),
            V2::new(500.0, 500.0),
        ];
        let alive = vec![true; goals.len()];
        let t = ugv_terms(&goals, &goals, &alive, &p);
        assert!(t.log_beta < 0.0);
        let expected = 2.0 * (-(t.log_beta / p.k).exp()).exp();
        let h = 1e-6 * p.length_unit;
        for i in 0..goals.len() {
            for c in 0..2 {
                let mut plus = goals.clone();
                let mut minus = goals.clone();
                plus[i][c] += h;
                minus[i][c] -= h;
                for (j, _) in goals.iter().enumerate() {
                    let gp = analytic_grad(j, &plus, &goals, &p);
                    let gm = analytic_grad(j, &minus, &goals, &p);
                    let col = (gp - gm) / 2e-6;
                    for r in 0..2 {
                        let want = if i == j && r == c { expected } else { 0.0 };
                        assert!((col[r] - want).abs() < 1e-6, "H[{j}{r},{i}{c}] = {} want {want}", col[r]);
                    }
                }
            }
        }
    }

    #[test]
    fn local_mode_differs_only_in_gamma_and_b() {
        let p = params();
        let pos = vec![V2::new(0.0, 0.0), V2::new(150.0, 0.0), V2::new(1000.0, 0.0)];
        let goals = vec![V2::new(500.0, 0.0), V2::new(-500.0, 0.0), V2::new(1000.0, 10.0)];
        let alive = vec![true; 3];
        let t = ugv_terms(&pos, &goals, &alive, &p);
        let nb = neighbour_terms(2, pos[2], pos.iter().copied().enumerate(), &p.shell, p.length_unit);
        // vehicle 2 has no neighbours: local gamma is its own, B_i = 0
        let local = ugv_velocity(pos[2], goals[2], &nb, None, &p, 11.11);
        let central = ugv_velocity(pos[2], goals[2], &nb, Some(&t), &p, 11.11);
        assert!(local.norm() > 0.0 && central.norm() > 0.0);
        let want_local = -((pos[2] - goals[2]) / 100.0 * 2.0) * (-1f64).exp() * 50.0;
        assert!((local - want_local).norm() < 1e-12);
        assert!((central - want_local).norm() > 1e-6, "global B of the close pair must matter");
    }

    #[test]
    fn breach_escapes_at_full_speed() {
        let p = params();
        let pos = [V2::new(0.0, 0.0), V2::new(50.0, 0.0)];
        let nb = neighbour_terms(0, pos[0], pos.iter().copied().enumerate(), &p.shell, p.length_unit);
        assert_eq!(nb.breaches, 1);
        let u = ugv_velocity(pos[0], V2::new(100.0, 0.0), &nb, None, &p, 11.11);
        assert!((u - V2::new(-11.11, 0.0)).norm() < 1e-12);
    }
}
