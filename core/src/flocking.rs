//! UAV formation and flocking controller (paper section III-D, DESIGN 2.3):
//!
//! ```text
//! gamma_a = sum_{(i,j) in E} |y^_i - y^_j - c^_ij|^2
//! phi_a   = gamma_a exp(-exp(B_a / k_a))
//! w_i     = -K_a L_a grad_i phi_a + 1/2 (l_k - ydot_i) - sum_{j~i} (ydot_i - ydot_j)
//! ```
//!
//! w is an acceleration [m/s^2]; positions metres, velocities m/s.

use crate::geometry::{saturate, V2};
use crate::navigation::{grad_phi, NavParams, NavTerms, Neighbourhood};
use crate::switching::{ColumnSweep, Switching};

/// Formation graph E with desired relative vectors `c_ij = y_i - y_j` (metres);
/// undirected: `c_ji = -c_ij`.
#[derive(Debug, Clone, PartialEq)]
pub struct Formation {
    pub edges: Vec<(usize, usize, V2)>,
}

impl Formation {
    /// The paper's line along x: path graph 0~1~...~n-1, UAV i at x offset i * spacing
    /// (west to east), so `c_{i,i+1} = (-spacing, 0)`.
    pub fn line(n: usize, spacing: f64) -> Self {
        let edges = (0..n.saturating_sub(1)).map(|i| (i, i + 1, V2::new(-spacing, 0.0))).collect();
        Formation { edges }
    }

    /// The formation neighbours j of i with c_ij (as seen from i).
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = (usize, V2)> + '_ {
        self.edges.iter().filter_map(move |&(a, b, c)| {
            if a == i {
                Some((b, c))
            } else if b == i {
                Some((a, -c))
            } else {
                None
            }
        })
    }

    /// gamma_a over every edge (scaled), or over i's edges only when `only` is Some(i)
    /// (the local variant).
    pub fn gamma(&self, pos: &[V2], length_unit: f64, only: Option<usize>) -> f64 {
        self.edges
            .iter()
            .filter(|(a, b, _)| only.is_none_or(|i| *a == i || *b == i))
            .map(|&(a, b, c)| ((pos[a] - pos[b] - c) / length_unit).norm_squared())
            .sum()
    }

    /// grad_i gamma_a = 2 sum_{j~i} (y^_i - y^_j - c^_ij), scaled.
    pub fn grad_gamma(&self, i: usize, pos: &[V2], length_unit: f64) -> V2 {
        self.neighbours(i).map(|(j, c)| (pos[i] - pos[j] - c) / length_unit * 2.0).fold(V2::zeros(), |a, b| a + b)
    }
}

/// UAV controller parameters (DESIGN 2.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlockParams {
    pub nav: NavParams,
    /// V, cruise speed [m/s].
    pub cruise_speed: f64,
    /// kappa, lateral gain [1/s].
    pub lateral_gain: f64,
    /// tau, lateral lookahead [s] (0: the paper's l_k; see [`guidance`]).
    pub lateral_lookahead: f64,
    /// Steer for the next column once the footprints have left this one (false: at the
    /// switch, the paper's; see [`lateral_centre`]).
    pub early_lateral: bool,
    /// How far from its shape and its centreline [m] the formation may be and still
    /// enter the first column at full speed (see [`entry_share`]); infinite: always at
    /// full speed, the paper's.
    pub entry_tolerance: f64,
    /// D [m]: how far before the first column's entry edge [`entry_share`] starts to act.
    pub entry_run_up: f64,
    /// How long [s] a UAV that does not see every other UAV waits in the run-up for them
    /// before it goes on without them ([`entry_share`]'s `all_seen`).
    pub entry_wait: f64,
    /// |w| limit [m/s^2]; infinite when unset.
    pub max_accel: f64,
}

/// l_k, the same for every UAV:
///
/// ```text
/// l_k(y, ydot) = ( sat_V(kappa (c_k - mean_x(y) - tau mean_x(ydot))), s_k V )
/// ```
///
/// `mean_x`, `mean_vx`: the UAVs' mean x [m] and mean x velocity [m/s]; kappa [1/s],
/// tau [s], V [m/s]; `centre_x` is c_k [m] ([`lateral_centre`]). With tau = 0 this is
/// the paper's l_k (section III-E, unnumbered; DESIGN 2.3).
///
/// Deviation (docs/laws.md "UAV guidance: the entry-edge correction"): the lateral
/// error is the one predicted tau seconds ahead. With w's velocity-matching gain 1/2
/// (section III-D) the formation's mean x obeys, out of saturation,
/// `xddot = 1/2 kappa (c_k - x) - 1/2 (1 + kappa tau) xdot`: damping ratio
/// `(1 + kappa tau) / (2 sqrt(2 kappa))`, 0.35 for the paper's tau = 0 at kappa = 1 /s,
/// 0.88 for tau = 1.5 s (measured: docs/experiments.md "Sweep coverage").
///
/// `along` in [0, 1] scales the along-track term s_k V ([`entry_share`]; 1 is the
/// paper's).
pub fn guidance(centre_x: f64, direction: f64, mean_x: f64, mean_vx: f64, along: f64, p: &FlockParams) -> V2 {
    let predicted = mean_x + p.lateral_lookahead * mean_vx;
    let lateral = (p.lateral_gain * (centre_x - predicted)).clamp(-p.cruise_speed, p.cruise_speed);
    V2::new(lateral, direction * p.cruise_speed * along)
}

/// l in `Transit(k)` while the formation is not yet staged for leg k: straight for
/// `point` ([`Switching::transit_point`]) at most at V,
///
/// ```text
/// l = sat_V( kappa (point - mean(y) - tau mean(ydot)) )
/// ```
///
/// with the lateral gain kappa [1/s] and lookahead tau [s] of [`guidance`] on both axes;
/// `mean`, `mean_vel`: the UAVs' mean position [m] and velocity [m/s].
///
/// Deviation (docs/laws.md "The sweep plan"): the paper's l_k assumes the formation
/// comes in from the south, below column 1; from anywhere else it must first get to
/// the first column's entry edge.
pub fn transit_guidance(point: V2, mean: V2, mean_vel: V2, p: &FlockParams) -> V2 {
    let predicted = mean + mean_vel * p.lateral_lookahead;
    saturate((point - predicted) * p.lateral_gain, p.cruise_speed)
}

/// How far [m] the leading footprint's front still is from the first column's entry
/// edge while it is in the run-up, d in (0, D): Some(d) while column `k` (1-based) is the
/// first, `entry_tolerance` is finite and d is in (0, D = `entry_run_up`); None otherwise
/// (then l_k is the paper's). Footprints of side `footprint` [m], their centres' y in
/// `ys` [m].
pub fn run_up(
    k: u32,
    col: &ColumnSweep,
    ys: impl IntoIterator<Item = f64>,
    footprint: f64,
    p: &FlockParams,
) -> Option<f64> {
    if k != 1 || !p.entry_tolerance.is_finite() {
        return None;
    }
    let d = ys.into_iter().map(|y| col.before_entry(y, footprint)).fold(f64::INFINITY, f64::min);
    (d > 0.0 && d < p.entry_run_up).then_some(d)
}

/// The share of the along-track speed s_k V that l_k asks for ([`guidance`]'s `along`)
/// in the first column's run-up, d [m] before its entry edge ([`run_up`]):
///
/// ```text
/// along = min(1, max(tol / e, 2 d / D - 1))
/// e     = max( max_{(i,j) in E} |y_i - y_j - c_ij|, |c_1 - mean_x(y)| )
/// ```
///
/// tol is `entry_tolerance` [m], D `entry_run_up` [m], e [m] the formation's worst edge
/// error over the edges in `formation` (the ones this agent sees) or the mean's offset
/// from the centreline `centre_x`, whichever is larger, and infinite while the agent does
/// not see every UAV (`all_seen` false: with a limited `comm.uav_range` the UAVs, which
/// start kilometres apart, meet in the run-up this way); `pos` by UAV number [m].
///
/// Deviation (docs/laws.md "UAV guidance: into formation before the first column"): the
/// paper's l_k flies at s_k V from the go, whatever the formation's state, and the line
/// formation's footprints tile a column with no overlap, so a formation that enters the
/// first column still out of shape (UAVs that start in the wrong order must cross each
/// other first) leaves slivers at its sides nobody covers. Slowing the approach until
/// the formation is in shape and on the centreline gives it the time it needs.
/// Measured: docs/experiments.md "Sweep coverage".
pub fn entry_share(
    d: f64,
    centre_x: f64,
    pos: &[V2],
    mean_x: f64,
    formation: &Formation,
    all_seen: bool,
    p: &FlockParams,
) -> f64 {
    let shape = formation.edges.iter().map(|&(a, b, c)| (pos[a] - pos[b] - c).norm()).fold(0.0, f64::max);
    let e = if all_seen { shape.max((centre_x - mean_x).abs()) } else { f64::INFINITY };
    if e <= p.entry_tolerance {
        1.0
    } else {
        (p.entry_tolerance / e).max(2.0 * d / p.entry_run_up - 1.0).min(1.0)
    }
}

/// The centreline x [m] l_k steers for while column k (1-based) is swept: c_k, or, with
/// `early_lateral`, c_{k+1} as soon as the footprint (side `footprint` [m]) of every UAV
/// in `ys` (their y [m]) lies wholly past column k's exit edge y_edge_k (DESIGN 2.4).
///
/// Deviation (docs/laws.md "UAV guidance: the entry-edge correction"): in the paper,
/// l_k takes c_{k+1} together with s_{k+1} when C_k > 0 (section III-E), so the move of
/// one column width has only the along-track turn to settle in before the footprints
/// are back at the entry edge; the formation enters off its centreline and, as the
/// footprints tile the column with no overlap, the offset is a sliver nobody covers.
/// Starting the move when the footprints leave column k gives it
/// `(turn_margin - footprint / 2) / V` more. C_k, the phase and s_k are unchanged.
/// Measured: docs/experiments.md "Sweep coverage".
pub fn lateral_centre(
    switching: &Switching,
    k: u32,
    ys: impl IntoIterator<Item = f64>,
    footprint: f64,
    p: &FlockParams,
) -> f64 {
    let col = &switching.columns[(k - 1) as usize];
    let next = switching.columns.get(k as usize);
    match next {
        Some(n) if p.early_lateral && ys.into_iter().all(|y| col.direction * (y - col.y_edge) > 0.5 * footprint) => {
            n.centre_x
        }
        _ => col.centre_x,
    }
}

/// UAV i's acceleration w_i (DESIGN 2.3).
///
/// `pos`/`vel`: every UAV (metres, m/s) as this agent sees them; `nb`: its collision
/// neighbour terms (UAV shell); `global`: the coordinator's (gamma_a, B_a) in central
/// mode, None for local (then gamma_i over i's own edges and B_i); `l`: l_k.
/// A breached shell turns into a full `max_accel` (or V per second) escape.
#[allow(clippy::too_many_arguments)]
pub fn uav_accel(
    i: usize,
    pos: &[V2],
    vel: &[V2],
    formation: &Formation,
    nb: &Neighbourhood,
    global: Option<&NavTerms>,
    l: V2,
    p: &FlockParams,
) -> V2 {
    let limit = if p.max_accel.is_finite() { p.max_accel } else { p.cruise_speed };
    if nb.breaches > 0 {
        let n = nb.escape.norm();
        return if n > 0.0 { nb.escape * (limit / n) } else { V2::zeros() };
    }
    let lu = p.nav.length_unit;
    let (gamma, log_beta) = match global {
        Some(g) => (g.gamma, g.log_beta),
        None => (formation.gamma(pos, lu, Some(i)), nb.log_beta),
    };
    let grad = grad_phi(gamma, log_beta, formation.grad_gamma(i, pos, lu), nb.grad_log_beta, p.nav.k);
    let damping = formation.neighbours(i).map(|(j, _)| vel[i] - vel[j]).fold(V2::zeros(), |a, b| a + b);
    let w = -grad * (p.nav.gain * lu) + (l - vel[i]) * 0.5 - damping;
    saturate(w, p.max_accel)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Shell;
    use crate::coverage::Coverage;
    use crate::navigation::{global_log_beta, neighbour_terms, phi};
    use crate::partition::{Layout, Partition};
    use crate::rng::{Rng, Stream};
    use crate::switching::{mean, Phase, SweepPlan};

    fn params() -> FlockParams {
        FlockParams {
            nav: NavParams { length_unit: 25.0, shell: Shell::new(50.0, 20.0, 25.0), k: 4.0, gain: 0.5 },
            cruise_speed: 60.0,
            lateral_gain: 0.5,
            lateral_lookahead: 0.0,
            early_lateral: false,
            entry_tolerance: f64::INFINITY,
            entry_run_up: 250.0,
            entry_wait: 120.0,
            max_accel: f64::INFINITY,
        }
    }

    fn phi_a(pos: &[V2], f: &Formation, p: &FlockParams) -> f64 {
        let alive = vec![true; pos.len()];
        let (b, breaches) = global_log_beta(pos, &alive, &p.nav.shell, p.nav.length_unit);
        assert_eq!(breaches, 0);
        phi(f.gamma(pos, p.nav.length_unit, None), b, p.nav.k)
    }

    #[test]
    fn phi_a_gradient_matches_central_finite_differences() {
        let p = params();
        let f = Formation::line(4, 40.0);
        let mut rng = Rng::new(3, Stream::UavInit, 0);
        let lu = p.nav.length_unit;
        let mut near = 0;
        for _ in 0..40 {
            let mut pos: Vec<V2> = Vec::new();
            while pos.len() < 4 {
                let c = V2::new(rng.range(-60.0, 60.0), rng.range(-40.0, 40.0));
                if pos.iter().all(|q| (q - c).norm() > 23.0) {
                    pos.push(c);
                }
            }
            let alive = vec![true; 4];
            let (b, _) = global_log_beta(&pos, &alive, &p.nav.shell, lu);
            let g = f.gamma(&pos, lu, None);
            for i in 0..4 {
                let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.nav.shell, lu);
                if nb.breaches > 0 {
                    continue;
                }
                if nb.grad_log_beta.norm() > 0.0 {
                    near += 1;
                }
                let an = grad_phi(g, b, f.grad_gamma(i, &pos, lu), nb.grad_log_beta, p.nav.k);
                let h = 1e-5 * lu;
                let mut fd = V2::zeros();
                for c in 0..2 {
                    let mut a = pos.clone();
                    let mut m = pos.clone();
                    a[i][c] += h;
                    m[i][c] -= h;
                    fd[c] = (phi_a(&a, &f, &p) - phi_a(&m, &f, &p)) / 2e-5;
                }
                let rel = (fd - an).norm() / an.norm();
                assert!(rel < 1e-6, "rel {rel} fd {fd:?} an {an:?}");
            }
        }
        assert!(near > 20);
    }

    #[test]
    fn formation_in_shape_and_synchronised_needs_no_correction() {
        let p = params();
        let f = Formation::line(3, 125.0);
        let pos = vec![V2::new(-125.0, 0.0), V2::new(0.0, 0.0), V2::new(125.0, 0.0)];
        let l = guidance(0.0, 1.0, 0.0, 0.0, 1.0, &p);
        let vel = vec![l; 3];
        for i in 0..3 {
            let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.nav.shell, 25.0);
            let w = uav_accel(i, &pos, &vel, &f, &nb, None, l, &p);
            assert!(w.norm() < 1e-12, "{w:?}");
        }
        assert_eq!(f.neighbours(1).count(), 2);
        assert_eq!(f.neighbours(0).next(), Some((1, V2::new(-125.0, 0.0))));
        assert_eq!(f.neighbours(1).next(), Some((0, V2::new(125.0, 0.0))));
    }

    #[test]
    fn the_approach_slows_only_out_of_shape_and_near_the_first_column() {
        let part =
            Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap();
        let sw = Switching::new(&part, SweepPlan::PAPER, 400.0, 1e-3, 125.0, 250.0);
        let p = FlockParams { entry_tolerance: 2.0, entry_run_up: 250.0, ..params() };
        let (col, f, fw) = (&sw.columns[0], Formation::line(3, 125.0), 125.0);
        let c = col.centre_x;
        // In line, on the centreline, 100 m before the entry edge (front 37.5 m before).
        let y = col.y_entry - 100.0;
        let line: Vec<V2> = (0..3).map(|i| V2::new(c + 125.0 * (i as f64 - 1.0), y)).collect();
        let ys = |pos: &[V2]| pos.iter().map(|q| q.y).collect::<Vec<_>>();
        let share = |pos: &[V2], all_seen: bool| {
            let d = run_up(1, col, ys(pos), fw, &p).expect("in the run-up");
            entry_share(d, c, pos, mean(pos.iter().copied()).x, &f, all_seen, &p)
        };
        assert_eq!(run_up(1, col, ys(&line), fw, &p), Some(37.5));
        assert_eq!(share(&line, true), 1.0);
        // UAV 1 20 m out of place: e = 20 m, share max(2 / 20, 2 * 37.5 / 250 - 1) = 0.1.
        let mut off = line.clone();
        off[1].x += 20.0;
        let e = 20.0_f64.max((c - mean(off.iter().copied()).x).abs());
        assert!((share(&off, true) - 2.0 / e).abs() < 1e-12);
        // In line but not seeing every UAV: it waits for them (stops in the run-up's
        // second half; in the first it slows from V, 2 d / D - 1).
        assert_eq!(share(&line, false), 0.0);
        let early: Vec<V2> = line.iter().map(|q| V2::new(q.x, q.y - 150.0)).collect();
        assert!((share(&early, false) - (2.0 * 187.5 / 250.0 - 1.0)).abs() < 1e-12);
        // Far off the centreline: the offset is the error.
        let aside: Vec<V2> = line.iter().map(|q| V2::new(q.x + 100.0, q.y)).collect();
        assert!((share(&aside, true) - 2.0 / 100.0).abs() < 1e-12);
        // Out of the run-up, past the entry edge, in a later column, or with tol = inf: none.
        let shift = |dy: f64| line.iter().map(|q| q.y + dy).collect::<Vec<_>>();
        assert_eq!(run_up(1, col, shift(-300.0), fw, &p), None);
        assert_eq!(run_up(1, col, shift(100.0), fw, &p), None);
        assert_eq!(run_up(2, &sw.columns[1], ys(&line), fw, &p), None);
        assert_eq!(run_up(1, col, ys(&line), fw, &FlockParams { entry_tolerance: f64::INFINITY, ..p }), None);
    }

    #[test]
    fn guidance_saturates_laterally() {
        let p = params();
        assert_eq!(guidance(1000.0, -1.0, 0.0, 0.0, 1.0, &p), V2::new(60.0, -60.0));
        assert_eq!(guidance(10.0, 1.0, 0.0, 0.0, 1.0, &p), V2::new(5.0, 60.0));
    }

    #[test]
    fn the_lookahead_steers_on_the_predicted_lateral_error() {
        let p = FlockParams { lateral_lookahead: 1.5, ..params() };
        // 10 m west of the centreline, closing at 4 m/s: 1.5 s ahead it is 4 m short.
        assert_eq!(guidance(10.0, 1.0, 0.0, 4.0, 1.0, &p), V2::new(2.0, 60.0));
        // On the centreline but drifting east at 2 m/s: steer back west.
        assert_eq!(guidance(0.0, -1.0, 0.0, 2.0, 1.0, &p), V2::new(-1.5, -60.0));
        assert_eq!(guidance(0.0, 1.0, 0.0, -1000.0, 1.0, &p).x, 60.0);
    }

    /// The paper scenario's UAVs (scenarios/paper.toml) flying column 1's second half,
    /// the turn and column 2 (central terms, the world's integrator): column 2's
    /// coverage and the formation's mean lateral error when its footprints reach
    /// column 2's entry edge (y_max).
    fn fly_the_turn(lateral_lookahead: f64, early_lateral: bool) -> (f64, f64) {
        let part =
            Partition::new(Layout::Columns { columns: 4, width: 375.0, height: 1500.0, spacing: 300.0 }).unwrap();
        let sw = Switching::new(&part, SweepPlan::PAPER, 400.0, 1e-3, 125.0, 250.0);
        let p = FlockParams { lateral_gain: 1.0, lateral_lookahead, early_lateral, ..params() };
        let (fw, dt, lu) = (125.0, 0.05, p.nav.length_unit);
        let f = Formation::line(3, 125.0);
        let c1 = sw.columns[0].centre_x;
        let mut pos: Vec<V2> = (0..3).map(|i| V2::new(c1 + 125.0 * (i as f64 - 1.0), 0.0)).collect();
        let mut vel = vec![V2::new(0.0, 60.0); 3];
        let mut cov = Coverage::new(&part.columns[1..2]);
        let (mut phase, mut entry_error) = (Phase::Sweep(1), None);
        let alive = [true; 3];
        while phase != Phase::Sweep(3) {
            let (Phase::Transit(k) | Phase::Sweep(k)) = phase else { unreachable!() };
            let col = &sw.columns[(k - 1) as usize];
            let (m, mv) = (mean(pos.iter().copied()), mean(vel.iter().copied()));
            if k == 2 && entry_error.is_none() && m.y - 0.5 * fw <= part.columns[1].y_max {
                entry_error = Some((m.x - col.centre_x).abs());
            }
            let (log_beta, breaches) = global_log_beta(&pos, &alive, &p.nav.shell, lu);
            assert_eq!(breaches, 0);
            let global = NavTerms { gamma: f.gamma(&pos, lu, None), log_beta, breaches };
            let centre = lateral_centre(&sw, k, pos.iter().map(|q| q.y), fw, &p);
            let l = guidance(centre, col.direction, m.x, mv.x, 1.0, &p);
            let w: Vec<V2> = (0..3)
                .map(|i| {
                    let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.nav.shell, lu);
                    uav_accel(i, &pos, &vel, &f, &nb, Some(&global), l, &p)
                })
                .collect();
            for i in 0..3 {
                cov.mark(pos[i], fw);
                vel[i] += w[i] * dt;
                pos[i] += vel[i] * dt;
            }
            phase = sw.next(phase, 0.0, true, &pos);
        }
        (cov.fractions()[0], entry_error.unwrap())
    }

    #[test]
    fn the_formation_enters_the_next_column_on_its_centreline() {
        // The paper's l_k (tau = 0, lateral move at the switch) overshoots the 375 m move
        // and leaves a sliver at the entry edge (docs/experiments.md "Sweep coverage").
        let (paper, paper_error) = fly_the_turn(0.0, false);
        assert!(paper < 0.999 && paper_error > 20.0, "paper: coverage {paper}, entry error {paper_error} m");
        let (ours, error) = fly_the_turn(1.5, true);
        assert!(error < 1.0, "mean lateral error {error} m at the entry edge");
        assert!(ours >= 0.9999, "column 2 coverage {ours}");
    }
}
