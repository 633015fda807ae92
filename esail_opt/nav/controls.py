"""A plan's controls in one place: the interpolation rule of its transcription and its thrust mapping.

The replay (:mod:`esail_opt.nav.propagate`), the ensemble flights (:mod:`esail_opt.nav.flight`), the
re-planner and the figures all read a plan's commands through this module:

* :func:`interpolation_weights` and :func:`mesh_point_slice`: the control interpolant of one mesh
  segment, exactly as the transcription defines it (Hermite-Simpson: the quadratic through the
  segment's three points; Radau: the Lagrange polynomial through its collocation points), on
  numbers or CasADi symbols;
* :func:`controls_at`: the interpolated control vectors at given times (numeric);
* :func:`plan_thrust`: the physics layer's :class:`~esail_opt.physics.sail_thrust.SailThrust` of the
  plan's sail and control layout; :meth:`SailThrust.admissible` turns an interpolated control into
  the one flown (unit normal, saturated throttle).
"""

from __future__ import annotations

import numpy as np

from esail_opt.errors import PlanError
from esail_opt.nav.plan import NavigationPlan, PlanSegment
from esail_opt.ocp.transcription import Radau
from esail_opt.physics.sail_thrust import SailThrust
from esail_opt.physics.vectoring import LAWS


def law_from_plan(plan: NavigationPlan):
    """The thrust-vector law object described by ``plan.sail``."""
    params = {k: v for k, v in plan.sail.items() if k != "law"}
    try:
        return LAWS[plan.sail["law"]](**params)
    except TypeError as exc:
        raise PlanError(f"plan: field 'sail' has parameters {sorted(params)} that do not fit law {plan.sail['law']!r}: {exc}") from exc


def plan_thrust(plan: NavigationPlan) -> SailThrust:
    """The control-to-acceleration mapping of ``plan`` (its law and its control layout)."""
    return SailThrust(law_from_plan(plan), 2 if plan.planar else 3, "throttle" in plan.control_layout)


def interpolation_weights(segment: PlanSegment, s):
    """Weights of one mesh segment's control points at local time s in [0, 1] (numbers or symbols)."""
    if segment.interpolation == "hermite_simpson":
        return [(2 * s - 1) * (s - 1), 4 * s * (1 - s), s * (2 * s - 1)]
    pts = Radau(segment.radau_degree).tau
    d = len(pts)
    out = []
    for j in range(d):
        w = 1.0
        for m in range(d):
            if m != j:
                w = w * (s - pts[m]) / (pts[j] - pts[m])
        out.append(w)
    return out


def mesh_point_slice(segment: PlanSegment, k: int) -> slice:
    """The columns of ``segment.controls`` that belong to mesh segment k."""
    if segment.interpolation == "hermite_simpson":
        return slice(2 * k, 2 * k + 3)
    d = segment.radau_degree
    return slice(k * d, (k + 1) * d)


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
        mesh = np.asarray(seg.mesh)
        nodes = np.concatenate([[0.0], np.cumsum(mesh)])
        nodes[-1] = 1.0
        idx = np.flatnonzero(mask)
        tau = (t_s[idx] - seg.t_start_s) / seg.duration_s
        side = "right" if seg.interpolation == "hermite_simpson" else "left"
        k = np.clip(np.searchsorted(nodes, tau, side=side) - 1, 0, len(mesh) - 1)
        c = np.asarray(seg.controls, dtype=float)
        for kk in np.unique(k):
            sel = k == kk
            s = (tau[sel] - nodes[kk]) / mesh[kk]
            u[:, idx[sel]] = c[:, mesh_point_slice(seg, int(kk))] @ np.vstack(interpolation_weights(seg, s))
    return u, on
