"""The paper's `proposed` case (Section 4, t_s = 15) in scipy, for the comparison the
performance issue names: `solve_ivp` (RK45, Dormand-Prince) with a Python right-hand side.

    pip install numpy scipy
    python3 crates/ppctl-sim/benches/scipy_proposed.py

Same equations as `benches/handwritten.rs` and the library ((3.1)-(3.7), (2.17)-(2.19),
(4.1)-(4.5)), the same samples (every 0.01 s over 0-30 s, from the dense output). Prints, for
rtol 1e-8 with atol 1e-10 (ppctl's bench) and 1e-6 (scipy's default), the wall time (best of
three), the right-hand-side evaluations and the final state, which `cargo bench -p ppctl-sim
--bench paper` runs on the same settings. Not run by CI.
"""

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

TS = 15.0
CENTRES = np.arange(11) - 5.0
P1, Q1 = 47.0 / 51.0, 55.0 / 51.0


def bound(t, a0, a_inf):
    """h = a_inf + (a0 - a_inf)(1 - t/ts)^2 before ts, a_inf after; with its rate."""
    if t >= TS:
        return a_inf, 0.0
    r = 1.0 - t / TS
    return a_inf + (a0 - a_inf) * r * r, -2.0 * (a0 - a_inf) * r / TS


def sig(x, a):
    return math.copysign(abs(x) ** a, x) if x != 0.0 else 0.0


def virtual_control(t, x1):
    """s1 of (2.11) and xi2_bar of (3.1)."""
    lo, lo_rate = bound(t, 3.6, -0.05)
    up, up_rate = bound(t, 6.4, 0.05)
    e = x1 - math.sin(t)
    nu = (e - lo) / (up - lo)
    s1 = math.log(nu / (1.0 - nu))
    c = -lo_rate - nu * (up_rate - lo_rate)
    return s1, -5.0 * s1 - c + math.cos(t)


def rhs(t, y):
    x1, x2, zeta, w = y[0], y[1], y[2], y[3]
    theta = y[4:]
    s1, alpha = virtual_control(t, x1)
    zeta_rate = -20.0 * (zeta - alpha)
    ex = -((x1 - CENTRES) ** 2 + (x2 - CENTRES) ** 2) / 2.0
    phi = np.exp(ex - ex.max())
    phi /= phi.sum()
    sigma = w - x2
    fhat = -5.0 * sig(sigma, P1) - 5.0 * sig(sigma, Q1) - 0.5 * sigma + theta @ phi
    s2 = x2 - zeta + sigma
    mu = (-5.0 * s2 - fhat + zeta_rate - s1) / 5.0
    u = 5.0 * (mu - 6.0) if mu >= 6.0 else 5.0 * (mu + 6.0) if mu <= -6.0 else 0.0
    d = 3.0 * math.sin(2.0 * math.pi * t)
    dy = np.empty(15)
    dy[0] = x2
    dy[1] = -2.0 * x2 - 10.0 * math.sin(x1) + u + d
    dy[2] = zeta_rate
    dy[3] = fhat + 5.0 * mu
    dy[4:] = -sigma * phi - 0.5 * theta
    return dy


def main():
    y0 = np.zeros(15)
    y0[0], y0[1] = 5.0, 0.2
    y0[2] = virtual_control(0.0, 5.0)[1]
    samples = np.linspace(0.0, 30.0, 3001)
    for atol in (1e-10, 1e-6):
        best = math.inf
        for _ in range(3):
            start = time.perf_counter()
            sol = solve_ivp(rhs, (0.0, 30.0), y0, method="RK45", rtol=1e-8, atol=atol,
                            t_eval=samples)
            best = min(best, time.perf_counter() - start)
        assert sol.success, sol.message
        print(f"rtol 1e-8, atol {atol:g}: {best:.2f} s, {sol.nfev} rhs evaluations, "
              f"x1(30) = {sol.y[0, -1]:.9f}, x2(30) = {sol.y[1, -1]:.9f}")


if __name__ == "__main__":
    main()
