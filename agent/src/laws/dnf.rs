//! `dnf`: a decentralised navigation function (docs/laws.md; DESIGN 7 "what works"),
//! in the line of Dimarogonas, Loizou, Kyriakopoulos and Zavlanos (Automatica 2006).
//! UGV i uses its own goal, the UGVs it perceives within its sensing zone eps only,
//! and each such neighbour's goal (from the goal set every agent holds); it never needs
//! the coordinator's globals. In the scaled frame x^ = x / L, N_i = {j : r_ij < eps},
//! gamma_j = |x^_j - x^_dj|^2:
//!
//! ```text
//! Gamma_i      = gamma_i + sum_{j in N_i} (1 - beta~_ij) gamma_j
//! B_i          = 2 sum_{j in N_i} ln beta~_ij
//! phi_i        = Gamma_i exp(-exp(B_i / k))
//! grad_i phi_i = exp(-exp(B_i/k)) [ grad_i Gamma_i - (Gamma_i / k) exp(B_i/k) grad_i B_i ]
//! grad_i Gamma_i = 2 (x^_i - x^_di) - sum_{j in N_i} gamma_j grad_i beta~_ij
//! grad_i beta~_ij = beta~_ij (d ln(beta_ij - b0) / ds) 2 (x^_i - x^_j)
//! u_i          = sat_vmax(-K L grad_i phi_i)                         [m/s]
//! ```
//!
//! (1 - beta~_ij) = -expm1(ln beta~_ij) and beta~_ij = exp(ln beta~_ij) come from the
//! log-domain pair term of DESIGN 2.1; a breached shell (r <= R) is the paper law's
//! full-speed escape. Results: docs/experiments.md.

use cordon_core::frame::Vehicle;
use cordon_core::navigation::{grad_phi, neighbour_terms, ugv_velocity, NavParams, Neighbourhood};
use cordon_core::scenario::check::Bound;
use cordon_core::scenario::defaults;
use cordon_core::{collision::PairTerm, geometry::saturate, V2};

use super::{Law, LawCtx, LawKey, Spec, UgvInput, UgvLaw};
use crate::perception::Seen;

pub const LAWS: &[Law] = &[Law::Ugv(Spec { name: "dnf", keys: KEYS, messages: false, make })];

/// `[ugv.dnf]`.
const KEYS: &[LawKey] = &[
    LawKey {
        name: "gain",
        doc: "K of u_i = sat(-K L grad_i phi_i), 1/s",
        default: defaults::UGV_GAIN,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1e6, None),
    },
    LawKey {
        name: "k",
        doc: "k, the exponent of phi_i",
        default: defaults::UGV_K,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1e3, None),
    },
];

fn make(c: &LawCtx) -> Box<dyn UgvLaw> {
    let nav = NavParams { gain: c.keys.get("gain"), k: c.keys.get("k"), ..c.model.ugv_nav };
    Box::new(Dnf { nav, max_speed: c.model.scenario.ugv.max_speed })
}

/// The law of one UGV: its navigation parameters (L, shell of `[ugv]`; K, k of
/// `[ugv.dnf]`) and its speed limit, m/s.
#[derive(Debug, Clone)]
pub struct Dnf {
    nav: NavParams,
    max_speed: f64,
}

impl UgvLaw for Dnf {
    fn needs_globals(&self) -> bool {
        false
    }

    fn velocity(&mut self, x: &UgvInput) -> V2 {
        match gradient(x.id, x.me.pos, x.goal, x.seen, x.goals, &self.nav) {
            Ok(g) => saturate(-g * (self.nav.gain * self.nav.length_unit), self.max_speed),
            Err(nb) => ugv_velocity(x.me.pos, x.goal, &nb, None, &self.nav, self.max_speed),
        }
    }
}

/// grad_i phi_i (scaled) of UGV `id` at `x_i` (metres) with goal `goal_i`, from the
/// UGVs it perceived and every UGV's goal (metres). A neighbour with no goal in `goals`
/// counts as on its goal (gamma_j = 0). Err: a shell is breached (the neighbourhood
/// carries the escape direction).
pub fn gradient(
    id: usize,
    x_i: V2,
    goal_i: V2,
    seen: &[Seen],
    goals: &[V2],
    nav: &NavParams,
) -> Result<V2, Neighbourhood> {
    let l = nav.length_unit;
    let nb = neighbour_terms(id, x_i, seen.iter().map(|s| (s.id, s.vehicle.pos)), &nav.shell, l);
    if nb.breaches > 0 {
        return Err(nb);
    }
    let err = (x_i - goal_i) / l;
    let mut gamma = err.norm_squared();
    let mut grad_gamma = err * 2.0;
    for Seen { id: j, vehicle: Vehicle { pos: x_j, .. }, .. } in seen.iter().copied() {
        if j == id {
            continue;
        }
        let d = (x_i - x_j) / l;
        if let PairTerm::Near { ln_beta_tilde, dln_ds } = nav.shell.pair(d.norm_squared()) {
            let gamma_j = goals.get(j).map_or(0.0, |g| ((x_j - g) / l).norm_squared());
            gamma += -ln_beta_tilde.exp_m1() * gamma_j;
            grad_gamma -= d * (2.0 * gamma_j * ln_beta_tilde.exp() * dln_ds);
        }
    }
    Ok(grad_phi(gamma, nb.log_beta, grad_gamma, nb.grad_log_beta, nav.k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use cordon_core::testing::admissible;
    use cordon_core::collision::Shell;
    use cordon_core::navigation::phi;
    use cordon_core::rng::{Rng, Stream};

    fn params() -> NavParams {
        NavParams { length_unit: 100.0, shell: Shell::new(200.0, 100.0, 100.0), k: 4.0, gain: 0.5 }
    }

    fn seen(pos: &[V2]) -> Vec<Seen> {
        pos.iter().enumerate().map(|(id, &p)| Seen { id, vehicle: Vehicle { pos: p, vel: V2::zeros(), alive: true }, msg: None }).collect()
    }

    /// phi_i straight from its definition (beta~ by `Shell::beta_tilde`, not the
    /// log-domain pair term the law uses), as a function of x_i alone.
    fn phi_i(i: usize, x_i: V2, pos: &[V2], goals: &[V2], p: &NavParams) -> f64 {
        let l = p.length_unit;
        let mut gamma = ((x_i - goals[i]) / l).norm_squared();
        let mut b = 0.0;
        for (j, &x_j) in pos.iter().enumerate().filter(|(j, _)| *j != i) {
            let s = ((x_i - x_j) / l).norm_squared();
            if s < p.shell.eps2 {
                let bt = p.shell.beta_tilde(s);
                assert!(bt > 0.0, "breach in a test configuration");
                gamma += (1.0 - bt) * ((x_j - goals[j]) / l).norm_squared();
                b += 2.0 * bt.ln();
            }
        }
        phi(gamma, b, p.k)
    }

    #[test]
    fn gradient_matches_central_finite_differences() {
        let p = params();
        let mut rng = Rng::new(7, Stream::Target, 0);
        let mut weighted = 0;
        for _ in 0..40 {
            let pos = admissible(&mut rng, 6, 180.0, 115.0); // 1.15 R
            let goals: Vec<V2> = (0..6).map(|_| V2::new(rng.range(-300.0, 300.0), rng.range(-300.0, 300.0))).collect();
            let all = seen(&pos);
            for i in 0..pos.len() {
                let an = gradient(i, pos[i], goals[i], &all, &goals, &p).expect("admissible");
                let h = 1e-5 * p.length_unit; // metres; 1e-5 in the scaled frame
                let mut fd = V2::zeros();
                for c in 0..2 {
                    let (mut plus, mut minus) = (pos[i], pos[i]);
                    plus[c] += h;
                    minus[c] -= h;
                    fd[c] = (phi_i(i, plus, &pos, &goals, &p) - phi_i(i, minus, &pos, &goals, &p)) / 2e-5;
                }
                let rel = (fd - an).norm() / an.norm();
                assert!(rel < 1e-6, "rel err {rel}: fd {fd:?} an {an:?}");
                weighted += usize::from(pos.iter().enumerate().any(|(j, q)| j != i && (q - pos[i]).norm() < 200.0));
            }
        }
        assert!(weighted > 60, "too few configurations exercised the neighbour terms: {weighted}");
    }

    /// Far UGVs (r >= eps) change no bit: the law sees its sensing zone only.
    #[test]
    fn far_vehicles_weigh_nothing_and_a_guard_on_its_goal_yields() {
        let p = params();
        let pos = [V2::new(0.0, 0.0), V2::new(150.0, 0.0), V2::new(2000.0, 0.0)];
        let goals = [V2::new(300.0, 0.0), V2::new(150.0, 0.0), V2::new(-5000.0, 0.0)];
        let near = gradient(1, pos[1], goals[1], &seen(&pos[..2]), &goals, &p).expect("admissible");
        let all = gradient(1, pos[1], goals[1], &seen(&pos), &goals, &p).expect("admissible");
        assert_eq!((near.x.to_bits(), near.y.to_bits()), (all.x.to_bits(), all.y.to_bits()));
        // UGV 1 sits on its goal and UGV 0 must pass it: 1 yields (u = -grad, +x) with
        // the weight of 0's goal error; were 0 on its goal too, 1 would not move.
        assert!(all.x < 0.0, "{all:?}");
        let settled = [pos[0], goals[1], goals[2]];
        let still = gradient(1, pos[1], goals[1], &seen(&pos), &settled, &p).expect("admissible");
        assert_eq!(still, V2::zeros());
    }
}
