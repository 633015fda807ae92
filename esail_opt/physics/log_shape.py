"""Logarithmic tether shape of Bassetto, Mengali & Quarta (2019): shape, coefficients, spin-rate window.

The log shape of Eqs. (10)-(11), its shape coefficients P and M (Eqs. 1, 5, 6), and the spin-rate
window of Eqs. (9) and (12), in which x_t is the tip distance from the spin axis found from the arc
length L of Eq. (1) (not L itself). The realistic shape of Toivanen & Janhunen (2017) is in
:mod:`esail_opt.physics.tether_shape`. SI units (m, kg, s, rad); numeric only (numpy/scipy).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq

from esail_opt.backend import check_range
from esail_opt.errors import PhysicalRangeError

__all__ = [
    "log_shape_reference_length",
    "log_shape",
    "shape_coefficients",
    "tip_distance_for_length",
    "spin_rate_window",
]


def _check_log_inputs(sigma, wind_speed, linear_density, spin_rate=None) -> None:
    check_range("sigma", sigma, 0.0, unit="kg/m/s")
    check_range("wind_speed", wind_speed, 0.0, low_inclusive=False, unit="m/s")
    check_range("linear_density", linear_density, 0.0, low_inclusive=False, unit="kg/m")
    if spin_rate is not None:
        check_range("spin_rate", spin_rate, 0.0, low_inclusive=False, unit="rad/s")


def log_shape_reference_length(sigma: float, wind_speed: float, linear_density: float, spin_rate: float) -> float:
    """Reference length ``b = 2 sigma u / (rho omega^2)`` of the log shape, m (Eq. 11)."""
    _check_log_inputs(sigma, wind_speed, linear_density, spin_rate)
    return 2.0 * sigma * wind_speed / (linear_density * spin_rate**2)


def log_shape(x_t: float, b: float, x):
    """Logarithmic tether shape of Eq. (10) and its slope (Eq. 13).

    Parameters
    ----------
    x_t
        Tip distance from the spin axis, m (> 0).
    b
        Reference length of Eq. (11), m (>= 0).
    x
        Distance(s) from the spin axis, m, in ``[0, x_t]``.

    Returns
    -------
    f, f_prime
        ``f = b ln(1 + x/x_t)`` (m) and ``f' = b / (x_t + x)``.
    """
    check_range("x_t", x_t, 0.0, low_inclusive=False, unit="m")
    check_range("b", b, 0.0, unit="m")
    check_range("x", x, 0.0, x_t, unit="m")
    x = np.asarray(x, dtype=float)
    return b * np.log1p(x / x_t), b / (x_t + x)


def _log_arc_length(x_t: float, b: float) -> float:
    """Eq. (1) for the log shape in closed form: int_{x_t}^{2 x_t} sqrt(1 + b^2/y^2) dy."""

    def prim(y):
        return math.hypot(y, b) - b * math.asinh(b / y)

    return prim(2.0 * x_t) - prim(x_t)


def shape_coefficients(x_t: float, b: float) -> tuple[float, float, float]:
    """Length L and shape coefficients P, M of the log shape, Eqs. (1), (5), (6), by quadrature.

    Returns
    -------
    (L, P, M)
        Tether length (m) and the dimensionless coefficients of Eqs. (5)-(6). For ``b << x_t``,
        ``L ~ x_t``, ``P ~ 1``, ``M ~ b ln(2) / x_t`` (Eq. 14).
    """
    check_range("x_t", x_t, 0.0, low_inclusive=False, unit="m")
    check_range("b", b, 0.0, unit="m")

    def fp(x):
        return b / (x_t + x)

    opts = dict(epsabs=0.0, epsrel=1e-12, limit=200)
    length = quad(lambda x: math.sqrt(1.0 + fp(x) ** 2), 0.0, x_t, **opts)[0]  # Eq. (1)
    p = quad(lambda x: 1.0 / math.sqrt(1.0 + fp(x) ** 2), 0.0, x_t, **opts)[0] / length  # Eq. (5)

    def m_integrand(x):
        f, d = b * math.log1p(x / x_t), fp(x)
        return (f * (1.0 + 2.0 * d * d) + x * d) / math.sqrt(1.0 + d * d)

    m = quad(m_integrand, 0.0, x_t, **opts)[0] / length**2  # Eq. (6)
    return length, p, m


def tip_distance_for_length(
    length_m: float, sigma: float, wind_speed: float, linear_density: float, spin_rate: float
) -> float:
    """Tip distance x_t of a log-shaped tether of arc length L, solving Eq. (1) for x_t.

    Raises
    ------
    PhysicalRangeError
        When ``L <= b ln 2`` (no log shape of that length exists at this spin rate).
    """
    check_range("length_m", length_m, 0.0, low_inclusive=False, unit="m")
    b = log_shape_reference_length(sigma, wind_speed, linear_density, spin_rate)
    if b == 0.0:
        return float(length_m)
    if length_m <= b * math.log(2.0) * (1.0 + 1e-12):
        raise PhysicalRangeError(
            f"length_m = {length_m:g} m is too short for a log shape with b = {b:g} m at "
            f"spin_rate = {spin_rate:g} rad/s: needs length_m > b ln 2 = {b * math.log(2.0):g} m"
        )
    # L(x_t) increases from b ln 2 (x_t -> 0) and L(L) >= L, so the root is in (0, L].
    return brentq(
        lambda xt: _log_arc_length(xt, b) - length_m, 1e-12 * length_m, length_m, xtol=1e-12 * length_m, rtol=1e-14
    )


def spin_rate_window(
    length_m: float,
    sigma: float,
    wind_speed: float,
    linear_density: float,
    max_tension_n: float,
    *,
    tip_from_shape: bool = True,
) -> tuple[float, float]:
    """Allowed spin-rate interval (omega_min, omega_max), rad/s, of Eqs. (9) and (12).

    ``omega_min = sqrt(5 sigma u / (rho x_t))`` (Eq. 9) and
    ``omega_max = sqrt(2 tau_max / (rho x_t^2))`` (Eq. 12), where x_t is the tip distance of the
    log-shaped tether of arc length L at that same spin rate (:func:`tip_distance_for_length`),
    so each bound is a fixed point in omega. With ``tip_from_shape=False``, ``x_t = L`` (the
    flat approximation of Eq. 14).
    """
    check_range("length_m", length_m, 0.0, low_inclusive=False, unit="m")
    _check_log_inputs(sigma, wind_speed, linear_density)
    check_range("max_tension_n", max_tension_n, 0.0, low_inclusive=False, unit="N")
    su_rho = sigma * wind_speed / linear_density

    def w_min(x_t):
        return math.sqrt(5.0 * su_rho / x_t)  # Eq. (9)

    def w_max(x_t):
        return math.sqrt(2.0 * max_tension_n / (linear_density * x_t**2))  # Eq. (12)

    if not tip_from_shape:
        return w_min(length_m), w_max(length_m)

    def x_t(w):
        return tip_distance_for_length(length_m, sigma, wind_speed, linear_density, w)

    # The log shape of length L exists for L > b ln 2, i.e. above this spin rate (Eq. 11):
    w_exist = math.sqrt(2.0 * math.log(2.0) * su_rho / length_m) * (1.0 + 1e-9)

    def fixed_point(bound):
        # x_t(omega) <= L grows with omega, so bound(x_t(omega)) >= bound(L) and falls with omega
        # (to infinity as x_t -> 0 at w_exist): w - bound(x_t(w)) has one root above lo.
        lo = max(bound(length_m), w_exist)
        hi = 2.0 * lo
        while bound(x_t(hi)) > hi:
            hi *= 2.0
        return brentq(lambda w: w - bound(x_t(w)), lo, hi, xtol=1e-15, rtol=1e-13)

    omega_min, omega_max = fixed_point(w_min), fixed_point(w_max)
    if omega_min >= omega_max:
        raise PhysicalRangeError(
            f"max_tension_n = {max_tension_n:g} N is too low for length_m = {length_m:g} m: "
            f"Eq. (12) bound {omega_max:g} rad/s is below the Eq. (9) bound {omega_min:g} rad/s"
        )
    return omega_min, omega_max
