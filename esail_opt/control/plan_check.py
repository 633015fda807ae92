"""What a navigation plan's attitude history costs a real spinning E-sail, and whether it can fly it.

Two parts.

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

**Plan check** (:func:`check_plan`). For each thrusting control point of a NavigationPlan: the
commanded sail angle alpha (the angle between the spin axis and the Sun line). For the cone model the
commanded attitude is the thrust direction; its cone angle psi is mapped to alpha by inverting the
planar flat-sail relation of T&J 2017 Eq. (44), ``tan(psi) = sin(2a) / (2 (2 - sin^2 a))``, on its
monotonic branch ``a <= atan(sqrt 2) = 54.74 deg`` (``psi <= 19.47 deg``; larger cone angles are
unreachable and flagged). Then the torque-free modulation amplitude and efficiency that attitude costs
(coned sail, force ratio k of T&J 2017 Eq. 22, scaled as 1/r with sigma of Bassetto Eq. 4), and the
turning-rate criterion below.

Criterion (stated here; built from T&J 2017 Eq. 38 and rigid-body gyroscopics, Bassetto Eqs. 38-40):
the modulation of Eq. (37) makes a torque linear in its amplitude a, ``T_y = 1/4 N xi L^2 [v_x u_s - a D]``
(Eq. 38); amplitude beyond the torque-free value a_0 up to ``a_max = 1/2`` (where g of Eq. 37 reaches 0)
gives at most ``T_max = 1/4 N xi v L^2 |D| (1/2 - a_0)``. A torque normal to the angular momentum
``H = I_z omega`` turns the spin axis at ``Omega_max = T_max / (I_z omega)`` (gyroscopic precession,
valid while Omega_max << omega; with Bassetto's I_t = 1000 kg m^2 it is not, see
:attr:`~esail_opt.control.attitude.SpinningSail.tether_axial_inertia_kg_m2`). The plan demands the
angular rate of the spin axis in inertial space, from consecutive control points: it contains the
pitch rate |d alpha / dt|, clock changes and the rotation of the local frame (about 360 deg/yr at 1 au, T&J 2017 Sec. 1). A point is flyable when
``Omega_max >= demanded rate``; the margin is their ratio. The same torque magnitude is assumed for
every direction normal to the spin axis (the modulation phase is shifted to aim it). Across a coast the
spin axis has to turn between the arcs' end and start attitudes; turning needs the tethers on, which
the plan does not model (its small thrust is ignored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from esail_opt.backend import check_range
from esail_opt.control.attitude import SpinningSail
from esail_opt.errors import PlanError
from esail_opt.nav.plan import NavigationPlan
from esail_opt.physics import coned_sail as cs
from esail_opt.physics.maps import modulation_maps
from esail_opt.units import AU_M, DAY_S

__all__ = [
    "FLAT_SAIL_MAX_THRUST_ANGLE_RAD",
    "FLAT_SAIL_MAX_SAIL_ANGLE_RAD",
    "sail_angle_from_thrust_angle",
    "rigid_coning_tangent",
    "rigid_tether_amplitude",
    "conical_hat_amplitude",
    "conical_hat_thrust",
    "modulation_comparison_maps",
    "control_torque_slope",
    "available_turn_rate_rad_s",
    "PlanAttitudeCheck",
    "check_plan",
]

#: Largest sail angle of the monotonic branch of Eq. (44), atan(sqrt 2) = 54.74 deg.
FLAT_SAIL_MAX_SAIL_ANGLE_RAD = math.atan(math.sqrt(2.0))
#: Largest thrust angle of the flat sail, asin(1/3) = 19.47 deg (Eq. 44 at 54.74 deg).
FLAT_SAIL_MAX_THRUST_ANGLE_RAD = math.asin(1.0 / 3.0)
_MAX_AMPLITUDE = 0.5  # g = 1 - a (1 +- cos phi) >= 0 needs a <= 1/2 (Eq. 37)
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
    rigid = np.where(rigid <= _MAX_AMPLITUDE, rigid, np.nan)
    hat = conical_hat_amplitude(tan_cone, alpha)
    hat = np.where(hat <= _MAX_AMPLITUDE, hat, np.nan)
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


def available_turn_rate_rad_s(sail: SpinningSail, alpha_rad: ArrayLike, r_m: ArrayLike,
                              force_ratio_k: float | None = None) -> dict[str, np.ndarray]:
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
    torque = (sail.tethers * force_per_length * sail.length_m**2 * control_torque_slope(alpha, u_s)
              * np.maximum(_MAX_AMPLITUDE - a0, 0.0))
    rate = torque / (sail.axial_inertia_kg_m2 * sail.spin_rate_rad_s)
    return {"rate_rad_s": rate, "torque_n_m": torque, "amplitude": a0, "efficiency": 1.0 - a0,
            "force_ratio_k": k, "u_s": u_s}


# --- the plan check -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class PlanAttitudeCheck:
    """Attitude demanded by a plan, its modulation cost, and the turning-rate check (module docs).

    Arrays are per thrusting control point, in time order.

    Attributes
    ----------
    time_s
        Time after the plan's epoch, s.
    sail_angle_deg
        Commanded sail angle alpha (spin axis to Sun line), deg (NaN where unreachable).
    thrust_angle_deg
        Angle of the thrust from the Sun line, deg (commanded for the cone model, Eq. 44 otherwise).
    reachable
        False where a cone plan asks for a thrust angle beyond the flat sail's 19.47 deg.
    amplitude, efficiency
        Torque-free modulation amplitude a_0 (Eq. 38) and efficiency 1 - a_0 there.
    pitch_rate_deg_day
        |d alpha / dt| from neighbouring points (the larger of the two intervals), deg/day.
    frame_rate_deg_day
        Rotation rate of the Sun line (the local frame) in inertial space, deg/day.
    demanded_rate_deg_day
        Inertial angular rate of the commanded spin axis, deg/day.
    available_rate_deg_day
        Omega_max of :func:`available_turn_rate_rad_s`, deg/day.
    margin
        available / demanded (inf where nothing is demanded).
    flyable
        Every point reachable, torque-free modulation possible (a_0 <= 1/2) and margin >= 1.
    worst_margin, worst_time_s
        The smallest margin and where it occurs.
    """

    time_s: np.ndarray
    sail_angle_deg: np.ndarray
    thrust_angle_deg: np.ndarray
    reachable: np.ndarray
    amplitude: np.ndarray
    efficiency: np.ndarray
    pitch_rate_deg_day: np.ndarray
    frame_rate_deg_day: np.ndarray
    demanded_rate_deg_day: np.ndarray
    available_rate_deg_day: np.ndarray
    margin: np.ndarray
    flyable: bool
    worst_margin: float
    worst_time_s: float

    def summary(self) -> dict:
        """Key numbers (NaN where every point is unreachable)."""

        def finite(reduce, x):
            x = np.asarray(x, dtype=float)
            return float(reduce(x[np.isfinite(x)])) if np.isfinite(x).any() else math.nan

        return {
            "flyable": self.flyable,
            "worst_margin": self.worst_margin,
            "worst_time_days": self.worst_time_s / DAY_S,
            "unreachable_points": int(np.count_nonzero(~self.reachable)),
            "max_sail_angle_deg": finite(np.max, self.sail_angle_deg),
            "max_thrust_angle_deg": finite(np.max, self.thrust_angle_deg),
            "max_demanded_rate_deg_day": finite(np.max, self.demanded_rate_deg_day),
            "min_available_rate_deg_day": finite(np.min, self.available_rate_deg_day),
            "min_efficiency": finite(np.min, self.efficiency),
            "points": int(self.time_s.size),
        }


def _control_points(plan: NavigationPlan) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and control columns of every thrust segment's control points, duplicates dropped."""
    times, cols = [], []
    for seg in plan.segments:
        if seg.kind != "thrust":
            continue
        tau = np.asarray(seg.control_tau, dtype=float)
        times.append(seg.t_start_s + tau * seg.duration_s)
        cols.append(np.asarray(seg.controls, dtype=float))
    if not times:
        raise PlanError("plan: field 'segments' has no thrust segment; there is no attitude to check")
    t, u = np.concatenate(times), np.hstack(cols)
    keep = np.concatenate([[True], np.diff(t) > 1e-9 * max(1.0, float(np.abs(t).max()))])
    return t[keep], u[:, keep]


def _rtn_basis(plan: NavigationPlan, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RTN unit vectors (3, 3, n: R, T, N) in the inertial frame and the Sun distance (m) at times t.

    From the plan's nominal states, interpolated linearly between its nodes.
    """
    nt, ns = plan.nominal()
    if nt.size < 2:
        raise PlanError("plan: field 'nominal_states' needs at least two samples to place the attitude")
    x = np.vstack([np.interp(t, nt, row) for row in ns])
    r, v = x[:3], x[3:]
    e_r = r / np.linalg.norm(r, axis=0)
    h = np.cross(r, v, axis=0)
    e_n = h / np.linalg.norm(h, axis=0)
    e_t = np.cross(e_n, e_r, axis=0)
    return np.stack([e_r, e_t, e_n]), np.linalg.norm(r, axis=0)


def _commanded_attitude(plan: NavigationPlan, u: np.ndarray):
    """Sail angle, thrust angle, reachability and the RTN spin axis of every control column."""
    n_att = 2 if plan.planar else 3
    att = np.vstack([u[:n_att], np.zeros((3 - n_att, u.shape[1]))])
    norm = np.linalg.norm(att, axis=0)
    if np.any(norm <= 0.0):
        raise PlanError("plan: field 'controls' has a zero attitude vector at a thrust control point")
    d = att / norm
    off_axis = np.hypot(d[1], d[2])
    angle = np.arctan2(off_axis, d[0])  # from the Sun line R
    side = np.where(off_axis > 1e-15, d[1:] / np.where(off_axis > 1e-15, off_axis, 1.0), [[1.0], [0.0]])
    if plan.sail["law"] == "cone":  # the attitude is the thrust direction: invert Eq. (44)
        psi = angle
        alpha = sail_angle_from_thrust_angle(np.clip(psi, 0.0, 0.5 * math.pi))
        reachable = np.isfinite(alpha)
    else:  # the attitude is the sail normal
        alpha = angle
        psi = np.asarray(cs.planar_thrust_angle_rad(alpha))
        reachable = alpha < 0.5 * math.pi
    a_geom = np.where(reachable, alpha, FLAT_SAIL_MAX_SAIL_ANGLE_RAD if plan.sail["law"] == "cone" else angle)
    spin_axis = np.vstack([np.cos(a_geom), np.sin(a_geom) * side[0], np.sin(a_geom) * side[1]])
    return alpha, psi, reachable, spin_axis


def _interval_angle_rate(vectors: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Angle between consecutive unit vectors over the time between them, rad/s (n - 1 values)."""
    a, b = vectors[:, :-1], vectors[:, 1:]
    ang = np.arctan2(np.linalg.norm(np.cross(a, b, axis=0), axis=0), np.sum(a * b, axis=0))
    return ang / np.diff(t)


def _at_points(interval_values: np.ndarray) -> np.ndarray:
    """Per point: the larger value of its two neighbouring intervals."""
    if interval_values.size == 0:
        return np.zeros(1)
    padded = np.concatenate([[interval_values[0]], interval_values, [interval_values[-1]]])
    return np.maximum(padded[:-1], padded[1:])


def check_plan(plan: NavigationPlan, sail: SpinningSail, force_ratio_k: float | None = None) -> PlanAttitudeCheck:
    """Check the attitude history a plan demands against what ``sail`` can do (module docstring).

    Parameters
    ----------
    plan
        A NavigationPlan (cone model: the controls are the thrust direction; flat, shaped, coned:
        the sail normal), in the RTN frame of its nominal trajectory.
    sail
        The spinning sail that flies it: tethers, length, sigma, spin rate and inertia (for the
        turning rate) and the force ratio k of T&J 2017 Eq. (22) (for the modulation cost). For a
        realistic check its axial inertia should be at least
        :attr:`~esail_opt.control.attitude.SpinningSail.tether_axial_inertia_kg_m2`.
    force_ratio_k
        Force ratio k at 1 au for the modulation cost (default: ``sail.force_ratio_k``); it scales
        as 1 / r (sigma of Bassetto Eq. 4 at a fixed spin rate).
    """
    t, u = _control_points(plan)
    alpha, psi, reachable, axis_rtn = _commanded_attitude(plan, u)
    basis, r_m = _rtn_basis(plan, t)
    axis_inertial = np.einsum("ijn,in->jn", basis, axis_rtn)
    to_deg_day = math.degrees(1.0) * DAY_S
    demanded = _at_points(_interval_angle_rate(axis_inertial, t)) * to_deg_day
    frame = _at_points(_interval_angle_rate(basis[0], t)) * to_deg_day
    pitch_rate = _at_points(np.abs(np.diff(np.where(reachable, alpha, np.nan))) / np.diff(t)) * to_deg_day
    alpha_eval = np.where(reachable, alpha, 0.0)
    avail = available_turn_rate_rad_s(sail, alpha_eval, r_m, force_ratio_k)
    available = np.where(reachable, avail["rate_rad_s"] * to_deg_day, np.nan)
    amplitude = np.where(reachable, avail["amplitude"], np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = np.where(demanded > 0.0, available / demanded, np.inf)
    margin = np.where(reachable, margin, 0.0)
    worst = int(np.argmin(margin))
    flyable = bool(np.all(reachable) and np.all(amplitude <= _MAX_AMPLITUDE) and margin[worst] >= 1.0)
    return PlanAttitudeCheck(
        time_s=t, sail_angle_deg=np.degrees(np.where(reachable, alpha, np.nan)),
        thrust_angle_deg=np.degrees(psi), reachable=reachable, amplitude=amplitude,
        efficiency=1.0 - amplitude, pitch_rate_deg_day=pitch_rate, frame_rate_deg_day=frame,
        demanded_rate_deg_day=demanded, available_rate_deg_day=available, margin=margin,
        flyable=flyable, worst_margin=float(margin[worst]), worst_time_s=float(t[worst]),
    )
