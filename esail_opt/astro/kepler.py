"""Two-body (Kepler) helpers: orbital elements to state, and analytic propagation (numpy).

Used for ephemerides, initial guesses and to check the propagator's coast arcs. Any consistent units
(``mu`` in length^3/time^2).
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt import backend as bk


def solve_kepler(mean_anomaly: float, e: float) -> float:
    """Eccentric anomaly E of M = E - e sin E (elliptic, e < 1), by Newton's method."""
    m = math.remainder(mean_anomaly, 2.0 * math.pi)
    big_e = m if e < 0.8 else math.pi * (1.0 if m >= 0 else -1.0)
    for _ in range(50):
        step = (big_e - e * math.sin(big_e) - m) / (1.0 - e * math.cos(big_e))
        big_e -= step
        if abs(step) < 1e-15:
            break
    return big_e


def eccentric_anomaly(mean_anomaly, e):
    """E of Kepler's equation M = E - e sin E; CasADi symbols get a fixed 12 Newton steps
    (machine precision for e < 0.5), numbers are iterated to convergence."""
    if bk.is_symbolic(mean_anomaly, e):
        big_e = mean_anomaly + e * bk.sin(mean_anomaly)
        for _ in range(12):
            big_e = big_e - (big_e - e * bk.sin(big_e) - mean_anomaly) / (1.0 - e * bk.cos(big_e))
        return big_e
    return solve_kepler(float(mean_anomaly), float(e))


def elements_to_state(a, e, inc, raan, argp, mean_anomaly, mu):
    """Position and velocity (3-vectors) from classical elements (angles in rad).

    Written once for numbers and CasADi symbols (any argument may be symbolic, for example a mean
    anomaly that depends on a free departure date).
    """
    big_e = eccentric_anomaly(mean_anomaly, e)
    cos_e, sin_e = bk.cos(big_e), bk.sin(big_e)
    b = a * bk.sqrt(1.0 - e * e)
    x_p, y_p = a * (cos_e - e), b * sin_e
    rate = bk.sqrt(mu / a**3) / (1.0 - e * cos_e)
    vx_p, vy_p = -a * sin_e * rate, b * cos_e * rate
    co, so = bk.cos(raan), bk.sin(raan)
    cw, sw = bk.cos(argp), bk.sin(argp)
    ci, si = bk.cos(inc), bk.sin(inc)
    p_hat = bk.vector(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si)
    q_hat = bk.vector(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si)
    return bk.add(bk.scale(x_p, p_hat), bk.scale(y_p, q_hat)), bk.add(bk.scale(vx_p, p_hat), bk.scale(vy_p, q_hat))


def _stumpff(z: float) -> tuple[float, float]:
    if z > 1e-8:
        s = math.sqrt(z)
        return (1.0 - math.cos(s)) / z, (s - math.sin(s)) / s**3
    if z < -1e-8:
        s = math.sqrt(-z)
        return (math.cosh(s) - 1.0) / (-z), (math.sinh(s) - s) / s**3
    return 0.5 - z / 24.0, 1.0 / 6.0 - z / 120.0


def propagate(r0, v0, dt: float, mu: float):
    """Analytic two-body propagation over ``dt`` by universal variables (any conic)."""
    r0 = np.asarray(r0, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    r0n = float(np.linalg.norm(r0))
    vr0 = float(np.dot(r0, v0)) / r0n
    alpha = 2.0 / r0n - float(np.dot(v0, v0)) / mu
    sqmu = math.sqrt(mu)
    chi = sqmu * abs(alpha) * dt if alpha > 0 else sqmu * dt / r0n
    for _ in range(100):
        z = alpha * chi * chi
        c, s = _stumpff(z)
        f = r0n * vr0 / sqmu * chi * chi * c + (1.0 - alpha * r0n) * chi**3 * s + r0n * chi - sqmu * dt
        df = r0n * vr0 / sqmu * chi * (1.0 - z * s) + (1.0 - alpha * r0n) * chi * chi * c + r0n
        step = f / df
        chi -= step
        if abs(step) < 1e-13 * max(1.0, abs(chi)):
            break
    z = alpha * chi * chi
    c, s = _stumpff(z)
    f_lag = 1.0 - chi * chi / r0n * c
    g_lag = dt - chi**3 / sqmu * s
    r = f_lag * r0 + g_lag * v0
    rn = float(np.linalg.norm(r))
    fdot = sqmu / (rn * r0n) * (alpha * chi**3 * s - chi)
    gdot = 1.0 - chi * chi / rn * c
    return r, fdot * r0 + gdot * v0
