"""Assemble the multi-phase collocation NLP, build its IPOPT solver once per structure, and solve it.

Decision vector: [phase durations (P), departure time (when free), then per phase vec(X), vec(U)].
Phases are linked by state continuity; a phase is "relaxed" (throttle free in [0, 1], used to find
the thrust/coast structure), "thrust" (full throttle) or "coast" (no thrust: a Kepler arc).

Parameter vector: [thrust scale (the problem's a_c over the built law's), fixed departure time,
epoch shift (TU from the built ephemeris epoch), departure data, arrival data, (tan^2, cos) of the
cone limit, then each phase's mesh fractions]. Solvers are kept by :func:`structure_key` (phase
kinds and segment counts, law, transcription, endpoint kinds and bodies, options), so refinement
rounds, continuation, re-planning and sweeps re-solve a built solver with new numbers.
"""

from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import SolveError
from esail_opt.ocp.boundary import Endpoint, arrival_constraint, departure_constraint
from esail_opt.ocp.guess import Guess
from esail_opt.ocp.ipopt_options import stdout_to_stderr
from esail_opt.ocp.model import TransferModel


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
    multipliers: tuple | None = None  # (lam_x, lam_g) of the solution, for a warm start of the duals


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


def ipopt_options(model: TransferModel, mode: str = "cold") -> dict:
    """IPOPT's options: ours, then those of a warm start (``mode``), then the problem's own."""
    s = model.problem.solver
    opts = {
        "print_level": s.print_level,
        "sb": "yes",
        "tol": s.tol,
        "max_iter": s.max_iter,
        "linear_solver": s.linear_solver,
        "mu_strategy": "adaptive",
        **WARM_OPTIONS.get(mode, {}),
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
    multipliers: tuple[np.ndarray, np.ndarray] | None = None,
    max_iter: int | None = None,
    warm_mode: str = "warm",
) -> NlpResult:
    """Solve the NLP of ``phases``, built once per structure; raises SolveError when IPOPT does not converge.

    The numbers of a problem (thrust scale, mesh fractions, departure time and epoch, boundary data,
    cone limit) are parameters of the NLP: a problem of the same structure (:func:`structure_key`)
    re-solves the solver built before, in this process, without building anything.

    ``warm``: the guess is a converged solution (of another mesh or other parameters), so IPOPT
    starts with a small barrier parameter instead of pushing the point far into the interior;
    ``multipliers`` (lam_x, lam_g) of that solution, when they fit, warm-start the duals too.
    ``warm_mode`` picks the options of a warm start (:data:`WARM_OPTIONS`: "warm" or "plain").
    ``max_iter`` caps IPOPT's iterations below the problem's (a warm start that does not converge
    quickly is no use to a caller that can start cold instead).
    """
    t_build = time.perf_counter()
    shape_key = structure_key(model, transcription, phases, departure, arrival, free_departure_window)
    built = _STRUCTURES.get(shape_key)
    if built is None:
        built = _symbolic_nlp(model, transcription, phases, departure, arrival, free_departure_window)
        _remember(shape_key, built)
    else:
        _STRUCTURES.move_to_end(shape_key)
    w0, lbw, ubw, taus = _initial_values(model, transcription, phases, guess, free_departure_window, built.shapes)
    lbg = built.lbg.copy()
    lbg[built.r_min_rows] = model.problem.path.min_sun_distance_au
    duals = multipliers is not None and multipliers[0].size == w0.size and multipliers[1].size == lbg.size
    finding_structure = not warm and len(phases) == 1 and phases[0].coasting_relaxed
    mode = "dual" if (warm and duals) else (warm_mode if warm else ("structure" if finding_structure else "cold"))
    options = ipopt_options(model, mode)
    if max_iter is not None:
        options["max_iter"] = min(options["max_iter"], max_iter)
    solver_key = (mode, repr(sorted(options.items())))
    solver = built.solvers.get(solver_key)
    if solver is None:
        solver = ca.nlpsol("transfer", "ipopt", {"x": built.x, "f": built.f, "g": built.g, "p": built.p},
                           {"ipopt": options, "print_time": False})
        built.solvers[solver_key] = solver
    p_value = _parameter_values(model, phases, departure, arrival, guess, built.reference)
    build_seconds = time.perf_counter() - t_build
    args = {"x0": w0, "lbx": lbw, "ubx": ubw, "lbg": lbg, "ubg": built.ubg, "p": p_value}
    if mode == "dual":
        args["lam_x0"], args["lam_g0"] = multipliers
    t0 = time.perf_counter()
    with stdout_to_stderr(options.get("print_level", 0) > 0):  # IPOPT's printing never reaches stdout
        sol = solver(**{k: ca.DM(v) for k, v in args.items()})
    solve_seconds = time.perf_counter() - t0
    stats = solver.stats()
    status = stats.get("return_status", "unknown")
    z = np.array(sol["x"]).ravel()
    gv = np.array(sol["g"]).ravel()
    violation = float(max(np.max(np.maximum(lbg - gv, 0.0)), np.max(np.maximum(gv - built.ubg, 0.0))))
    if not stats.get("success", False):
        hint = IPOPT_HINTS.get(status, "try more segments, the other transcription, or a warm start")
        if status == "Invalid_Option":  # IPOPT did not start: its statistics are not set
            raise SolveError(f"{model.problem.source}: IPOPT did not start (status {status}); hint: {hint}")
        raise SolveError(
            f"{model.problem.source}: IPOPT did not converge (status {status}, {stats.get('iter_count', 0)} "
            f"iterations, constraint violation {violation:.2e}); hint: {hint}",
        )
    return NlpResult(
        phases=_unpack(z, phases, built.shapes, taus, free_departure_window > 0),
        t_dep=float(z[len(phases)]) if free_departure_window > 0 else guess.t_dep,
        status=status,
        success=True,
        iterations=int(stats.get("iter_count", 0)),
        solve_seconds=solve_seconds,
        build_seconds=build_seconds,
        max_violation=violation,
        stats={k: stats[k] for k in ("return_status", "iter_count") if k in stats},
        multipliers=(np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()),
    )


# --- the built solvers: one per structure, in this process ----------------------------------------

CACHE_SIZE = 64  # structures kept per process (least recently used dropped first)


@dataclass(frozen=True)
class Reference:
    """What a built NLP's parameters are measured against: the law's a_c and the epoch of its ephemeris."""

    characteristic_acceleration_m_s2: float
    epoch_jd: float


@dataclass
class _SymbolicNlp:
    """The expressions of one structure's NLP in its parameters, and the IPOPT solvers built on them."""

    x: ca.SX
    f: ca.SX
    g: ca.SX
    p: ca.SX
    lbg: np.ndarray
    ubg: np.ndarray
    r_min_rows: np.ndarray  # constraint rows whose lower bound is the minimum Sun distance
    shapes: list  # per phase: (state shape, control shape)
    reference: Reference
    solvers: dict = field(default_factory=dict)  # (warm-start mode, options) -> nlpsol


_STRUCTURES: "OrderedDict[tuple, _SymbolicNlp]" = OrderedDict()


def _remember(key: tuple, built: _SymbolicNlp) -> None:
    _STRUCTURES[key] = built
    while len(_STRUCTURES) > CACHE_SIZE:
        _STRUCTURES.popitem(last=False)


def clear_solver_cache() -> None:
    """Forget every built NLP and solver (the next solve of each structure builds it afresh)."""
    _STRUCTURES.clear()


def structure_key(model: TransferModel, transcription, phases: list[PhaseSpec], departure: Endpoint,
                  arrival: Endpoint, free_departure_window: float) -> tuple:
    """Everything that shapes the NLP's expressions and options, and nothing that is a parameter."""
    def endpoint(ep: Endpoint):
        spec = ep.spec
        moving = spec.kind in ("body", "elements")
        detail = dataclasses.replace(spec, date="", window_days=0.0, radius_au=0.0, position_au=(), velocity_km_s=())
        return (spec.kind, repr(detail) if moving else "", ep.planar, ep.ephemeris)

    parameters = ("characteristic_acceleration_m_s2", "max_cone_angle_rad")  # parameters of the NLP, not structure
    law = (type(model.law).__name__,) + tuple((f.name, getattr(model.law, f.name)) for f in dataclasses.fields(model.law)
                                              if f.name not in parameters)
    return (
        model.coordinates, model.nx, model.n_attitude, repr(law), type(transcription).__name__,
        getattr(transcription, "degree", 0), tuple((p.kind, len(p.mesh)) for p in phases), endpoint(departure),
        endpoint(arrival), free_departure_window > 0, model.problem.path.min_sun_distance_au > 0 and not model.planar,
        model.problem.solver.max_tf_days,
    )


# IPOPT options of warm starts, by mode. "warm" (a converged solution of other numbers, e.g. twice
# the acceleration in a continuation): a small initial barrier parameter, which keeps IPOPT near the
# good point. "plain" (a converged solution of another mesh, or of a neighbouring grid point): IPOPT's
# defaults from that point; the small barrier made refinement rounds of hard transfers 4 times
# slower (earth_mars at 0.3 mm/s^2: 0.82 s instead of 0.20 s for 46 segments), while continuation
# by factors of 2 needs it (the flat-sail continuation did not converge in 3000 iterations without).
# "dual" (the multipliers of the same structure too): a monotone barrier from 1e-9, which re-solves
# a 1-25 % change of a_c of the planar problems in 7-8 iterations (from 1e-8: 9-12, primal only: 12).
# "structure" is not a warm start: the cold relaxed-throttle solve that only finds the thrust/coast
# structure. A monotone barrier from 1e-2 reaches the same optimum of every shipped problem as
# IPOPT's adaptive default in fewer iterations (earth_mars 155 -> 62, earth_mars_3d 234 -> 124,
# earth_jupiter 229 -> 154, earth_mercury_3d 290 -> 225; asteroid_rendezvous 150 -> 152).
WARM_OPTIONS = {
    "structure": {"mu_strategy": "monotone", "mu_init": 1e-2},
    "warm": {"mu_init": 1e-6, "warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
             "warm_start_mult_bound_push": 1e-9},
    "plain": {},
    "dual": {"mu_strategy": "monotone", "mu_init": 1e-9, "warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
             "warm_start_mult_bound_push": 1e-9},
}


def reference_of(model: TransferModel) -> Reference:
    from esail_opt.ocp.boundary import epoch_jd

    return Reference(model.law.characteristic_acceleration_m_s2, epoch_jd(model.problem))


def _parameter_values(model, phases, departure, arrival, guess, reference: Reference) -> np.ndarray:
    """The NLP's parameter vector (module docstring) for this problem, against a built solver's reference."""
    from esail_opt.ocp.boundary import arrival_data, departure_data, epoch_jd

    values = [[model.law.characteristic_acceleration_m_s2 / reference.characteristic_acceleration_m_s2], [guess.t_dep],
              [(epoch_jd(model.problem) - reference.epoch_jd) / CANONICAL.time_days], departure_data(departure),
              arrival_data(arrival), model.cone_constants()]
    values += [np.asarray(p.mesh, dtype=float) for p in phases]
    return np.concatenate([np.ravel(v) for v in values]).astype(float)


def _symbolic_nlp(model, transcription, phases, departure, arrival, free_departure_window) -> _SymbolicNlp:
    """The NLP's expressions in its decision variables and parameters, and the bounds of its constraints.

    The layout of the decision vector is the module docstring's, the same as :func:`_initial_values`.
    """
    from esail_opt.ocp.boundary import arrival_data, departure_data

    nx = model.nx
    tf_max = model.problem.solver.max_tf_days / CANONICAL.time_days
    durations = ca.SX.sym("T", len(phases))
    t_dep = ca.SX.sym("t_dep", 1 if free_departure_window > 0 else 0)
    # parameters: thrust scale, departure time (fixed departures), epoch shift, boundary data, cone, meshes
    p_scale, p_tdep, p_shift, p_cone = (ca.SX.sym(n, k) for n, k in (("scale", 1), ("t_dep0", 1), ("shift", 1), ("cone", 2)))
    p_dep, p_arr = ca.SX.sym("dep", departure_data(departure).size), ca.SX.sym("arr", arrival_data(arrival).size)
    p_mesh = [ca.SX.sym(f"mesh{i}", len(p.mesh)) for i, p in enumerate(phases)]
    params = [p_scale, p_tdep, p_shift, p_dep, p_arr, p_cone] + p_mesh
    t_dep_expr = t_dep[0] if free_departure_window > 0 else p_tdep

    w = [durations, t_dep] if free_departure_window > 0 else [durations]
    g, lbg, ubg, r_min_rows = [], [], [], []
    shapes = []
    prev_end = None
    path_limit = model.problem.path.min_sun_distance_au > 0 and not model.planar
    for i, p in enumerate(phases):
        coast = p.kind == "coast"
        f = model.dynamics(p.coasting_relaxed, coast=coast, scaled=True)
        nu = 0 if coast else model.nu(p.coasting_relaxed)
        pv = transcription.transcribe(f, nx, nu, durations[i], p.mesh, f"p{i}", mesh_symbols=p_mesh[i], extra=(p_scale,))
        shapes.append((pv.states.shape, pv.controls.shape))
        if i == 0:
            first_state = pv.states[:, 0]
        w.append(ca.vec(pv.states))
        if nu:
            w.append(ca.vec(pv.controls))
            path, plb, pub = model.control_constraints(p.coasting_relaxed, thrusting=True)
            m = pv.controls.shape[1]
            g.append(ca.vec(path.map(m)(pv.controls, p_cone)))
            lbg.extend(np.tile(plb, m))
            ubg.extend(np.tile(pub, m))
        g.append(pv.defects)
        lbg.extend([0.0] * pv.defects.shape[0])
        ubg.extend([0.0] * pv.defects.shape[0])
        if path_limit:
            xs = ca.SX.sym("xs", nx)
            dist = ca.Function("r", [xs], [model.sun_distance(xs)]).map(pv.states.shape[1])
            g.append(dist(pv.states).T)
            r_min_rows.extend(range(len(lbg), len(lbg) + pv.states.shape[1]))
            lbg.extend([0.0] * pv.states.shape[1])  # the minimum Sun distance, set at each solve
            ubg.extend([ca.inf] * pv.states.shape[1])
        if prev_end is not None:
            g.append(pv.states[:, 0] - prev_end)
            lbg.extend([0.0] * nx)
            ubg.extend([0.0] * nx)
        prev_end = pv.states[:, -1]
    tf = ca.sum1(durations)
    dep = departure_constraint(departure, first_state, t_dep_expr + p_shift, model.to_cartesian, p_dep)
    arr = arrival_constraint(arrival, prev_end, t_dep_expr + p_shift + tf, model.to_cartesian, p_arr)
    for c in (dep, arr):
        g.append(c)
        lbg.extend([0.0] * c.shape[0])
        ubg.extend([0.0] * c.shape[0])
    g.append(tf)
    lbg.append(1e-3)
    ubg.append(tf_max)
    rows = np.zeros(len(lbg), dtype=bool)
    rows[r_min_rows] = True
    return _SymbolicNlp(ca.vertcat(*w), tf, ca.vertcat(*g), ca.vertcat(*params), np.asarray(lbg, dtype=float),
                        np.asarray(ubg, dtype=float), rows, shapes, reference_of(model))


def _initial_values(model, transcription, phases, guess, free_departure_window, shapes):
    """Initial point and simple bounds of the decision vector (the layout of :func:`_symbolic_nlp`), and
    each phase's normalized state and control times."""
    tf_max = model.problem.solver.max_tf_days / CANONICAL.time_days
    w0 = [p.duration_guess for p in phases]
    lbw = [0.0 if p.kind != "relaxed" else 1e-3 for p in phases]
    ubw = [tf_max] * len(phases)
    if free_departure_window > 0:
        w0.append(guess.t_dep)
        lbw.append(0.0)
        ubw.append(free_departure_window)
    x_lb, x_ub = _state_bounds(model)
    taus, t_start = [], 0.0
    for p, (x_shape, u_shape) in zip(phases, shapes):
        state_tau, control_tau = transcription.points(p.mesh)
        taus.append((state_tau, control_tau))
        w0.extend(np.asarray(guess.at(t_start + p.duration_guess * state_tau, "x")).ravel(order="F"))
        lbw.extend(np.tile(x_lb, x_shape[1]))
        ubw.extend(np.tile(x_ub, x_shape[1]))
        if u_shape[0]:
            u_guess = _controls_for(model, p, guess.at(t_start + p.duration_guess * control_tau, "u"))
            u_lb, u_ub = model.control_bounds(p.coasting_relaxed)
            w0.extend(u_guess.ravel(order="F"))
            lbw.extend(np.tile(u_lb, u_shape[1]))
            ubw.extend(np.tile(u_ub, u_shape[1]))
        t_start += p.duration_guess
    return (np.asarray(w0, dtype=float), np.asarray(lbw, dtype=float), np.asarray(ubw, dtype=float), taus)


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


def _unpack(z, phases, shapes, taus, has_t_dep) -> list[PhaseResult]:
    out = []
    k = len(phases) + (1 if has_t_dep else 0)
    t = 0.0
    for i, (p, (x_shape, u_shape), (state_tau, control_tau)) in enumerate(zip(phases, shapes, taus)):
        nxs = x_shape[0] * x_shape[1]
        xs = z[k:k + nxs].reshape(x_shape, order="F")
        k += nxs
        nus = u_shape[0] * u_shape[1]
        us = z[k:k + nus].reshape(u_shape, order="F") if nus else np.zeros((0, len(control_tau)))
        k += nus
        dur = float(z[i])
        out.append(PhaseResult(p.kind, p.mesh, t, dur, state_tau, control_tau, xs, us))
        t += dur
    return out
