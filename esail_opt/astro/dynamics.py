"""Heliocentric two-body equations of motion with a propulsive acceleration.

Inside the transcription everything is in canonical units: length 1 au, gravitational parameter 1,
time unit TU = sqrt(au^3 / mu_sun) (about 58.13 days). SI lives at the boundaries; convert with
:data:`CANONICAL`.

* planar, polar coordinates: x = (r, theta, v_r, v_theta), acceleration given in (R, T);
* 3-D, Cartesian heliocentric ecliptic J2000: x = (x, y, z, v_x, v_y, v_z), acceleration given in
  (R, T, N) and rotated with :func:`rtn_basis`.

All functions accept CasADi symbols or numpy arrays (numpy: the first axis indexes components).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from esail_opt import backend as bk
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2


@dataclass(frozen=True)
class CanonicalUnits:
    """Length, time, speed and acceleration units with mu = 1."""

    length_m: float = AU_M
    mu_m3_s2: float = MU_SUN_M3_S2

    @property
    def time_s(self) -> float:
        return math.sqrt(self.length_m**3 / self.mu_m3_s2)

    @property
    def speed_m_s(self) -> float:
        return self.length_m / self.time_s

    @property
    def acceleration_m_s2(self) -> float:
        return self.mu_m3_s2 / self.length_m**2

    @property
    def time_days(self) -> float:
        return self.time_s / DAY_S


CANONICAL = CanonicalUnits()


def polar_rhs(state, accel_rt):
    """d/dt (r, theta, v_r, v_theta) under gravity (mu = 1) and an (R, T) acceleration."""
    r, _theta, v_r, v_t = (state[i] for i in range(4))
    a_r, a_t = accel_rt[0], accel_rt[1]
    derivs = (v_r, v_t / r, v_t * v_t / r - 1.0 / (r * r) + a_r, -v_r * v_t / r + a_t)
    if bk.is_symbolic(state, accel_rt):
        import casadi as ca

        return ca.vertcat(*derivs)
    import numpy as np

    return np.stack(np.broadcast_arrays(*derivs))


def rtn_basis(position, velocity):
    """Unit vectors R (radial), T (transverse), N (orbit normal) of the local frame."""
    r_hat = bk.scale(1.0 / bk.norm(position), position)
    h = bk.cross(position, velocity)
    n_hat = bk.scale(1.0 / bk.norm(h), h)
    t_hat = bk.cross(n_hat, r_hat)
    return r_hat, t_hat, n_hat


def cartesian_rhs(state, accel_rtn):
    """d/dt (position, velocity) under gravity (mu = 1) and an (R, T, N) acceleration."""
    if bk.is_symbolic(state, accel_rtn):
        import casadi as ca

        pos, vel = state[0:3], state[3:6]
        r_hat, t_hat, n_hat = rtn_basis(pos, vel)
        r3 = ca.dot(pos, pos) ** 1.5
        acc = -pos / r3 + accel_rtn[0] * r_hat + accel_rtn[1] * t_hat + accel_rtn[2] * n_hat
        return ca.vertcat(vel, acc)
    import numpy as np

    state = np.asarray(state, dtype=float)
    accel_rtn = np.asarray(accel_rtn, dtype=float)
    pos, vel = state[0:3], state[3:6]
    r_hat, t_hat, n_hat = rtn_basis(pos, vel)
    r3 = np.sum(pos * pos, axis=0) ** 1.5
    acc = -pos / r3 + accel_rtn[0] * r_hat + accel_rtn[1] * t_hat + accel_rtn[2] * n_hat
    return np.concatenate([vel, acc], axis=0)


def rk4_step(rhs, y, h, rhs_mid=None, rhs_end=None):
    """One classical Runge-Kutta step of dy/dt = rhs(y) over h (symbols or numbers).

    ``rhs_mid`` and ``rhs_end`` evaluate the stages at the step's middle and end when the
    right-hand side holds other inputs there (controls interpolated along the step); by default
    every stage uses ``rhs``.
    """
    mid = rhs_mid or rhs
    k1 = rhs(y)
    k2 = mid(y + h / 2 * k1)
    k3 = mid(y + h / 2 * k2)
    k4 = (rhs_end or rhs)(y + h * k3)
    return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def polar_to_cartesian(state):
    """Planar polar state (r, theta, v_r, v_theta) to a Cartesian 6-state in the ecliptic plane (numpy)."""
    import numpy as np

    r, th, vr, vt = (np.asarray(state[i], dtype=float) for i in range(4))
    c, s = np.cos(th), np.sin(th)
    zero = np.zeros_like(r)
    return np.stack([r * c, r * s, zero, vr * c - vt * s, vr * s + vt * c, zero])
