"""Validating propagator: replay a NavigationPlan with integrators independent of the collocation.

The plan is flown in Cartesian heliocentric coordinates (whatever the optimizer's coordinates
were) with the same thrust-vector law from the physics layer, segment by segment and mesh segment
by mesh segment, so that every switching time and every kink of the control interpolant is hit
exactly. Two integrators are offered:

* ``"cvodes"`` (default): CasADi's CVODES (BDF/Adams with error control), the control interpolant
  compiled into the right-hand side as a polynomial in the segment's normalized time;
* ``"dop853"``: scipy's explicit Runge-Kutta 8(5,3), for an independent check.

Tolerances are in canonical units: CVODES (Adams, non-stiff) at 1e-14, DOP853 at 1e-12; on a 100-day
Kepler arc they are 2 cm and 0.3 m from the analytic solution. A control is never extrapolated:
asking for a time beyond the plan's end raises PlanError.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, cartesian_rhs
from esail_opt.astro.sail_dynamics import sail_rhs
from esail_opt.errors import PlanError
from esail_opt.nav.controls import interpolation_weights, mesh_point_slice, plan_thrust
from esail_opt.nav.plan import MIN_RADIUS_M, NavigationPlan
from esail_opt.nav.target import measure_miss
from esail_opt.ocp.transcription import mesh_nodes
from esail_opt.physics.sail_thrust import SailThrust

TOL = 1e-12  # scipy DOP853
CVODES_TOL = 1e-14
DENSE_GRID = [0.25, 0.5, 0.75, 1.0]  # output points per mesh segment (the last is its end)
COAST_PIECE_S = 5 * 86400.0  # coasts are flown in pieces of at most this length, for dense output


@dataclass
class _Integrators:
    thrust: dict
    coast: ca.Function


def _build_integrators(plan: NavigationPlan) -> _Integrators:
    """CVODES integrators over one mesh segment in local time s in [0, 1].

    Parameters p = (h, span, controls): h is the mesh segment's duration (TU), span in (0, 1] the
    fraction of it to fly (dx/ds = span h f(x, u(span s))), and controls the segment's control
    points, interpolated exactly as the transcription does.
    """
    sail_thrust = plan_thrust(plan)
    x = ca.SX.sym("x", 6)
    s = ca.SX.sym("s")
    h = ca.SX.sym("h")
    span = ca.SX.sym("span")
    opts: dict[str, Any] = {
        "abstol": CVODES_TOL,
        "reltol": CVODES_TOL,
        "max_num_steps": 200000,
        "linear_multistep_method": "adams",
    }
    coast = ca.integrator(
        "coast",
        "cvodes",
        {"x": x, "p": ca.vertcat(h, span), "t": s, "ode": span * h * cartesian_rhs(x, ca.DM.zeros(3))},
        0.0,
        DENSE_GRID,
        opts,
    )
    thrust = {}
    nu = len(plan.control_layout)
    for seg in plan.segments:
        key = (seg.interpolation, seg.radau_degree)
        if seg.kind != "thrust" or key in thrust:
            continue
        basis = interpolation_weights(seg, span * s)
        c = ca.SX.sym("c", nu, len(basis))
        u = sail_thrust.admissible(sum(c[:, j] * basis[j] for j in range(len(basis))))
        dae = {"x": x, "p": ca.vertcat(h, span, ca.vec(c)), "t": s, "ode": span * h * sail_rhs(sail_thrust, x, u)[0]}
        thrust[key] = ca.integrator("thrust", "cvodes", dae, 0.0, DENSE_GRID, opts)
    return _Integrators(thrust, coast)


@dataclass
class ReplayResult:
    """A replayed plan: states at every mesh boundary, the arrival miss, the deviation from nominal."""

    times_s: np.ndarray
    states: np.ndarray  # (6, n) SI
    miss_position_km: float
    miss_velocity_m_s: float
    max_deviation_km: float
    replay_seconds: float
    integrator: str
    dense_times_s: np.ndarray | None = None
    dense_states: np.ndarray | None = None

    @property
    def tf_days(self) -> float:
        return float(self.times_s[-1] / 86400.0)

    arrival_time_error_days: float | None = None
    miss: Any = None  # the ArrivalMiss of the target's endpoint kind (esail_opt.ocp.endpoints.base)

    def summary(self) -> dict:
        out = {
            "miss_position_km": self.miss_position_km,
            "miss_velocity_m_s": self.miss_velocity_m_s,
            "max_deviation_from_nominal_km": self.max_deviation_km,
            "tf_days": self.tf_days,
            "replay_seconds": self.replay_seconds,
            "integrator": self.integrator,
            "points": int(self.times_s.size),
        }
        if self.arrival_time_error_days is not None:
            out["arrival_time_error_days"] = self.arrival_time_error_days
        if self.miss is not None:
            out.update(self.miss.extra)
        return out


def _to_canonical(x_si: np.ndarray) -> np.ndarray:
    return np.concatenate([x_si[:3] / CANONICAL.length_m, x_si[3:] / CANONICAL.speed_m_s])


def _to_si(x: np.ndarray) -> np.ndarray:
    return np.concatenate([x[:3] * CANONICAL.length_m, x[3:] * CANONICAL.speed_m_s])


def replay(
    plan: NavigationPlan,
    integrator: str = "cvodes",
    until_s: float | None = None,
    initial_state: np.ndarray | None = None,
) -> ReplayResult:
    """Fly ``plan`` from its departure state (or ``initial_state``) to its end (or ``until_s``).

    Returns the states at every switching time and mesh boundary (and, with CVODES, at a few points
    inside each: ``dense_*``), the arrival miss against the target and the largest distance from the
    plan's nominal states at the common times.
    """
    x_start = _check_replay_inputs(plan, integrator, until_s, initial_state)
    t_stop = plan.t_end_s if until_s is None else float(until_s)
    t_wall = time.perf_counter()
    x = _to_canonical(x_start)
    times, states = [0.0], [x]
    dense_t, dense_x = [0.0], [x]
    tu = CANONICAL.time_s
    thrust = plan_thrust(plan)
    integ = _build_integrators(plan) if integrator == "cvodes" else None
    for i_seg, seg in enumerate(plan.segments):
        if seg.t_start_s >= t_stop:
            break
        if seg.kind == "thrust":
            mesh = np.asarray(seg.mesh, dtype=float)
        else:
            pieces = max(1, int(np.ceil(seg.duration_s / COAST_PIECE_S)))
            mesh = np.full(pieces, 1.0 / pieces)
        nodes = seg.t_start_s + seg.duration_s * mesh_nodes(mesh)
        nodes[-1] = seg.t_end_s
        for k in range(len(mesh)):
            a, b = nodes[k], min(nodes[k + 1], t_stop)
            if b <= a:
                break
            frac = (b - a) / (nodes[k + 1] - nodes[k])
            h = (nodes[k + 1] - nodes[k]) / tu
            try:
                grid = _step(thrust, integ, integrator, seg, k, x, h, frac)
            except RuntimeError as exc:  # CVODES: too much work, error test failures, a bad right-hand side
                raise PlanError(
                    f"plan: the {integrator} replay failed in segments[{i_seg}] (mesh segment {k}, "
                    f"t = {a:g} s to {b:g} s): {_first_line(exc)}"
                ) from exc
            if not np.all(np.isfinite(grid)):
                raise PlanError(
                    f"plan: the {integrator} replay of segments[{i_seg}] (mesh segment {k}, t = {a:g} s "
                    f"to {b:g} s) gave a state that is not finite; the plan cannot be flown"
                )
            x = grid[:, -1]
            dense_t.extend(a + (b - a) * np.asarray(DENSE_GRID if grid.shape[1] > 1 else [1.0]))
            dense_x.extend(grid.T)
            times.append(b)
            states.append(x)
            if b >= t_stop:
                break
    times_s = np.array(times)
    states_si = np.column_stack([_to_si(s) for s in states])
    miss = measure_miss(plan.target, plan.epoch_jd, times_s[-1], states_si[:, -1])
    dense = np.column_stack([_to_si(v) for v in dense_x])
    return ReplayResult(
        times_s,
        states_si,
        miss.position_m / 1e3,
        miss.velocity_m_s,
        _deviation_km(plan, times_s, states_si),
        time.perf_counter() - t_wall,
        integrator,
        np.array(dense_t),
        dense,
        miss.time_days,
        miss,
    )


def _step(thrust: SailThrust, integ, integrator, seg, k, x, h, frac):
    """Fly mesh segment k of ``seg`` (duration h TU) over the fraction ``frac`` of it."""
    c = None if seg.kind == "coast" else np.asarray(seg.controls, dtype=float)[:, mesh_point_slice(seg, k)]
    if integrator == "cvodes":
        if c is None:
            out = integ.coast(x0=x, p=[h, frac])
        else:
            out = integ.thrust[(seg.interpolation, seg.radau_degree)](
                x0=x, p=np.concatenate([[h, frac], c.ravel(order="F")])
            )
        return np.array(out["xf"])
    if c is None:
        rhs = lambda s, y: h * cartesian_rhs(y, np.zeros(3))
    else:

        def rhs(s, y):
            u = thrust.admissible(c @ np.array(interpolation_weights(seg, s)))
            return h * sail_rhs(thrust, y, u)[0]

    from scipy.integrate import solve_ivp  # imported where used: scipy is slow to import

    sol = solve_ivp(rhs, (0.0, frac), x, method="DOP853", rtol=TOL, atol=TOL)
    if not sol.success:
        raise RuntimeError(f"DOP853: {sol.message}")
    return sol.y[:, -1:]


def _first_line(exc: Exception) -> str:
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    return (lines[-1] if lines else type(exc).__name__)[:300]


def _check_replay_inputs(plan, integrator, until_s, initial_state) -> np.ndarray:
    """Validate the replay's arguments (the plan validated itself); return the start state (SI)."""
    if not isinstance(plan, NavigationPlan):
        raise PlanError(f"plan: replay needs a NavigationPlan, got {type(plan).__name__}")
    if integrator not in ("cvodes", "dop853"):
        raise PlanError(f"plan: integrator = {integrator!r} is invalid; allowed: cvodes, dop853")
    if until_s is not None:
        if (
            isinstance(until_s, bool)
            or not isinstance(until_s, (int, float, np.integer, np.floating))
            or not np.isfinite(until_s)
            or until_s < 0
        ):
            raise PlanError(f"plan: until_s = {until_s!r} is invalid; a finite time >= 0 s within the plan")
        if until_s > plan.t_end_s * (1 + 1e-12):
            raise PlanError(
                f"plan: replay until t = {until_s:g} s is beyond the plan's end {plan.t_end_s:g} s; "
                "a plan's controls are never extrapolated"
            )
    if initial_state is None:
        return np.asarray(plan.departure_state, dtype=float)
    try:
        x0 = np.asarray(initial_state, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PlanError(f"plan: initial_state = {initial_state!r:.80} is invalid; six finite numbers (m, m/s)") from exc
    if x0.shape != (6,) or not np.all(np.isfinite(x0)) or np.linalg.norm(x0[:3]) < MIN_RADIUS_M:
        raise PlanError(
            f"plan: initial_state = {x0.tolist()!r:.120} is invalid; six finite numbers (m, m/s) "
            f"at least {MIN_RADIUS_M:g} m (0.01 au) from the Sun"
        )
    return x0


def _deviation_km(plan: NavigationPlan, times_s: np.ndarray, states: np.ndarray) -> float:
    nt, ns = plan.nominal()
    dev = 0.0
    for i, t in enumerate(times_s):
        j = np.searchsorted(nt, t)
        for jj in (j - 1, j):
            if 0 <= jj < nt.size and abs(nt[jj] - t) < 1e-6 * max(1.0, t):
                dev = max(dev, float(np.linalg.norm(states[:3, i] - ns[:3, jj])))
    return dev / 1e3
