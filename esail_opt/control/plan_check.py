"""What a navigation plan's attitude history costs a real spinning E-sail, and whether it can fly it.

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

The modulation models and the available turning rate are in :mod:`esail_opt.control.modulation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.control.modulation import (
    FLAT_SAIL_MAX_SAIL_ANGLE_RAD,
    MAX_AMPLITUDE,
    available_turn_rate_rad_s,
    sail_angle_from_thrust_angle,
)
from esail_opt.control.spinning_sail import SpinningSail
from esail_opt.errors import PlanError
from esail_opt.nav.plan import NavigationPlan
from esail_opt.physics import coned_sail as cs
from esail_opt.units import DAY_S

__all__ = ["PlanAttitudeCheck", "check_plan"]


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
    from esail_opt.physics.laws import law_info

    thrust_vector = law_info(plan.sail["law"]).is_thrust_vector
    if thrust_vector:  # the attitude is the thrust direction: invert Eq. (44)
        psi = angle
        alpha = sail_angle_from_thrust_angle(np.clip(psi, 0.0, 0.5 * math.pi))
        reachable = np.isfinite(alpha)
    else:  # the attitude is the sail normal
        alpha = angle
        psi = np.asarray(cs.planar_thrust_angle_rad(alpha))
        reachable = alpha < 0.5 * math.pi
    a_geom = np.where(reachable, alpha, FLAT_SAIL_MAX_SAIL_ANGLE_RAD if thrust_vector else angle)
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
    flyable = bool(np.all(reachable) and np.all(amplitude <= MAX_AMPLITUDE) and margin[worst] >= 1.0)
    return PlanAttitudeCheck(
        time_s=t,
        sail_angle_deg=np.degrees(np.where(reachable, alpha, np.nan)),
        thrust_angle_deg=np.degrees(psi),
        reachable=reachable,
        amplitude=amplitude,
        efficiency=1.0 - amplitude,
        pitch_rate_deg_day=pitch_rate,
        frame_rate_deg_day=frame,
        demanded_rate_deg_day=demanded,
        available_rate_deg_day=available,
        margin=margin,
        flyable=flyable,
        worst_margin=float(margin[worst]),
        worst_time_s=float(t[worst]),
    )
