"""Grids of the physics laws for maps and curves (notebooks and figures).

Thin wrappers that evaluate the laws of :mod:`esail_opt.physics.coned_sail` and
:mod:`esail_opt.physics.tether_shape` over grids of their parameters. No physics is written here:
each value comes from the function named in the docstring. Numeric only (numpy).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from esail_opt.backend import check_range
from esail_opt.physics import coned_sail as cs
from esail_opt.physics import log_shape as ls

__all__ = ["modulation_maps", "spin_window_vs_tip", "shape_coefficients_vs_tip"]


def modulation_maps(alpha_deg: ArrayLike, k: ArrayLike) -> dict[str, np.ndarray]:
    """Torque-free coned sail over a grid of sail angle and force ratio (T&J 2017, Figs. 5, 7, 9).

    The coning tangent is the signed one of esail_opt, ``u_s = -k cos(alpha)``
    (:func:`~esail_opt.physics.coned_sail.signed_coning_tangent`, Eq. 24 with the sail coning
    downwind); the amplitude is the exact root of Eq. (38)
    (:func:`~esail_opt.physics.coned_sail.torque_free_amplitude`) and the thrust the azimuthal
    integral of Eq. (33) (:func:`~esail_opt.physics.coned_sail.radial_transverse_thrust`).

    Parameters
    ----------
    alpha_deg
        1-D sail angles alpha, degrees, in [0, 90).
    k
        1-D force ratios k of Eq. (22), dimensionless, >= 0.

    Returns
    -------
    dict of str to numpy.ndarray
        2-D arrays of shape ``(len(k), len(alpha_deg))`` (rows: k, columns: alpha, the layout
        ``matplotlib.pyplot.contourf(alpha_deg, k, Z)`` expects):

        ``"alpha_deg"``, ``"k"``
            The grid itself (meshgrid).
        ``"u_s"``
            Signed coning tangent (<= 0).
        ``"amplitude"``
            Torque-free modulation amplitude a of Eqs. (37)-(38).
        ``"efficiency"``
            Modulation efficiency 1 - a, the mean voltage fraction left for thrust (Fig. 5).
        ``"radial"``, ``"transverse"``
            Anti-sunward and transverse thrust per N xi L v (Fig. 7 is ``"transverse"``).
        ``"thrust_angle_deg"``
            Angle psi between the thrust and the Sun line, degrees (Fig. 9).
        ``"planar_thrust_angle_deg"``
            The flat-sail limit of Eq. (44), degrees, for comparison.

    Raises
    ------
    PhysicalRangeError
        For alpha outside [0, 90) deg or a negative k.
    """
    alpha_deg = np.atleast_1d(np.asarray(alpha_deg, dtype=float))
    k = np.atleast_1d(np.asarray(k, dtype=float))
    check_range("alpha_deg", alpha_deg, 0.0, 90.0, high_inclusive=False, unit="deg")
    check_range("k", k, 0.0)
    alpha_grid, k_grid = np.meshgrid(alpha_deg, k)
    alpha = np.radians(alpha_grid)
    u_s = cs.signed_coning_tangent(k_grid, np.cos(alpha))
    amplitude = cs.torque_free_amplitude(alpha, u_s)
    radial, transverse = cs.radial_transverse_thrust(alpha, u_s)
    return {
        "alpha_deg": alpha_grid,
        "k": k_grid,
        "u_s": u_s,
        "amplitude": amplitude,
        "efficiency": 1.0 - amplitude,
        "radial": radial,
        "transverse": transverse,
        "thrust_angle_deg": np.degrees(cs.thrust_angle_rad(alpha, u_s)),
        "planar_thrust_angle_deg": np.degrees(cs.planar_thrust_angle_rad(alpha)),
    }


def spin_window_vs_tip(
    tip_distance_m: ArrayLike,
    sigma: float,
    wind_speed: float,
    linear_density: float,
    max_tension_n: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Spin-rate bounds of Bassetto et al. (2019), Eqs. (9) and (12), as functions of x_t (Fig. 2).

    Both bounds are written in terms of the tip distance x_t, so for a given x_t they are
    :func:`~esail_opt.physics.tether_shape.spin_rate_window` with ``tip_from_shape=False`` and the
    length argument set to x_t. (For a given arc length L use ``spin_rate_window`` itself, which
    finds x_t from the log shape.)

    Parameters
    ----------
    tip_distance_m
        Tip distances x_t from the spin axis, m (> 0).
    sigma
        Design parameter sigma of Eq. (4), kg/m/s.
    wind_speed
        Solar wind speed u, m/s.
    linear_density
        Tether linear mass density rho, kg/m.
    max_tension_n
        Tether yield tension tau_max, N.

    Returns
    -------
    omega_min, omega_max : numpy.ndarray
        Lower (Eq. 9) and upper (Eq. 12) spin-rate bounds, rad/s, with the shape of
        ``tip_distance_m``.

    Raises
    ------
    PhysicalRangeError
        For inputs out of range, or where the window is empty (omega_min >= omega_max).
    """
    x_t = np.asarray(tip_distance_m, dtype=float)
    bounds = [
        ls.spin_rate_window(float(x), sigma, wind_speed, linear_density, max_tension_n, tip_from_shape=False)
        for x in x_t.ravel()
    ]
    w = np.array(bounds, dtype=float).reshape(x_t.shape + (2,))
    return w[..., 0], w[..., 1]


def shape_coefficients_vs_tip(tip_distance_m: ArrayLike, b: float) -> dict[str, np.ndarray]:
    """Length and shape coefficients of the log-shaped tether over tip distances (Bassetto Fig. 3).

    Each point is :func:`~esail_opt.physics.tether_shape.shape_coefficients` (Eqs. 1, 5, 6 with the
    shape of Eq. 10).

    Parameters
    ----------
    tip_distance_m
        Tip distances x_t, m (> 0).
    b
        Reference length of Eq. (11), m (>= 0), e.g. from
        :func:`~esail_opt.physics.tether_shape.log_shape_reference_length`.

    Returns
    -------
    dict of str to numpy.ndarray
        ``"x_t"`` (m), ``"L"`` (tether arc length, m), ``"P"`` and ``"M"`` (dimensionless), each
        with the shape of ``tip_distance_m``.
    """
    x_t = np.asarray(tip_distance_m, dtype=float)
    rows = np.array([ls.shape_coefficients(float(x), b) for x in x_t.ravel()], dtype=float)
    rows = rows.reshape(x_t.shape + (3,))
    return {"x_t": x_t, "L": rows[..., 0], "P": rows[..., 1], "M": rows[..., 2]}
