"""Two-body (Kepler) helpers: orbital elements to state, and analytic propagation (numpy).

Used for ephemerides, initial guesses and to check the propagator's coast arcs. Any consistent units
(``mu`` in length^3/time^2).
"""

from __future__ import annotations

import math

import numpy as np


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


def elements_to_state(a, e, inc, raan, argp, mean_anomaly, mu):
    """Position and velocity from classical elements (angles in rad), in the elements' frame."""
    big_e = solve_kepler(mean_anomaly, e)
    cos_e, sin_e = math.cos(big_e), math.sin(big_e)
    b = a * math.sqrt(1.0 - e * e)
    x_p, y_p = a * (cos_e - e), b * sin_e
    rate = math.sqrt(mu / a**3) / (1.0 - e * cos_e)
    vx_p, vy_p = -a * sin_e * rate, b * cos_e * rate
    co, so = math.cos(raan), math.sin(raan)
    cw, sw = math.cos(argp), math.sin(argp)
    ci, si = math.cos(inc), math.sin(inc)
    p_hat = np.array([co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si])
    q_hat = np.array([-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si])
    return x_p * p_hat + y_p * q_hat, vx_p * p_hat + vy_p * q_hat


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
