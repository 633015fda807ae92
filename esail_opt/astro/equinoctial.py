"""Modified equinoctial elements (MEE) of Walker, Ireland & Owens (1985): dynamics and conversions.

x = (p, f, g, h, k, L): semi-latus rectum p, eccentricity vector components f, g, inclination
vector components h = tan(i/2) cos(Omega), k = tan(i/2) sin(Omega), true longitude L. The elements
vary slowly under low thrust (only L advances), so collocation on them is far more accurate than
on Cartesian coordinates for the same mesh; they are singular only for retrograde equatorial
orbits (i = 180 deg). Units: mu = 1 (canonical). Functions accept CasADi symbols or numpy arrays
(first axis: components), except :func:`cartesian_to_mee`, which is numeric.
"""

from __future__ import annotations

import numpy as np

from esail_opt import backend as bk

# The box the NLP keeps modified equinoctial states in (bound orbits of moderate eccentricity and
# inclination): |f|, |g| = e |cos|, e |sin| (omega + Omega) and |h|, |k| = tan(i/2) |cos|, |sin| Omega.
MEE_ECCENTRICITY_LIMIT = 0.99
MEE_NODE_LIMIT = 3.0  # tan(i/2) up to 3 along each axis: i up to 143 deg at any node, more at some


def mee_of_elements(e: float, i_rad: float, raan_rad: float, argp_rad: float) -> tuple[float, float, float, float]:
    """(f, g, h, k) of an orbit's eccentricity, inclination, node and argument of perihelion."""
    lon_peri = raan_rad + argp_rad
    t = float(np.tan(i_rad / 2.0))
    return e * np.cos(lon_peri), e * np.sin(lon_peri), t * np.cos(raan_rad), t * np.sin(raan_rad)


def outside_mee_box(e: float, i_rad: float, raan_rad: float, argp_rad: float) -> bool:
    """Whether an orbit lies outside the box of :data:`MEE_ECCENTRICITY_LIMIT` and :data:`MEE_NODE_LIMIT`."""
    f, g, h, k = mee_of_elements(e, i_rad, raan_rad, argp_rad)
    return max(abs(f), abs(g)) > MEE_ECCENTRICITY_LIMIT or max(abs(h), abs(k)) > MEE_NODE_LIMIT


def _stack(*items):
    if bk.is_symbolic(*items):
        import casadi as ca

        return ca.vertcat(*items)
    return np.stack(np.broadcast_arrays(*[np.asarray(i, dtype=float) for i in items]))


def mee_rhs(x, accel_rtn):
    """Gauss variational equations in MEE with an (R, T, N) acceleration (mu = 1), after Betts (2010)."""
    p, f, g, h, k, big_l = (x[i] for i in range(6))
    a_r, a_t, a_n = accel_rtn[0], accel_rtn[1], accel_rtn[2]
    cl, sl = bk.cos(big_l), bk.sin(big_l)
    w = 1.0 + f * cl + g * sl
    s2 = 1.0 + h * h + k * k
    q = bk.sqrt(p)
    hk = h * sl - k * cl
    return _stack(
        2.0 * p / w * q * a_t,
        q * (a_r * sl + ((w + 1.0) * cl + f) * a_t / w - hk * g * a_n / w),
        q * (-a_r * cl + ((w + 1.0) * sl + g) * a_t / w + hk * f * a_n / w),
        q * s2 * a_n * cl / (2.0 * w),
        q * s2 * a_n * sl / (2.0 * w),
        w * w / (p * q) + q * hk * a_n / w,
    )


def mee_to_cartesian(x):
    """Position and velocity (6-state, mu = 1) of MEE."""
    p, f, g, h, k, big_l = (x[i] for i in range(6))
    cl, sl = bk.cos(big_l), bk.sin(big_l)
    alpha2 = h * h - k * k
    s2 = 1.0 + h * h + k * k
    w = 1.0 + f * cl + g * sl
    r = p / w
    sq = 1.0 / bk.sqrt(p)
    return _stack(
        r / s2 * (cl + alpha2 * cl + 2.0 * h * k * sl),
        r / s2 * (sl - alpha2 * sl + 2.0 * h * k * cl),
        2.0 * r / s2 * (h * sl - k * cl),
        -sq / s2 * (sl + alpha2 * sl - 2.0 * h * k * cl + g - 2.0 * f * h * k + alpha2 * g),
        -sq / s2 * (-cl + alpha2 * cl + 2.0 * h * k * sl - f + 2.0 * g * h * k + alpha2 * f),
        2.0 * sq / s2 * (h * cl + k * sl + f * h + g * k),
    )


def mee_sun_distance(x):
    """r = p / (1 + f cos L + g sin L)."""
    return x[0] / (1.0 + x[1] * bk.cos(x[5]) + x[2] * bk.sin(x[5]))


def cartesian_to_mee(state: np.ndarray, unwrap_from: float | None = None) -> np.ndarray:
    """MEE of one Cartesian 6-state (mu = 1); ``unwrap_from`` picks the L nearest that value."""
    r = np.asarray(state[:3], dtype=float)
    v = np.asarray(state[3:6], dtype=float)
    hv = np.cross(r, v)
    hn = np.linalg.norm(hv)
    hh = hv / hn
    p = hn * hn
    k = hh[0] / (1.0 + hh[2])
    h = -hh[1] / (1.0 + hh[2])
    s2 = 1.0 + h * h + k * k
    f_hat = np.array([1.0 + h * h - k * k, 2.0 * h * k, -2.0 * k]) / s2
    g_hat = np.array([2.0 * h * k, 1.0 - h * h + k * k, 2.0 * h]) / s2
    e_vec = np.cross(v, hv) - r / np.linalg.norm(r)
    big_l = float(np.arctan2(np.dot(r, g_hat), np.dot(r, f_hat)))
    if unwrap_from is not None:
        big_l += 2.0 * np.pi * round((unwrap_from - big_l) / (2.0 * np.pi))
    return np.array([p, float(np.dot(e_vec, f_hat)), float(np.dot(e_vec, g_hat)), h, k, big_l])


def cartesian_path_to_mee(states: np.ndarray) -> np.ndarray:
    """MEE of a sequence of Cartesian states (6, n) with L unwrapped continuously."""
    out = np.empty_like(np.asarray(states, dtype=float))
    prev = None
    for i in range(out.shape[1]):
        out[:, i] = cartesian_to_mee(states[:, i], prev)
        prev = out[5, i]
    return out
