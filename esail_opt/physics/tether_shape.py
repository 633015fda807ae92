"""Shape of a spinning E-sail main tether under centrifugal and electric sail forces.

Two models of Toivanen & Janhunen (2017):

* Toivanen & Janhunen (2017), Sec. 2 ("T&J 2017"): the tether lies in the meridional plane
  (rho, z) of the sail frame, whose z axis is the spin axis; the solar wind is
  ``v = v (sin(alpha) e_rho + cos(alpha) e_z)`` (Eq. 9), so the tether bends toward +z
  (downwind). The sail angle is signed: the tether at azimuth phi = 0 sees ``-alpha``, the one
  at phi = pi sees ``+alpha`` (caption of Fig. 4). :func:`solve_tether_shape` solves the
  equation of shape (Eqs. 13-14) numerically; :func:`analytic_tether_shape` is the
  weak-coning approximation of Eqs. (17)-(22).

The logarithmic shape of Bassetto, Mengali & Quarta (2019) is in :mod:`esail_opt.physics.log_shape`.

All quantities are SI (m, kg, s, N, rad). The code is numeric only (numpy/scipy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from esail_opt.backend import check_range
from esail_opt.errors import PhysicalRangeError

__all__ = [
    "TetherShape",
    "solve_tether_shape",
    "analytic_tether_shape",
    "force_ratio",
    "sail_coning_tangent",
]

_HALF_PI = 0.5 * math.pi
# LSODA switches to a stiff method where the tension is small against the local forces (slow
# spin, light remote unit): there the tether direction relaxes on a short length scale.
_ODE_METHOD = "LSODA"
# Trial tip distances rho_L / L, scanned downward to bracket the shooting root.
_RHO_TIP_SCAN = (
    0.999,
    0.99,
    0.97,
    0.94,
    0.9,
    0.85,
    0.8,
    0.7,
    0.6,
    0.5,
    0.4,
    0.3,
    0.2,
    0.1,
    0.05,
    0.02,
    0.01,
    0.005,
    0.002,
    0.001,
)


@dataclass(frozen=True)
class TetherShape:
    """A tether shape in the meridional plane, sampled from the root (index 0) to the tip.

    Attributes
    ----------
    rho_m
        Distance from the spin axis, m (0 at the root up to the shooting tolerance,
        ``rho_tip_m`` at the tip).
    z_m
        Height along the spin axis, m, positive downwind (0 at the root).
    tangent
        Local tether tangent ``u = dz/drho = T_z / T_rho`` (T&J 2017 Eq. 3).
    tension_n
        Tension magnitude ``sqrt(T_rho^2 + T_z^2)``, N.
    arc_length_m
        Arc length from the root, m (0 at the root, the tether length at the tip).
    rho_tip_m
        Radial extent ``rho_L`` of the tether, m.
    root_tension_n
        Tension at the root (the maximum along the tether), N.
    root_tangent
        Tangent ``u_0`` at the root.
    """

    rho_m: np.ndarray
    z_m: np.ndarray
    tangent: np.ndarray
    tension_n: np.ndarray
    arc_length_m: np.ndarray
    rho_tip_m: float
    root_tension_n: float
    root_tangent: float


def _check_tether_inputs(
    length_m, force_per_length_n_m, sail_angle_rad, linear_density_kg_m, remote_unit_mass_kg, spin_rate_rad_s
) -> None:
    check_range("length_m", length_m, 0.0, low_inclusive=False, unit="m")
    check_range("force_per_length_n_m", force_per_length_n_m, 0.0, unit="N/m")
    check_range(
        "sail_angle_rad", sail_angle_rad, -_HALF_PI, _HALF_PI, low_inclusive=False, high_inclusive=False, unit="rad"
    )
    check_range("linear_density_kg_m", linear_density_kg_m, 0.0, low_inclusive=False, unit="kg/m")
    check_range("remote_unit_mass_kg", remote_unit_mass_kg, 0.0, unit="kg")
    check_range("spin_rate_rad_s", spin_rate_rad_s, 0.0, low_inclusive=False, unit="rad/s")


# --------------------------------------------------------------------------------------------
# T&J 2017, numerical solution of the equation of shape (Eqs. 13-14)
# --------------------------------------------------------------------------------------------


class _TipToRootModel:
    """Force balance integrated in arc length ``s`` from the tip (s = 0) to the root (s = L).

    State ``y = (rho, z, G, F_rho, F_z)``: position and the forces integrated from the point to
    the tip, i.e. the centrifugal force G of Eq. (6) (remote unit included) and the sail force
    F of Eq. (8). The tension is ``T = F + G e_rho`` and the tether is parallel to it (Eq. 3).
    """

    def __init__(self, length_m, xi_v, alpha, mu, m_ru, omega):
        self.length, self.xi_v, self.mu, self.m_ru = length_m, xi_v, mu, m_ru
        self.omega2 = omega * omega
        self.s_a, self.c_a = math.sin(alpha), math.cos(alpha)

    def gamma_at_zero_tension(self, rho_tip: float) -> float:
        # Without a remote unit T = 0 at the tip; the direction is the limit of dT/ds:
        # mu omega^2 rho_L sin(gamma) = xi v cos(alpha + gamma)  (Eqs. 6, 10 as s -> 0).
        centrifugal = self.mu * self.omega2 * rho_tip
        return math.atan2(self.xi_v * self.c_a, centrifugal + self.xi_v * self.s_a)

    def rhs(self, _s, y, gamma_tip):
        rho, _z, g, f_rho, f_z = y
        t_rho, t_z = g + f_rho, f_z
        gamma = math.atan2(t_z, t_rho) if (t_rho != 0.0 or t_z != 0.0) else gamma_tip  # Eqs. 3-4
        s_g, c_g = math.sin(gamma), math.cos(gamma)
        v_perp = self.xi_v * (self.c_a * c_g - self.s_a * s_g)  # -xi v.e_perp, Eq. (10)
        return (
            -c_g,  # drho/ds, walking inward along e_parallel (Eq. 1)
            -s_g,  # dz/ds
            self.mu * self.omega2 * rho,  # dG/ds, Eq. (6)
            -v_perp * s_g,  # dF_rho/ds, Eqs. (8), (10)-(11)
            v_perp * c_g,  # dF_z/ds, Eqs. (8), (10), (12)
        )

    def integrate(self, rho_tip: float, s_eval=None, stop_events: bool = True):
        """Integrate tip -> root; with ``stop_events``, stop where the tether crosses the axis
        or folds back (T_rho = 0)."""
        y0 = [rho_tip, 0.0, self.m_ru * self.omega2 * rho_tip, 0.0, 0.0]  # Eq. (6), tip term
        force_scale = (self.m_ru + self.mu * self.length) * self.omega2 * self.length
        force_scale += self.xi_v * self.length
        atol = 1e-12 * np.array([self.length, self.length, force_scale, force_scale, force_scale])
        gamma_tip = self.gamma_at_zero_tension(rho_tip)

        def crosses_axis(_s, y, _g):
            return y[0]

        def folds(s, y, _g):  # T_rho = 0: the tether turns back outward (Eq. 3 breaks down)
            return y[2] + y[3] if s > 0.0 else 1.0

        crosses_axis.terminal = folds.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event attributes
        crosses_axis.direction = folds.direction = -1.0  # type: ignore[attr-defined]
        return solve_ivp(
            self.rhs,
            (0.0, self.length),
            y0,
            method=_ODE_METHOD,
            t_eval=s_eval,
            rtol=1e-11,
            atol=atol,
            args=(gamma_tip,),
            events=(crosses_axis, folds) if stop_events else None,
        )

    def root_residual(self, rho_tip: float) -> float:
        """Signed miss of the root (zero when Eq. 14 holds).

        ``rho(L)`` when the full length fits on one side of the axis, else minus the length left
        when the tether reaches the axis (continuous across the two cases).
        Raises :class:`_Folded` when the tether turns back before reaching the root.
        """
        sol = self.integrate(rho_tip)
        if sol.t_events[1].size:
            raise _Folded
        if sol.t_events[0].size:
            return -(self.length - float(sol.t_events[0][0]))
        return float(sol.y[0, -1])


class _Folded(Exception):
    """Internal: the shooting trajectory folds back (T_rho <= 0)."""


def solve_tether_shape(
    length_m: float,
    force_per_length_n_m: float,
    sail_angle_rad: float,
    linear_density_kg_m: float,
    remote_unit_mass_kg: float,
    spin_rate_rad_s: float,
    n_points: int = 2001,
) -> TetherShape:
    """Numerical tether shape of T&J 2017, Eqs. (13)-(16), by shooting on ``rho_L``.

    Instead of the first-order recursion of Eq. (16), the force balance behind Eq. (13) is
    integrated as an ODE in arc length from the tip inward (tolerance 1e-11): the centrifugal
    force G (Eq. 6, with the remote-unit term ``m_ru omega^2 rho_L`` at the tip) and the sail
    force F (Eqs. 8, 10-12) accumulate while the tether follows the tension direction
    ``tan(gamma) = F_z / (G + F_rho)`` (Eqs. 3-4). ``rho_L`` is found with Brent's method so that
    the root, after the full length L (Eq. 14), lands on the spin axis.

    Parameters
    ----------
    length_m
        Tether length L, m (> 0).
    force_per_length_n_m
        Electric sail force per unit length for a perpendicular wind, ``xi v``, N/m (>= 0).
    sail_angle_rad
        Signed sail angle alpha, rad, ``|alpha| < pi/2``. The tether at azimuth phi = 0 sees
        ``-alpha``, the one at phi = pi sees ``+alpha``.
    linear_density_kg_m
        Tether linear mass density mu, kg/m (> 0).
    remote_unit_mass_kg
        Remote unit mass m_ru at the tip, kg (>= 0).
    spin_rate_rad_s
        Sail spin rate omega, rad/s (> 0).
    n_points
        Number of samples along the tether (uniform in arc length), >= 2.

    Returns
    -------
    TetherShape
        Sampled shape; ``tension_n[0]`` is the root tension, the maximum along the tether.

    Raises
    ------
    PhysicalRangeError
        For inputs out of range, or when no stretched solution exists: the spin is too slow for
        the wind, so that no rho_L brings the root onto the axis without the tether folding.
    """
    _check_tether_inputs(
        length_m, force_per_length_n_m, sail_angle_rad, linear_density_kg_m, remote_unit_mass_kg, spin_rate_rad_s
    )
    check_range("n_points", n_points, 2)
    model = _TipToRootModel(
        float(length_m),
        float(force_per_length_n_m),
        float(sail_angle_rad),
        float(linear_density_kg_m),
        float(remote_unit_mass_kg),
        float(spin_rate_rad_s),
    )
    L = model.length
    folded_msg = (
        f"no stretched tether shape for spin_rate_rad_s = {spin_rate_rad_s:g} rad/s "
        f"(force_per_length_n_m = {force_per_length_n_m:g} N/m, sail_angle_rad = "
        f"{sail_angle_rad:g}): the centrifugal force is too weak for the wind, no tip distance "
        f"rho_L brings the root onto the spin axis without the tether folding (T_rho <= 0); "
        f"spin faster"
    )
    try:
        # |drho/ds| <= 1, so the residual at rho_L = L is >= 0 (= 0 only for a flat tether).
        rho_tip = L if model.root_residual(L) <= 1e-12 * L else None
        hi = L
        for frac in _RHO_TIP_SCAN:  # largest rho_L with a root on the axis: the stretched one
            if rho_tip is not None:
                break
            lo = frac * L
            if model.root_residual(lo) < 0.0:
                rho_tip = brentq(model.root_residual, lo, hi, xtol=1e-13 * L, rtol=1e-14)
            hi = lo
    except _Folded:
        raise PhysicalRangeError(folded_msg) from None
    if rho_tip is None:
        raise PhysicalRangeError(folded_msg)

    s = np.linspace(0.0, L, int(n_points))
    rho, z, g, f_rho, f_z = model.integrate(rho_tip, s_eval=s, stop_events=False).y[:, ::-1]
    t_rho = g + f_rho  # root -> tip from here on
    z = z - z[0]  # z is defined up to a constant: put the root at z = 0
    tension = np.hypot(t_rho, f_z)
    with np.errstate(invalid="ignore"):
        tangent = f_z / t_rho  # Eq. (4)
    tangent[tension == 0.0] = math.tan(model.gamma_at_zero_tension(rho_tip))  # tip, m_ru = 0
    return TetherShape(
        rho_m=rho,
        z_m=z,
        tangent=tangent,
        tension_n=tension,
        arc_length_m=L - s[::-1],
        rho_tip_m=float(rho[-1]),
        root_tension_n=float(tension[0]),
        root_tangent=float(tangent[0]),
    )


# --------------------------------------------------------------------------------------------
# T&J 2017, analytical approximation (Eqs. 17-24)
# --------------------------------------------------------------------------------------------


def force_ratio(
    length_m: float,
    force_per_length_n_m: float,
    linear_density_kg_m: float,
    remote_unit_mass_kg: float,
    spin_rate_rad_s: float,
) -> float:
    """Ratio k of electric sail force to centrifugal force, T&J 2017 Eq. (22).

    ``k = 2 xi v / ((m_mt + 2 m_ru) omega^2)`` with the main tether mass ``m_mt = mu L``.
    """
    _check_tether_inputs(length_m, force_per_length_n_m, 0.0, linear_density_kg_m, remote_unit_mass_kg, spin_rate_rad_s)
    m_mt = linear_density_kg_m * length_m
    return 2.0 * force_per_length_n_m / ((m_mt + 2.0 * remote_unit_mass_kg) * spin_rate_rad_s**2)


def analytic_tether_shape(
    length_m: float,
    force_per_length_n_m: float,
    sail_angle_rad: float,
    linear_density_kg_m: float,
    remote_unit_mass_kg: float,
    spin_rate_rad_s: float,
    n_points: int = 2001,
) -> TetherShape:
    """Weak-coning (k << 1) tether shape of T&J 2017, Eqs. (17)-(22).

    ``u = u0 (1 - rho/rho_L)`` (Eq. 17), ``z = u0 rho (1 - rho/(2 rho_L))`` (Eq. 18),
    ``rho_L = L (1 - u0^2/6)`` (Eq. 19), ``u0 = 2 k cos(alpha) / (2 + k sin(alpha))`` (Eq. 21),
    k from Eq. (22). The arc length is the exact one of this shape (it equals L up to O(u0^4)).
    The tension is first order in u, as in Eq. (20): ``T_rho = G + F_rho`` with
    ``G = mu omega^2 (rho_L^2 - rho^2)/2 + m_ru omega^2 rho_L`` and
    ``F_rho = -xi v cos(alpha) int_rho^rho_L u``, and ``|T| = T_rho sqrt(1 + u^2)`` (Eq. 3).

    Parameters and return value as for :func:`solve_tether_shape`; samples are uniform in rho.
    """
    _check_tether_inputs(
        length_m, force_per_length_n_m, sail_angle_rad, linear_density_kg_m, remote_unit_mass_kg, spin_rate_rad_s
    )
    check_range("n_points", n_points, 2)
    k = force_ratio(length_m, force_per_length_n_m, linear_density_kg_m, remote_unit_mass_kg, spin_rate_rad_s)
    s_a, c_a = math.sin(sail_angle_rad), math.cos(sail_angle_rad)
    if 2.0 + k * s_a <= 0.0:
        raise PhysicalRangeError(
            f"force ratio k = {k:g} with sail_angle_rad = {sail_angle_rad:g}: Eq. (21) needs "
            f"2 + k sin(alpha) > 0 (weak coning); spin faster"
        )
    u0 = 2.0 * k * c_a / (2.0 + k * s_a)  # Eq. (21)
    rho_l = length_m * (1.0 - u0**2 / 6.0)  # Eq. (19)
    rho = np.linspace(0.0, rho_l, int(n_points))
    u = u0 * (1.0 - rho / rho_l)  # Eq. (17)
    z = u0 * rho * (1.0 - rho / (2.0 * rho_l))  # Eq. (18)

    def prim(w):  # antiderivative of sqrt(1 + w^2)
        return 0.5 * (w * np.sqrt(1.0 + w * w) + np.arcsinh(w))

    arc = rho_l / u0 * (prim(u0) - prim(u)) if u0 > 0.0 else rho.copy()  # Eq. (5) integrated
    omega2 = spin_rate_rad_s**2
    g = (
        linear_density_kg_m * omega2 * 0.5 * (rho_l**2 - rho**2) + remote_unit_mass_kg * omega2 * rho_l
    )  # Eq. (6), sqrt(1+u^2) ~ 1
    # Eq. (11) to first order in u: -xi v cos(alpha) int_rho^rho_L u
    f_rho = -force_per_length_n_m * c_a * u0 * (rho_l - rho) ** 2 / (2.0 * rho_l)
    tension = (g + f_rho) * np.sqrt(1.0 + u * u)
    return TetherShape(
        rho_m=rho,
        z_m=z,
        tangent=u,
        tension_n=tension,
        arc_length_m=arc,
        rho_tip_m=float(rho_l),
        root_tension_n=float(tension[0]),
        root_tangent=float(u0),
    )


def sail_coning_tangent(k: float, alpha_rad: float, method: str = "average") -> float:
    """Coning tangent u_s of the whole sail, T&J 2017 Eqs. (23)-(24).

    Parameters
    ----------
    k
        Force ratio of Eq. (22) (>= 0).
    alpha_rad
        Sail angle, rad (``|alpha| < pi/2``).
    method
        ``"average"``: mean of the tangents of Eq. (21) at +alpha and -alpha,
        ``u_s = 4 k cos(alpha) / (4 - k^2 sin^2(alpha))`` (Eq. 23);
        ``"effective"``: Eq. (21) with the effective wind ``v cos(alpha)`` along the spin axis,
        ``u_s = k cos(alpha)`` (Eq. 24).
    """
    check_range("k", k, 0.0)
    check_range("alpha_rad", alpha_rad, -_HALF_PI, _HALF_PI, low_inclusive=False, high_inclusive=False, unit="rad")
    if method == "average":
        s_a = math.sin(alpha_rad)
        if k * abs(s_a) >= 2.0:
            raise PhysicalRangeError(f"k = {k:g} with alpha_rad = {alpha_rad:g}: Eq. (23) needs k |sin(alpha)| < 2")
        return 4.0 * k * math.cos(alpha_rad) / (4.0 - (k * s_a) ** 2)
    if method == "effective":
        return k * math.cos(alpha_rad)
    raise ValueError(f"method = {method!r} is not one of 'average', 'effective'")
