//! `consensus`: the paper's UGV law (DESIGN 2.2) on each agent's estimates of the
//! global gamma and B, made by dynamic average consensus with the UGVs it perceives
//! (docs/laws.md "consensus"). It never needs the coordinator's globals.
//!
//! Each UGV i tracks the average of two signals over the UGVs, r_i = (gamma_i, B_i / 2)
//! with gamma_i = |x^_i - x^_di|^2 and B_i = 2 sum_{j in N_i} ln beta~_ij, whose sums
//! are the global gamma and B. The estimator is the proportional-integral one of Kia,
//! Van Scoy, Cortes, Freeman, Lynch and Martinez (IEEE Control Systems Magazine 2019,
//! "PI dynamic average consensus"), one step a tick, with Metropolis weights
//! a_ij = 1 / (1 + max(d_i, d_j)) over the perceived UGVs (within `comm.range`) that
//! sent a message (d: their number):
//!
//! ```text
//! e_i  = sum_j a_ij (z_i - z_j)
//! z_i <- z_i - alpha (z_i - r_i) - b e_i - v_i           z_i(0) = r_i(0)
//! v_i <- (1 - lambda) v_i + alpha b e_i                  v_i(0) = 0
//! b    = beta / (1 + d)                                  (d = comm.delay_ticks)
//! gamma^ = max(N z_i,gamma, gamma_i)     B^ = N z_i,B    (N = ugv.count)
//! u_i  = sat_vmax(-K L grad_i phi(gamma^, B_b))          the paper's law
//! ```
//!
//! B_b, the B of the barrier: the agent's own B_i (`own_barrier = 1`, the default), or
//! the estimate B^ (`own_barrier = 0`). DESIGN 7 found that in a component of m < N / k
//! agents B^ is about N / m times the component's B and the barrier term
//! `exp(B/k) grad B_i` vanishes (shells breached at a comm range of 350 m); since the
//! true B is at most B_i, the own B_i gives a barrier at least as strong as the global
//! one. Messages: (z_gamma, z_B, v_gamma, v_B, d_i, 0).

use cordon_core::frame::LAW_WORDS;
use cordon_core::navigation::{neighbour_terms, phi, ugv_velocity, NavParams, NavTerms};
use cordon_core::scenario::check::Bound;
use cordon_core::scenario::defaults;
use cordon_core::V2;

use super::{Law, LawCtx, LawKey, Spec, UgvInput, UgvLaw};

pub const LAWS: &[Law] = &[Law::Ugv(Spec { name: "consensus", keys: KEYS, messages: true, make })];

/// `[ugv.consensus]`.
const KEYS: &[LawKey] = &[
    LawKey {
        name: "gain",
        doc: "K of u_i = sat(-K L grad_i phi), 1/s",
        default: defaults::UGV_GAIN,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1e6, None),
    },
    LawKey {
        name: "k",
        doc: "k, the exponent of phi",
        default: defaults::UGV_K,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1e3, None),
    },
    LawKey {
        name: "alpha",
        doc: "alpha, the estimator's pull to the own signal, per tick",
        default: 0.05,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1.0, None),
    },
    LawKey {
        name: "beta",
        doc: "beta, the estimator's consensus gain, per tick (Metropolis weights: <= 1)",
        default: 0.5,
        lo: Bound::Open(0.0, None),
        hi: Bound::Closed(1.0, None),
    },
    LawKey {
        name: "lambda",
        doc: "lambda, the leak of the estimator's integral state, per tick (forgets the bias of asymmetric links)",
        default: 0.001,
        lo: Bound::Closed(0.0, None),
        hi: Bound::Closed(1.0, None),
    },
    LawKey {
        name: "own_barrier",
        doc: "1: the barrier uses the agent's own B_i; 0: the estimate of the global B",
        default: 1.0,
        lo: Bound::Closed(0.0, None),
        hi: Bound::Closed(1.0, None),
    },
];

fn make(c: &LawCtx) -> Box<dyn UgvLaw> {
    let nav = NavParams { gain: c.keys.get("gain"), k: c.keys.get("k"), ..c.model.ugv_nav };
    Box::new(Consensus {
        nav,
        max_speed: c.model.scenario.ugv.max_speed,
        n: c.model.n_ugv() as f64,
        alpha: c.keys.get("alpha"),
        // a message is a tick old when it arrives, plus the delay: a smaller step keeps
        // the delayed iteration stable
        beta: c.keys.get("beta") / (1.0 + f64::from(c.model.scenario.comm.delay_ticks)),
        lambda: c.keys.get("lambda"),
        own_barrier: c.keys.get("own_barrier") >= 0.5,
        est: None,
        degree: 0,
        tick: 0,
        history: std::collections::VecDeque::new(),
        keep: c.model.scenario.comm.delay_ticks as usize + crate::perception::LOOKBACK + 3,
        phi: -1.0,
    })
}

/// The estimator's state: z and v for (gamma, B / 2).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Estimate {
    z: [f64; 2],
    v: [f64; 2],
}

/// One UGV's law and estimator.
#[derive(Debug, Clone)]
pub struct Consensus {
    nav: NavParams,
    max_speed: f64,
    /// N.
    n: f64,
    alpha: f64,
    /// b, the consensus step actually used.
    beta: f64,
    lambda: f64,
    own_barrier: bool,
    est: Option<Estimate>,
    degree: usize,
    /// The tick of the last step.
    tick: u64,
    /// Its own (tick, z, degree) of the latest ticks, for like-aged differences.
    history: std::collections::VecDeque<(u64, [f64; 2], f64)>,
    /// How many ticks it keeps: as far back as a perceived message can be.
    keep: usize,
    /// The estimate of phi_g of the last tick.
    phi: f64,
}

impl Consensus {
    /// Its own z and degree after its step of tick `s` (a neighbour's message time).
    fn own_at(&self, s: f64) -> Option<([f64; 2], f64)> {
        let first = self.history.front()?.0 as f64;
        let i = s - first;
        if i.is_nan() || i < 0.0 || i.fract() != 0.0 {
            return None;
        }
        self.history.get(i as usize).filter(|h| h.0 as f64 == s).map(|h| (h.1, h.2))
    }
}

impl UgvLaw for Consensus {
    fn needs_globals(&self) -> bool {
        false
    }

    fn velocity(&mut self, x: &UgvInput) -> V2 {
        let (lu, shell) = (self.nav.length_unit, &self.nav.shell);
        let nb = neighbour_terms(x.id, x.me.pos, x.seen.iter().map(|s| (s.id, s.vehicle.pos)), shell, lu);
        let err = (x.me.pos - x.goal) / lu;
        let r = [err.norm_squared(), 0.5 * nb.log_beta];
        // neighbours: the UGVs perceived (within comm.range) that sent a message
        let near: Vec<([f64; 2], f64, f64)> = x
            .seen
            .iter()
            .filter(|s| s.id != x.id)
            .filter_map(|s| s.msg)
            .map(|m| ([m[0], m[1]], m[4], m[5]))
            .collect();
        let mut est = self.est.unwrap_or(Estimate { z: r, v: [0.0; 2] });
        // Like-aged differences: j's estimate of tick s (its message may be stale by the
        // delay and by drops) against this agent's own of the same tick, and the
        // degrees both sent that tick, so that a_ij = a_ji and the terms of a link cancel
        // in the sum of v (exactly on links without drops).
        let mut e = [0.0; 2];
        for (z_j, d_j, s_j) in near.iter().filter(|_| self.est.is_some()) {
            let (z_i, d_i) = self.own_at(*s_j).unwrap_or((est.z, self.degree as f64));
            let a = 1.0 / (1.0 + d_i.max(*d_j));
            for (k, e) in e.iter_mut().enumerate() {
                *e += a * (z_i[k] - z_j[k]);
            }
        }
        for k in 0..2 {
            let z = est.z[k] - self.alpha * (est.z[k] - r[k]) - self.beta * e[k] - est.v[k];
            est.v[k] = (1.0 - self.lambda) * est.v[k] + self.alpha * self.beta * e[k];
            est.z[k] = z;
        }
        self.est = Some(est);
        self.degree = near.len();
        self.tick = x.tick;
        self.history.push_back((x.tick, est.z, self.degree as f64));
        while self.history.len() > self.keep {
            self.history.pop_front();
        }
        let gamma = (self.n * est.z[0]).max(r[0]);
        let log_beta = (self.n * est.z[1]).min(0.0);
        self.phi = phi(gamma, log_beta, self.nav.k);
        let barrier = if self.own_barrier { nb.log_beta } else { log_beta };
        let global = NavTerms { gamma, log_beta: barrier, breaches: 0 };
        ugv_velocity(x.me.pos, x.goal, &nb, Some(&global), &self.nav, self.max_speed)
    }

    fn message(&self) -> [f64; LAW_WORDS] {
        let e = self.est.unwrap_or(Estimate { z: [0.0; 2], v: [0.0; 2] });
        [e.z[0], e.z[1], e.v[0], e.v[1], self.degree as f64, self.tick as f64]
    }

    fn phi_estimate(&self) -> Option<f64> {
        (self.phi >= 0.0).then_some(self.phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::Seen;
    use cordon_core::frame::{Msg, Vehicle};
    use cordon_core::model::Model;
    use cordon_core::scenario::parse;
    use std::sync::Arc;

    fn model(n: u32) -> Arc<Model> {
        let text = format!(
            "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = {n}\ncontroller = \"consensus\"\n[uav]\ncount = 3\n"
        );
        Arc::new(Model::new(&parse(&text, "c.toml", "c", &[]).unwrap()).unwrap())
    }

    fn law(m: &Arc<Model>) -> Consensus {
        let nav = NavParams { gain: 0.5, k: 4.0, ..m.ugv_nav };
        Consensus {
            nav,
            max_speed: 11.0,
            n: m.n_ugv() as f64,
            alpha: 0.05,
            beta: 0.5,
            lambda: 0.0,
            own_barrier: true,
            est: None,
            degree: 0,
            tick: 0,
            history: std::collections::VecDeque::new(),
            keep: 40,
            phi: -1.0,
        }
    }

    /// A connected line of 38 UGVs, still, each its own goal error: every agent's
    /// estimate of the global gamma and B converges to the coordinator's sums, messages
    /// relayed one tick late as the world relays them. Without a leak (lambda = 0) and
    /// with symmetric links the sum of v stays 0 and the estimates are exact; the leak
    /// of the default trades that for forgetting what drops leave in v.
    #[test]
    fn estimates_converge_to_the_global_gamma_and_b() {
        let m = model(38);
        let n = 38;
        let pos: Vec<V2> = (0..n).map(|i| V2::new(150.0 * i as f64, 0.0)).collect();
        let goals: Vec<V2> = (0..n).map(|i| pos[i] + V2::new(0.0, 10.0 * (i % 7) as f64)).collect();
        let mut laws: Vec<Consensus> = (0..n).map(|_| law(&m)).collect();
        let mut sent: Vec<Option<Msg>> = vec![None; n];
        let vehicle = |p: V2| Vehicle { pos: p, vel: V2::zeros(), alive: true };
        for tick in 0..8000u64 {
            let mut next = sent.clone();
            for i in 0..n {
                let seen: Vec<Seen> = (0..n)
                    .filter(|&j| (pos[j] - pos[i]).norm() < 200.0)
                    .map(|j| Seen { id: j, vehicle: vehicle(pos[j]), msg: if j == i { None } else { sent[j] } })
                    .collect();
                let input =
                    UgvInput { tick, id: i, me: vehicle(pos[i]), goal: goals[i], goals: &goals, seen: &seen, globals: None };
                laws[i].velocity(&input);
                let w = laws[i].message();
                let mut msg = [0.0; 8];
                msg[..LAW_WORDS].copy_from_slice(&w);
                next[i] = Some(msg);
            }
            sent = next;
        }
        let alive = vec![true; n];
        let t = cordon_core::navigation::ugv_terms(&pos, &goals, &alive, &m.ugv_nav);
        assert!(t.log_beta < -1e-3, "pairs inside eps: {}", t.log_beta);
        for l in &laws {
            let e = l.est.unwrap();
            let (g, b) = (l.n * e.z[0], l.n * e.z[1]);
            assert!((g - t.gamma).abs() < 1e-4 * t.gamma, "gamma^ {g} vs {}", t.gamma);
            assert!((b - t.log_beta).abs() < 1e-4 * t.log_beta.abs(), "B^ {b} vs {}", t.log_beta);
            let want = phi(t.gamma, t.log_beta, 4.0);
            assert!((l.phi_estimate().unwrap() - want).abs() < 1e-3 * want);
        }
    }
}
