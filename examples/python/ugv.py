"""The paper's UGV law (DESIGN 2.2, agent/src/laws/paper.rs) as one vehicle of a cordon run.

    python examples/python/ugv.py --run-id NAME --scenario FILE --id 7

u_i = sat_vmax(-K_g L grad_i phi_g), in the scaled frame x^ = x / L, log domain:
    grad_i phi = exp(-exp(B/k)) [ 2 (x^_i - x^_di) - (gamma / k) exp(B/k) grad_i B ]
    grad_i B   = 2 sum_{j: r_ij < eps} grad_i beta_ij / (beta_ij - b0)
(gamma, B) are the coordinator's globals of the tick (comm.nav = "central") or the
agent's own (gamma_i, B_i) ("local"). numpy does the array work; exp and log of the
near pairs go through `math` (the C library's, as Rust's f64::exp / ln), and every sum
runs in id order as in core/src/navigation.rs, so the bits equal the Rust agent's.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from cordon_agent import run_ugv, scenario  # noqa: E402


def exp(v):
    """math.exp, with Rust's inf where it overflows (never an exception)."""
    try:
        return math.exp(v)
    except OverflowError:
        return math.inf


def inv(v):
    """1 / v, with Rust's inf for v = 0."""
    return 1.0 / v if v != 0.0 else math.inf


def make(S):
    """The law for scenario S, and whether it needs the coordinator's globals."""
    L, K, GAIN, VMAX = S.length_unit, S.k, S.gain, S.max_speed
    EPS2, R2, B0 = scenario.shell(S)
    CENTRAL = S.nav == "central"

    def law(x):
        d = (x.pos - x.ugv_pos) / L  # (n, 2) scaled offsets to every UGV
        s = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        near = np.flatnonzero(s < EPS2)  # ascending id: the order of the Rust sums
        log_beta, grad_b, escape, breaches = 0.0, np.zeros(2), np.zeros(2), 0
        for j in near:
            if j == x.id:
                continue
            sj = float(s[j])
            g = inv(sj * sj) - inv((EPS2 - sj) * (EPS2 - sj))
            beta = 1.0 / (1.0 + exp(g))
            num = beta - B0
            if sj <= R2 or num <= 0.0:  # the shell is breached: flee, never feed on it
                breaches += 1
                norm = math.sqrt(s[j])
                escape = escape + (d[j] / norm if norm > 0.0 else np.array([-1.0 if x.id < j else 1.0, 0.0]))
                continue
            w = beta * (1.0 / (1.0 + exp(-g)))
            a = EPS2 - sj
            dbeta = 0.0 if w == 0.0 else w * (2.0 / (sj * sj * sj) + 2.0 / (a * a * a))
            log_beta += 2.0 * math.log(num / (1.0 - B0))
            grad_b = grad_b + d[j] * (4.0 * (dbeta / num))
        if breaches:
            n = math.sqrt(escape[0] * escape[0] + escape[1] * escape[1])
            return tuple(escape * (VMAX / n)) if n > 0.0 else (0.0, 0.0)
        err = (x.pos - x.goal) / L
        if CENTRAL:
            gamma, log_beta = x.globals.gamma, x.globals.log_beta
        else:
            gamma = err[0] * err[0] + err[1] * err[1]
        e = exp(log_beta / K)
        grad = (err * 2.0 - grad_b * (gamma / K * e)) * exp(-e)
        u = -grad * (GAIN * L)
        n = math.sqrt(u[0] * u[0] + u[1] * u[1])
        return tuple(u * (VMAX / n)) if n > VMAX and n > 0.0 else tuple(u)

    return law, CENTRAL


if __name__ == "__main__":
    run_ugv(make)
