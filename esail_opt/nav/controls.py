"""A plan's controls in one place: the interpolation rule of its transcription and its thrust mapping.

The replay (:mod:`esail_opt.nav.propagate`), the ensemble flights (:mod:`esail_opt.nav.flight`), the
guidance and the figures all read a plan's commands through this module:

* :func:`segment_grid`: the transcription's :class:`~esail_opt.ocp.transcription.Grid` of a thrust
  segment (its mesh nodes, control points, which control points each mesh segment interpolates and
  the weights, exactly as the transcription defines them, on numbers or CasADi symbols);
* :func:`interpolation_weights` and :func:`mesh_point_slice`: one mesh segment's weights and columns;
* :func:`controls_at`: the interpolated control vectors at given times (numeric);
* :func:`plan_thrust`: the physics layer's :class:`~esail_opt.physics.sail_thrust.SailThrust` of the
  plan's sail and control layout; :meth:`SailThrust.admissible` turns an interpolated control into
  the one flown (unit normal, saturated throttle).
"""

from __future__ import annotations

import numpy as np

from esail_opt.errors import PlanError
from esail_opt.nav.plan import NavigationPlan, PlanSegment
from esail_opt.ocp.transcription import Grid, make_transcription
from esail_opt.physics.laws import law_info
from esail_opt.physics.sail_thrust import SailThrust


def law_from_plan(plan: NavigationPlan):
    """The thrust-vector law object described by ``plan.sail``."""
    params = {k: v for k, v in plan.sail.items() if k != "law"}
    try:
        return law_info(plan.sail["law"]).law_class(**params)
    except (KeyError, TypeError) as exc:
        raise PlanError(
            f"plan: field 'sail' has parameters {sorted(params)} that do not fit law {plan.sail['law']!r}: {exc}"
        ) from exc


def plan_thrust(plan: NavigationPlan) -> SailThrust:
    """The control-to-acceleration mapping of ``plan`` (its law and its control layout)."""
    return SailThrust(law_from_plan(plan), 2 if plan.planar else 3, "throttle" in plan.control_layout)


def segment_transcription(segment: PlanSegment):
    """The transcription whose interpolation rule a thrust segment names."""
    return make_transcription(segment.interpolation, segment.radau_degree or 3)


def segment_grid(segment: PlanSegment) -> Grid:
    """The grid of a thrust segment: its mesh with the control points of its transcription."""
    return segment_transcription(segment).grid(np.asarray(segment.mesh, dtype=float))


def interpolation_weights(segment: PlanSegment, s):
    """Weights of one mesh segment's control points at local time s in [0, 1] (numbers or symbols)."""
    return segment_transcription(segment).control_weights(s)


def mesh_point_slice(segment: PlanSegment, k: int) -> slice:
    """The columns of ``segment.controls`` that belong to mesh segment k."""
    return segment_transcription(segment).control_slice(k)


def controls_at(plan: NavigationPlan, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Interpolated control vectors (n_controls, n) and a thrust flag (n,) at times t_s (within the plan).

    Coasts give zero controls and a False flag. The controls follow the transcription's interpolant,
    the same rule the replay flies; they are not yet made admissible (see :meth:`SailThrust.admissible`).
    """
    t_s = np.asarray(t_s, dtype=float)
    if np.any(t_s < -1e-9) or np.any(t_s > plan.t_end_s * (1 + 1e-12)):
        raise PlanError("plan: controls requested outside the plan's span; a plan is never extrapolated")
    u = np.zeros((len(plan.control_layout), t_s.size))
    on = np.zeros(t_s.size, dtype=bool)
    for seg in plan.segments:
        mask = (t_s >= seg.t_start_s) & (t_s <= seg.t_end_s)
        if seg.kind != "thrust" or not mask.any():
            continue
        on |= mask
        idx = np.flatnonzero(mask)
        tau = (t_s[idx] - seg.t_start_s) / seg.duration_s
        u[:, idx] = segment_grid(seg).interpolate_controls(np.asarray(seg.controls, dtype=float), tau)
    return u, on


def throttle_cone_clock(
    plan: NavigationPlan, u: np.ndarray, on: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The controls of :func:`controls_at` as a user reads them: throttle, cone and clock angles (deg).

    The direction is the thrust fraction w (cone law) or the sail normal (sail laws) in the RTN
    frame: the cone angle is its angle from the Sun-spacecraft line R (0 to 180 deg), the clock
    angle its direction about that line, measured from the transverse axis T (the direction of
    flight) toward the orbit normal N (-180 to 180 deg; 0 or 180 in a planar plan). The throttle is
    ``|w|`` (cone law) or the plan's throttle row (1 where a sail law's plan has none). Coasts give
    a throttle of 0 and NaN angles.
    """
    rows = {name: i for i, name in enumerate(plan.control_layout)}
    prefix = "w_" if "w_R" in rows else "n_"
    r, t = u[rows[prefix + "R"]], u[rows[prefix + "T"]]
    n = u[rows[prefix + "N"]] if prefix + "N" in rows else np.zeros_like(r)
    size = np.sqrt(r * r + t * t + n * n)
    if prefix == "w_":
        throttle = np.minimum(size, 1.0)
    else:
        throttle = u[rows["throttle"]] if "throttle" in rows else np.ones_like(r)
    throttle = np.where(on, np.clip(throttle, 0.0, 1.0), 0.0)
    pointed = on & (size > 1e-9)
    cone = np.where(pointed, np.degrees(np.arctan2(np.hypot(t, n), r)), np.nan)
    clock = np.where(pointed, np.degrees(np.arctan2(n, t)), np.nan)
    return throttle, cone, clock
