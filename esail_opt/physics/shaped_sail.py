"""Thrust and torque of an axisymmetric E-sail of given shape (Bassetto, Mengali & Quarta 2019).

Eqs. (2)-(3) with the shape coefficients P and M of Eqs. (5)-(6); the flat sail (P = 1, M = 0) is
Eq. (7). ``force_scale`` is N L sigma u, the thrust of a Sun-facing flat sail (N); divide it by the
spacecraft mass to get accelerations. Vectors are 3-vectors in any one frame (see
:mod:`esail_opt.backend` for the array layout); ``r_hat`` is the Sun-spacecraft unit vector and
``k_hat`` the unit spin axis (sail normal).
"""

from __future__ import annotations

from esail_opt import backend as bk


def _check_shape(p_coefficient, m_coefficient=0.0) -> None:
    bk.check_range("p_coefficient", p_coefficient, 0.0, 1.0)
    bk.check_range("m_coefficient", m_coefficient, 0.0, 1.0)


def shaped_sail_thrust(force_scale, p_coefficient, r_hat, k_hat):
    """F = 1/2 N L sigma u [(2 - P) r_hat + (3P - 2)(r_hat . k_hat) k_hat], Bassetto et al. Eq. (2)."""
    _check_shape(p_coefficient)
    rk = bk.dot(r_hat, k_hat)
    return bk.add(
        bk.scale(0.5 * force_scale * (2.0 - p_coefficient), r_hat),
        bk.scale(0.5 * force_scale * (3.0 * p_coefficient - 2.0) * rk, k_hat),
    )


def shaped_sail_torque(force_scale, length_m, m_coefficient, r_hat, k_hat):
    """T = 1/2 M N L^2 sigma u (k_hat x r_hat), Bassetto et al. Eq. (3) (N m)."""
    _check_shape(1.0, m_coefficient)
    bk.check_range("length_m", length_m, 0.0, None, low_inclusive=False, unit="m")
    return bk.scale(0.5 * m_coefficient * force_scale * length_m, bk.cross(k_hat, r_hat))


def flat_sail_thrust(force_scale, r_hat, k_hat):
    """F = 1/2 N L sigma u [r_hat + (r_hat . k_hat) k_hat], Bassetto et al. Eq. (7)."""
    return shaped_sail_thrust(force_scale, 1.0, r_hat, k_hat)


def flat_sail_thrust_magnitude(force_scale, cos_pitch):
    """The thrust magnitude, ``|F|`` = 1/2 N L sigma u sqrt(1 + 3 (r_hat . k_hat)^2), Bassetto et al. Eq. (8)."""
    return 0.5 * force_scale * bk.sqrt(1.0 + 3.0 * cos_pitch**2)
