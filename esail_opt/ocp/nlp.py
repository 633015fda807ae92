"""Assemble the multi-phase collocation NLP and solve it with IPOPT.

Decision vector: [phase durations (P), departure time (when free), then per phase vec(X), vec(U)].
Phases are linked by state continuity; a phase is "relaxed" (throttle free in [0, 1], used to find
the thrust/coast structure), "thrust" (full throttle) or "coast" (no thrust: a Kepler arc).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import SolveError
from esail_opt.ocp.boundary import Endpoint, arrival_constraint, departure_constraint
from esail_opt.ocp.guess import Guess
from esail_opt.ocp.ipopt_options import stdout_to_stderr
from esail_opt.ocp.model import TransferModel
from esail_opt.ocp.transcription import PhaseVariables


@dataclass
class PhaseSpec:
    kind: str  # "relaxed" | "thrust" | "coast"
    mesh: np.ndarray  # segment fractions summing to 1
    duration_guess: float  # TU

    @property
    def coasting_relaxed(self) -> bool:
        return self.kind == "relaxed"


@dataclass
class PhaseResult:
    kind: str
    mesh: np.ndarray
    t_start: float  # TU after departure
    duration: float  # TU
    state_tau: np.ndarray
    control_tau: np.ndarray
    states: np.ndarray  # (nx, n) canonical
    controls: np.ndarray  # (nu, m)

    @property
    def state_times(self) -> np.ndarray:
        return self.t_start + self.duration * self.state_tau

    @property
    def control_times(self) -> np.ndarray:
        return self.t_start + self.duration * self.control_tau


@dataclass
class NlpResult:
    phases: list[PhaseResult]
    t_dep: float
    status: str
    success: bool
    iterations: int
    solve_seconds: float
    build_seconds: float
    max_violation: float
    stats: dict = field(default_factory=dict)


IPOPT_HINTS = {
    "Infeasible_Problem_Detected": "the transfer may be impossible with this sail within solver.max_tf_days "
    "(raise the acceleration, the cone angle or max_tf_days)",
    "Maximum_Iterations_Exceeded": "raise solver.max_iter, or refine the guess (more segments, a warm start)",
    "Restoration_Failed": "IPOPT could not reduce the infeasibility: try another transcription or more segments",
    "Search_Direction_Becomes_Too_Small": "the problem may be badly scaled or nearly infeasible",
    "Invalid_Option": "IPOPT refused an option: is the solver.linear_solver (or solver.ipopt.linear_solver) installed? "
    "mumps always is",
    "Maximum_WallTime_Exceeded": "raise solver.ipopt.max_wall_time",
    "Maximum_CpuTime_Exceeded": "raise solver.ipopt.max_cpu_time",
}


def ipopt_options(model: TransferModel) -> dict:
    s = model.problem.solver
    opts = {
        "print_level": s.print_level,
        "sb": "yes",
        "tol": s.tol,
        "max_iter": s.max_iter,
        "linear_solver": s.linear_solver,
        "mu_strategy": "adaptive",
    }
    opts.update(s.ipopt)  # validated by the problem (esail_opt.ocp.ipopt_options)
    return opts


def solve_phases(
    model: TransferModel,
    transcription,
    phases: list[PhaseSpec],
    departure: Endpoint,
    arrival: Endpoint,
    guess: Guess,
    free_departure_window: float = 0.0,
    warm: bool = False,
) -> NlpResult:
    """Build and solve the NLP of ``phases``; raises SolveError when IPOPT does not converge.

    ``warm``: the guess is a converged solution (of another mesh), so IPOPT starts with a small
    barrier parameter instead of pushing the point far into the interior.
    """
    t_build = time.perf_counter()
    nx = model.nx
    tf_max = model.problem.solver.max_tf_days / CANONICAL.time_days
    r_min = model.problem.path.min_sun_distance_au
    durations = ca.SX.sym("T", len(phases))
    t_dep = ca.SX.sym("t_dep", 1 if free_departure_window > 0 else 0)
    t_dep_expr = t_dep[0] if free_departure_window > 0 else guess.t_dep

    w, w0, lbw, ubw = [durations], [], [], []
    g, lbg, ubg = [], [], []
    for p in phases:
        w0.append(p.duration_guess)
        lbw.append(0.0 if p.kind != "relaxed" else 1e-3)
        ubw.append(tf_max)
    if free_departure_window > 0:
        w.append(t_dep)
        w0.append(guess.t_dep)
        lbw.append(0.0)
        ubw.append(free_departure_window)

    layouts: list[PhaseVariables] = []
    t_start_guess = 0.0
    prev_end = None
    x_lb, x_ub = _state_bounds(model)
    for i, p in enumerate(phases):
        coast = p.kind == "coast"
        f = model.dynamics(p.coasting_relaxed, coast=coast)
        nu = 0 if coast else model.nu(p.coasting_relaxed)
        pv = transcription.transcribe(f, nx, nu, durations[i], p.mesh, f"p{i}")
        layouts.append(pv)
        xs_t = t_start_guess + p.duration_guess * pv.state_tau
        us_t = t_start_guess + p.duration_guess * pv.control_tau
        x_guess = guess.at(xs_t, "x")
        w.append(ca.vec(pv.states))
        w0.extend(np.asarray(x_guess).ravel(order="F"))
        lbw.extend(np.tile(x_lb, pv.states.shape[1]))
        ubw.extend(np.tile(x_ub, pv.states.shape[1]))
        if nu:
            u_guess = _controls_for(model, p, guess.at(us_t, "u"))
            u_lb, u_ub = model.control_bounds(p.coasting_relaxed)
            w.append(ca.vec(pv.controls))
            w0.extend(u_guess.ravel(order="F"))
            lbw.extend(np.tile(u_lb, pv.controls.shape[1]))
            ubw.extend(np.tile(u_ub, pv.controls.shape[1]))
            path, plb, pub = model.control_constraints(p.coasting_relaxed, thrusting=True)
            m = pv.controls.shape[1]
            g.append(ca.vec(path.map(m)(pv.controls)))
            lbg.extend(np.tile(plb, m))
            ubg.extend(np.tile(pub, m))
        g.append(pv.defects)
        lbg.extend([0.0] * pv.defects.shape[0])
        ubg.extend([0.0] * pv.defects.shape[0])
        if r_min > 0 and not model.planar:
            xs = ca.SX.sym("xs", nx)
            dist = ca.Function("r", [xs], [model.sun_distance(xs)]).map(pv.states.shape[1])
            g.append(dist(pv.states).T)
            lbg.extend([r_min] * pv.states.shape[1])
            ubg.extend([ca.inf] * pv.states.shape[1])
        if prev_end is not None:
            g.append(pv.states[:, 0] - prev_end)
            lbg.extend([0.0] * nx)
            ubg.extend([0.0] * nx)
        prev_end = pv.states[:, -1]
        t_start_guess += p.duration_guess
    tf = ca.sum1(durations)
    dep = departure_constraint(departure, layouts[0].states[:, 0], t_dep_expr, model.to_cartesian)
    arr = arrival_constraint(arrival, layouts[-1].states[:, -1], t_dep_expr + tf, model.to_cartesian)
    for c in (dep, arr):
        g.append(c)
        lbg.extend([0.0] * c.shape[0])
        ubg.extend([0.0] * c.shape[0])
    g.append(tf)
    lbg.append(1e-3)
    ubg.append(tf_max)

    nlp = {"x": ca.vertcat(*w), "f": tf, "g": ca.vertcat(*g)}
    options = ipopt_options(model)
    if warm:
        options = {"mu_init": 1e-6, "warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
                   "warm_start_mult_bound_push": 1e-9, **options}
    solver = ca.nlpsol("transfer", "ipopt", nlp, {"ipopt": options, "print_time": False})
    build_seconds = time.perf_counter() - t_build
    t0 = time.perf_counter()
    with stdout_to_stderr(options.get("print_level", 0) > 0):  # IPOPT's printing never reaches stdout
        sol = solver(x0=ca.DM(w0), lbx=ca.DM(lbw), ubx=ca.DM(ubw), lbg=ca.DM(lbg), ubg=ca.DM(ubg))
    solve_seconds = time.perf_counter() - t0
    stats = solver.stats()
    status = stats.get("return_status", "unknown")
    z = np.array(sol["x"]).ravel()
    gv = np.array(sol["g"]).ravel()
    violation = float(max(np.max(np.maximum(np.array(lbg) - gv, 0.0)), np.max(np.maximum(gv - np.array(ubg), 0.0))))
    if not stats.get("success", False):
        hint = IPOPT_HINTS.get(status, "try more segments, the other transcription, or a warm start")
        if status == "Invalid_Option":  # IPOPT did not start: its statistics are not set
            raise SolveError(f"{model.problem.source}: IPOPT did not start (status {status}); hint: {hint}")
        raise SolveError(
            f"{model.problem.source}: IPOPT did not converge (status {status}, {stats.get('iter_count', 0)} "
            f"iterations, constraint violation {violation:.2e}); hint: {hint}",
        )
    return NlpResult(
        phases=_unpack(z, phases, layouts, model, free_departure_window > 0),
        t_dep=float(z[len(phases)]) if free_departure_window > 0 else guess.t_dep,
        status=status,
        success=True,
        iterations=int(stats.get("iter_count", 0)),
        solve_seconds=solve_seconds,
        build_seconds=build_seconds,
        max_violation=violation,
        stats={k: stats[k] for k in ("return_status", "iter_count") if k in stats},
    )


def _state_bounds(model: TransferModel) -> tuple[np.ndarray, np.ndarray]:
    big = 1e3
    if model.planar:
        r_min = max(model.problem.path.min_sun_distance_au, 0.02)
        return np.array([r_min, -big, -big, -big]), np.array([big, big, big, big])
    if model.coordinates == "mee":  # p > 0, bound orbits of moderate eccentricity and inclination
        return np.array([0.01, -0.99, -0.99, -3.0, -3.0, -big]), np.array([big, 0.99, 0.99, 3.0, 3.0, big])
    return np.full(6, -big), np.full(6, big)


def _controls_for(model: TransferModel, p: PhaseSpec, u_guess: np.ndarray) -> np.ndarray:
    """Adapt a control guess to a phase's control layout (normalize for full-throttle phases)."""
    n = model.n_attitude
    att = u_guess[:n]
    if p.kind == "thrust" or not model.is_cone:
        norm = np.linalg.norm(att, axis=0)
        att = att / np.where(norm > 1e-9, norm, 1.0)
        att[0, norm <= 1e-9] = 1.0
    if p.coasting_relaxed and not model.is_cone:
        thr = u_guess[n] if u_guess.shape[0] > n else np.ones(att.shape[1])
        return np.vstack([att, thr])
    return att


def _unpack(z, phases, layouts, model, has_t_dep) -> list[PhaseResult]:
    out = []
    k = len(phases) + (1 if has_t_dep else 0)
    t = 0.0
    for i, (p, pv) in enumerate(zip(phases, layouts)):
        nxs = pv.states.numel()
        xs = z[k:k + nxs].reshape(pv.states.shape, order="F")
        k += nxs
        nus = pv.controls.numel()
        us = z[k:k + nus].reshape(pv.controls.shape, order="F") if nus else np.zeros((0, len(pv.control_tau)))
        k += nus
        dur = float(z[i])
        out.append(PhaseResult(p.kind, p.mesh, t, dur, pv.state_tau, pv.control_tau, xs, us))
        t += dur
    return out
