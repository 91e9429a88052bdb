//! The pair collision function beta_ij of paper eq. (2b), in the numerically safe form
//! of DESIGN 2.1.
//!
//! Every quantity here is in the *scaled* frame: `s = |x^_i - x^_j|^2` with
//! `x^ = x / L`, `eps2 = (eps / L)^2`, `r2 = (R / L)^2`.

/// The "shell" of one vehicle group: sensing zone eps and protected radius R (scaled,
/// squared) and the constant `b0 = beta_ij(R^2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shell {
    /// eps^2, scaled.
    pub eps2: f64,
    /// R^2, scaled.
    pub r2: f64,
    /// b0 = beta(R^2) (paper eq. 2b).
    pub b0: f64,
}

/// What one neighbour pair contributes to `B = ln beta` and its gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PairTerm {
    /// r >= eps: contributes exactly 0 to B (normalised beta~ = 1).
    Far,
    /// R < r < eps: `ln beta~_ij` and `d ln(beta_ij - b0) / ds`.
    Near { ln_beta_tilde: f64, dln_ds: f64 },
    /// r <= R: the protected shell is breached; never a number to feed on.
    Breach,
}

impl Shell {
    /// A shell from the metric sensing zone `eps` and protected radius `r` (metres)
    /// and the group's length unit `l` (metres). Requires `0 < r < eps`.
    pub fn new(eps: f64, r: f64, l: f64) -> Self {
        let eps2 = (eps / l) * (eps / l);
        let r2 = (r / l) * (r / l);
        let mut s = Shell { eps2, r2, b0: 0.0 };
        s.b0 = s.beta(r2);
        s
    }

    /// The exponent `g = 1/s^2 - 1/a^2` with `a = eps^2 - s`; beta = 1 / (1 + e^g).
    fn exponent(&self, s: f64) -> f64 {
        let a = self.eps2 - s;
        1.0 / (s * s) - 1.0 / (a * a)
    }

    /// beta_ij(s) (paper eq. 2b): 1 for s >= eps^2, 0 for s <= 0,
    /// `1 / (1 + exp(1/s^2 - 1/a^2))` between. Never forms h itself.
    pub fn beta(&self, s: f64) -> f64 {
        if s >= self.eps2 {
            1.0
        } else if s <= 0.0 {
            0.0
        } else {
            1.0 / (1.0 + self.exponent(s).exp())
        }
    }

    /// d beta_ij / ds = beta (1 - beta) (2/s^3 + 2/a^3) inside (0, eps^2), else 0.
    pub fn dbeta_ds(&self, s: f64) -> f64 {
        if s >= self.eps2 || s <= 0.0 {
            return 0.0;
        }
        let g = self.exponent(s);
        let beta = 1.0 / (1.0 + g.exp());
        let one_minus = 1.0 / (1.0 + (-g).exp());
        let w = beta * one_minus;
        if w == 0.0 {
            return 0.0;
        }
        let a = self.eps2 - s;
        w * (2.0 / (s * s * s) + 2.0 / (a * a * a))
    }

    /// Normalised beta~ = (beta - b0) / (1 - b0): 0 at r = R, 1 for r >= eps.
    pub fn beta_tilde(&self, s: f64) -> f64 {
        (self.beta(s) - self.b0) / (1.0 - self.b0)
    }

    /// The pair's contribution at scaled squared distance `s` (DESIGN 2.1).
    pub fn pair(&self, s: f64) -> PairTerm {
        if s >= self.eps2 {
            return PairTerm::Far;
        }
        if s <= self.r2 {
            return PairTerm::Breach;
        }
        let beta = self.beta(s);
        let num = beta - self.b0;
        if num <= 0.0 {
            // Only reachable by rounding right at the shell.
            return PairTerm::Breach;
        }
        PairTerm::Near { ln_beta_tilde: (num / (1.0 - self.b0)).ln(), dln_ds: self.dbeta_ds(s) / num }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's closed form of d beta_ij / dr at r = R (section III-C, item 2).
    fn paper_dbeta_dr_at_r(r: f64, e: f64) -> f64 {
        let num = -4.0
            * (r.powi(-4) + (r * r - e * e).powi(-2)).exp()
            * e
            * e
            * (3.0 * r.powi(4) - 3.0 * r * r * e * e + e.powi(4));
        let den = (r.powi(-4).exp() + (r * r - e * e).powi(-2).exp()).powi(2) * r.powi(5) * (r * r - e * e).powi(3);
        num / den
    }

    #[test]
    fn derivative_matches_paper_closed_form_at_protected_radius() {
        for &(r, e) in &[(1.0, 2.0), (0.8, 1.5), (1.2, 1.6), (0.5, 1.0), (1.0, 1.3)] {
            let shell = Shell::new(e, r, 1.0);
            // d beta / dr = d beta / ds * ds/dr = dbeta_ds * 2 r
            let ours = shell.dbeta_ds(r * r) * 2.0 * r;
            let paper = paper_dbeta_dr_at_r(r, e);
            assert!(paper > 0.0);
            assert!(((ours - paper) / paper).abs() < 1e-10, "R={r} eps={e}: {ours} vs {paper}");
        }
    }

    #[test]
    fn beta_equals_h_form_where_h_is_representable() {
        let h = |r: f64| if r <= 0.0 { 0.0 } else { (-1.0 / (r * r)).exp() };
        let shell = Shell::new(2.0, 1.0, 1.0);
        for i in 1..40 {
            let s = 4.0 * i as f64 / 40.0;
            let a = 4.0 - s;
            let paper = 1.0 - h(a) / (h(a) + h(s));
            assert!((shell.beta(s) - paper).abs() < 1e-12, "s={s}");
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let shell = Shell::new(2.0, 1.0, 1.0);
        for i in 1..39 {
            let s = 4.0 * i as f64 / 40.0;
            let hh = 1e-6;
            let fd = (shell.beta(s + hh) - shell.beta(s - hh)) / (2.0 * hh);
            let an = shell.dbeta_ds(s);
            assert!((fd - an).abs() <= 1e-6 * an.abs().max(1e-3), "s={s}: {fd} vs {an}");
        }
    }

    #[test]
    fn normalised_beta_is_zero_at_shell_and_one_outside() {
        let shell = Shell::new(200.0, 100.0, 100.0);
        assert!(shell.beta_tilde(shell.r2).abs() < 1e-15);
        assert_eq!(shell.beta_tilde(shell.eps2), 1.0);
        assert_eq!(shell.pair(4.5), PairTerm::Far);
        assert_eq!(shell.pair(0.5), PairTerm::Breach);
        assert!(matches!(shell.pair(2.0), PairTerm::Near { ln_beta_tilde, .. } if ln_beta_tilde < 0.0));
        // extreme arguments never give NaN
        for s in [1e-300, 1e-10, 3.999999999999, 4.0 - 1e-15] {
            assert!(shell.beta(s).is_finite() && shell.dbeta_ds(s).is_finite(), "s={s}");
        }
    }
}
