"""Torque-free voltage modulation of a realistic spinning E-sail against rigid-tether models, and its control torque.

**Torque-free modulation and rigid-tether models** (Toivanen & Janhunen 2017, Sec. 4, "T&J 2017").
The realistic coned sail (:mod:`esail_opt.physics.coned_sail`, maps from
:func:`esail_opt.physics.maps.modulation_maps`) is compared with two rigid-tether models, whose
tethers are straight at the coning angle Lambda:

* the single, mechanically uncoupled rigid tether of T&J's ref. [16]: modulation amplitude
  ``3 tan(Lambda) tan(alpha)`` as quoted in T&J 2017 Sec. 4.1 (first order; the derivation is in
  ref. [16], not in our papers);
* the rigid tethers with auxiliary tethers ("Asian conical hat"): T&J 2017 quote
  ``2 tan(Lambda) tan(alpha)``. Here it is derived with T&J's own Eqs. (32), (35) and (37) for straight
  tethers: the lever arm ``rho s_gamma - z c_gamma`` of Eq. (35) vanishes, the y torque is
  ``(1 - a) U tan(alpha) + a/2 = 0`` with the signed tangent U = tan(Lambda) < 0, so
  ``a = 2 |U| tan(alpha) / (1 + 2 |U| tan(alpha))`` (first order: the quoted value), and the thrust
  is the azimuthal mean of Eq. (32) (:func:`conical_hat_thrust`).

The coning angle Lambda of a rigid model is not fixed by T&J 2017. ``reading="root"`` takes
``tan(Lambda) = |u_s| = k cos(alpha)`` (Eq. 24), the root coning of the realistic sail: then the
realistic first-order amplitude ``|u_s| tan(alpha)`` (Eq. 39) is 3 times smaller than the single
tether's, as T&J's conclusions state. ``reading="chord"`` takes the straight cone through the realistic
tether's tip, ``tan(Lambda) = |u_s| / 2`` (Eq. 18 at rho = rho_L). Fig. 6 is the percentage
difference in efficiency ``100 (eta_realistic / eta_rigid - 1)`` with ``eta = 1 - a``.
**Not implemented: Fig. 8** (transverse thrust of the single uncoupled tether). It needs the
variation of that tether's angular velocity over the rotation phase from ref. [16], which is not in
our papers; the derivable conical-hat transverse thrust is given instead.

Also here: the inverse of the flat-sail thrust angle (Eq. 44), the control torque that modulation
beyond the torque-free amplitude gives (Eq. 38), and the turning rate it buys
(:func:`available_turn_rate_rad_s`), which :mod:`esail_opt.control.plan_check` holds against a plan.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from esail_opt.backend import check_range
from esail_opt.control.spinning_sail import SpinningSail
from esail_opt.physics import coned_sail as cs
from esail_opt.physics.maps import modulation_maps
from esail_opt.units import AU_M

__all__ = [
    "FLAT_SAIL_MAX_THRUST_ANGLE_RAD",
    "FLAT_SAIL_MAX_SAIL_ANGLE_RAD",
    "MAX_AMPLITUDE",
    "sail_angle_from_thrust_angle",
    "rigid_coning_tangent",
    "rigid_tether_amplitude",
    "conical_hat_amplitude",
    "conical_hat_thrust",
    "modulation_comparison_maps",
    "control_torque_slope",
    "available_turn_rate_rad_s",
]

#: Largest sail angle of the monotonic branch of Eq. (44), atan(sqrt 2) = 54.74 deg.
FLAT_SAIL_MAX_SAIL_ANGLE_RAD = math.atan(math.sqrt(2.0))
#: Largest thrust angle of the flat sail, asin(1/3) = 19.47 deg (Eq. 44 at 54.74 deg).
FLAT_SAIL_MAX_THRUST_ANGLE_RAD = math.asin(1.0 / 3.0)
MAX_AMPLITUDE = 0.5  # g = 1 - a (1 +- cos phi) >= 0 needs a <= 1/2 (Eq. 37)
_N_PHI = 64  # azimuth samples: the trapezoid rule is exact for the trigonometric polynomials of Eq. (36)


# --- Eq. (44) inverted ------------------------------------------------------------------------------


def sail_angle_from_thrust_angle(psi_rad: ArrayLike) -> np.ndarray:
    """Sail angle alpha of a flat sail whose thrust makes the angle psi with the Sun line (rad).

    Eq. (44) with t = tan(alpha) reads ``tan psi = t / (2 + t^2)``; its monotonic branch
    (alpha <= 54.74 deg) is ``t = 4 tan psi / (1 + sqrt(1 - 8 tan^2 psi))``. NaN where psi exceeds
    19.47 deg (no flat-sail attitude gives that thrust direction).
    """
    psi = np.asarray(psi_rad, dtype=float)
    check_range("psi_rad", psi, 0.0, 0.5 * math.pi, unit="rad")
    tp = np.tan(psi)
    disc = 1.0 - 8.0 * tp * tp
    t = 4.0 * tp / (1.0 + np.sqrt(np.maximum(disc, 0.0)))
    return np.where(disc >= -1e-12, np.arctan(t), np.nan)  # -1e-12: psi at the maximum, rounded


# --- rigid-tether models (T&J 2017 Sec. 4.1) ----------------------------------------------------------


def rigid_coning_tangent(k: ArrayLike, alpha_rad: ArrayLike, reading: str = "root") -> np.ndarray:
    """|tan(Lambda)| of a rigid-tether model compared at force ratio k and sail angle alpha.

    ``"root"``: the realistic sail's root coning, |u_s| = k cos(alpha) (Eq. 24); ``"chord"``: the
    straight line to the realistic tether's tip, |u_s| / 2 (Eq. 18 at rho = rho_L).
    """
    check_range("k", k, 0.0)
    u = np.asarray(k, dtype=float) * np.cos(alpha_rad)
    if reading == "root":
        return u
    if reading == "chord":
        return 0.5 * u
    raise ValueError(f"reading = {reading!r} is not one of 'root', 'chord'")


def rigid_tether_amplitude(tan_cone: ArrayLike, alpha_rad: ArrayLike) -> np.ndarray:
    """Single uncoupled rigid tether: a = 3 tan(Lambda) tan(alpha) (T&J 2017 Sec. 4.1, from ref. [16])."""
    return 3.0 * np.abs(np.asarray(tan_cone, dtype=float)) * np.tan(alpha_rad)


def conical_hat_amplitude(tan_cone: ArrayLike, alpha_rad: ArrayLike) -> np.ndarray:
    """Rigid tethers with auxiliary tethers: a = 2 |U| tan(alpha) / (1 + 2 |U| tan(alpha)).

    Exact root of the zero y torque of Eqs. (35), (37) for straight tethers (module docstring);
    first order 2 tan(Lambda) tan(alpha) as quoted in T&J 2017 Sec. 4.1.
    """
    x = 2.0 * np.abs(np.asarray(tan_cone, dtype=float)) * np.tan(alpha_rad)
    return x / (1.0 + x)


def conical_hat_thrust(alpha_rad: ArrayLike, tan_cone: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Radial (anti-sunward) and transverse thrust of the torque-free conical hat, per N xi L v.

    Straight tethers ``e_par = c_L e_rho + s_L e_z`` (signed U = -|tan Lambda|: downwind, as the
    realistic sail of :mod:`~esail_opt.physics.coned_sail`), Eq. (32) averaged over the azimuth with g
    of Eq. (37): ``F_x = (1-a) v_x (1 - c_L^2/2) + a s v_z s_L c_L / 2``,
    ``F_z = (1-a) v_z c_L^2 + a s v_x s_L c_L / 2`` (F_y = 0), wind from
    :func:`~esail_opt.physics.coned_sail.wind_in_sail_frame`. Radial is F along the wind,
    transverse the component normal to it.
    """
    alpha = np.asarray(alpha_rad, dtype=float)
    u = -np.abs(np.asarray(tan_cone, dtype=float))
    c_l, s_l = 1.0 / np.sqrt(1.0 + u * u), u / np.sqrt(1.0 + u * u)
    a = conical_hat_amplitude(u, alpha)
    branch = 1
    v_x, v_z = cs.wind_in_sail_frame(alpha, 1.0, branch)
    f_x = (1.0 - a) * v_x * (1.0 - 0.5 * c_l**2) + 0.5 * a * branch * v_z * s_l * c_l
    f_z = (1.0 - a) * v_z * c_l**2 + 0.5 * a * branch * v_x * s_l * c_l
    radial = f_x * v_x + f_z * v_z  # |v| = 1
    transverse = np.abs(f_x * v_z - f_z * v_x)
    return radial, transverse


def modulation_comparison_maps(alpha_deg: ArrayLike, k: ArrayLike, reading: str = "root") -> dict[str, np.ndarray]:
    """T&J 2017 Figs. 5-9 on one grid: realistic sail vs rigid-tether models.

    Everything of :func:`esail_opt.physics.maps.modulation_maps` (Figs. 5, 7, 9), plus, with
    ``tan(Lambda)`` from :func:`rigid_coning_tangent` (``reading``):

    ``"tan_cone"``
        |tan(Lambda)| of the rigid models.
    ``"rigid_amplitude"``, ``"rigid_efficiency"``
        Single uncoupled tether, a = 3 tan(Lambda) tan(alpha), eta = 1 - a (NaN where a > 1/2:
        the modulation of Eq. 37 would need g < 0).
    ``"efficiency_difference_percent"``
        Fig. 6: 100 (eta / eta_rigid - 1).
    ``"hat_amplitude"``, ``"hat_efficiency"``, ``"hat_efficiency_difference_percent"``
        The same for the conical hat.
    ``"hat_transverse"``, ``"transverse_difference_percent"``
        Conical-hat transverse thrust per N xi L v and 100 (F_par / F_par,hat - 1) (the analogue of
        Fig. 8 for the conical hat; Fig. 8's single-tether model is not available, see module docs).
    """
    maps = modulation_maps(alpha_deg, k)
    alpha = np.radians(maps["alpha_deg"])
    tan_cone = rigid_coning_tangent(maps["k"], alpha, reading)
    rigid = rigid_tether_amplitude(tan_cone, alpha)
    rigid = np.where(rigid <= MAX_AMPLITUDE, rigid, np.nan)
    hat = conical_hat_amplitude(tan_cone, alpha)
    hat = np.where(hat <= MAX_AMPLITUDE, hat, np.nan)
    _, hat_transverse = conical_hat_thrust(alpha, tan_cone)
    with np.errstate(invalid="ignore", divide="ignore"):
        maps.update(
            tan_cone=tan_cone,
            rigid_amplitude=rigid,
            rigid_efficiency=1.0 - rigid,
            efficiency_difference_percent=100.0 * (maps["efficiency"] / (1.0 - rigid) - 1.0),
            hat_amplitude=hat,
            hat_efficiency=1.0 - hat,
            hat_efficiency_difference_percent=100.0 * (maps["efficiency"] / (1.0 - hat) - 1.0),
            hat_transverse=hat_transverse,
            transverse_difference_percent=100.0 * (maps["transverse"] / hat_transverse - 1.0),
        )
    return maps


# --- control torque of the modulation (T&J 2017 Eq. 38) -----------------------------------------------


def control_torque_slope(alpha_rad: ArrayLike, u_s: ArrayLike) -> np.ndarray:
    """|dT_y / da| of the modulated coned sail, in units of N xi v L^2 (T&J 2017 Eq. 38).

    The y torque is linear in the amplitude a of Eq. (37); its slope is the azimuthal integral of
    the torque density of Eq. (36) (:func:`~esail_opt.physics.coned_sail.angular_torque_density`) at
    a = 1 minus that at a = 0 (trapezoid rule over 64 azimuths, exact here). To second order in u_s it
    is ``1/4 |cos(alpha)(1 - u_s^2/6) - u_s sin(alpha)|``.
    """
    alpha = np.asarray(alpha_rad, dtype=float)
    u_s = np.asarray(u_s, dtype=float)
    phi = np.linspace(0.0, 2.0 * math.pi, _N_PHI, endpoint=False).reshape((-1,) + (1,) * alpha.ndim)
    v_x, v_z = cs.wind_in_sail_frame(alpha, 1.0, 1)

    def torque_y(amplitude):
        tau = cs.angular_torque_density(phi, cs.modulation(phi, amplitude), v_x, v_z, u_s)
        return np.mean(tau[1], axis=0) * 2.0 * math.pi  # N = 1: total = int tau dphi (T&J Eq. 27)

    return np.abs(torque_y(1.0) - torque_y(0.0))


def available_turn_rate_rad_s(
    sail: SpinningSail, alpha_rad: ArrayLike, r_m: ArrayLike, force_ratio_k: float | None = None
) -> dict[str, np.ndarray]:
    """Largest turning rate of the spin axis the modulation can drive, Omega_max = T_max / (I_z omega).

    ``T_max = N xi v L^2 slope (1/2 - a_0)`` with the slope of :func:`control_torque_slope`, the
    torque-free amplitude a_0 (:func:`~esail_opt.physics.coned_sail.torque_free_amplitude`) and
    ``xi v = sigma u (1 au / r)`` (Bassetto Eq. 4); the coning ``u_s = -k cos(alpha)`` with the force
    ratio k at r (T&J 2017 Eqs. 22, 24): ``force_ratio_k`` at 1 au (default: the sail's own,
    :attr:`~esail_opt.control.attitude.SpinningSail.force_ratio_k`) times 1 au / r.

    Returns
    -------
    dict
        ``"rate_rad_s"``, ``"torque_n_m"``, ``"amplitude"`` (a_0), ``"efficiency"`` (1 - a_0),
        ``"force_ratio_k"``, ``"u_s"``.
    """
    alpha = np.asarray(alpha_rad, dtype=float)
    check_range("alpha_rad", alpha, 0.0, 0.5 * math.pi, high_inclusive=False, unit="rad")
    scale = AU_M / np.asarray(r_m, dtype=float)
    k_1au = sail.force_ratio_k if force_ratio_k is None else force_ratio_k
    check_range("force_ratio_k", k_1au, 0.0)
    k = k_1au * scale
    u_s = cs.signed_coning_tangent(k, np.cos(alpha))
    a0 = cs.torque_free_amplitude(alpha, u_s)
    force_per_length = sail.sigma_kg_m_s * sail.wind_speed_m_s * scale
    torque = (
        sail.tethers
        * force_per_length
        * sail.length_m**2
        * control_torque_slope(alpha, u_s)
        * np.maximum(MAX_AMPLITUDE - a0, 0.0)
    )
    rate = torque / (sail.axial_inertia_kg_m2 * sail.spin_rate_rad_s)
    return {
        "rate_rad_s": rate,
        "torque_n_m": torque,
        "amplitude": a0,
        "efficiency": 1.0 - a0,
        "force_ratio_k": k,
        "u_s": u_s,
    }
