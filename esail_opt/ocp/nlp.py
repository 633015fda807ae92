"""Assemble the multi-phase collocation NLP, build its IPOPT solver once per structure, and solve it.

The NLP's decision variables, parameters and constraints are laid out by name (:mod:`esail_opt.ocp.layout`):
variables ``durations`` (one per phase), ``t_dep`` (when the departure date is free), then per phase
``x{i}`` (states) and ``u{i}`` (controls); parameters ``thrust_scale`` (the problem's a_c over the built
law's), ``t_dep0`` (a fixed departure time), ``epoch_shift`` (TU from the built ephemeris epoch),
``departure`` and ``arrival`` (the endpoints' numbers), ``cone`` ((tan^2, cos) of the cone limit)
and each phase's ``mesh{i}``; constraint blocks ``u{i}.path``, ``x{i}.defects``, ``x{i}.sun_distance``,
``link{i}``, ``departure``, ``arrival``, ``flight_time``. Phases are linked by state continuity; a
phase is "relaxed" (throttle free in [0, 1], used to find the thrust/coast structure), "thrust" (full
throttle) or "coast" (no thrust: a Kepler arc). The endpoints (:mod:`esail_opt.ocp.endpoints`) give
their constraints and numbers, the objective (:mod:`esail_opt.ocp.objectives`) its cost.

Built NLPs are kept in an :class:`~esail_opt.ocp.nlp_cache.NlpCache` by :func:`structure_key` and the
expression type they are built in (:func:`symbolic_form`: MX for a warm solve of a new structure, SX
otherwise), so refinement rounds, continuation, re-planning and sweeps re-solve a built solver with new
numbers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.equinoctial import MEE_ECCENTRICITY_LIMIT, MEE_NODE_LIMIT
from esail_opt.errors import SolveError
from esail_opt.ocp.cutoff import BALLISTIC, COAST_KINDS, Cutoff, with_ballistic_tail
from esail_opt.ocp.endpoints.base import BoundaryContext, EndpointKind
from esail_opt.ocp.guess import Guess
from esail_opt.ocp.interrupt import signals_delivered_after
from esail_opt.ocp.ipopt_options import stdout_to_stderr
from esail_opt.ocp.layout import NlpLayout
from esail_opt.ocp.model import TransferModel
from esail_opt.ocp.nlp_cache import PROCESS_CACHE, NlpCache
from esail_opt.ocp.objectives import OBJECTIVES, ObjectiveContext

TAIL_SEGMENTS = 10  # segments of a ballistic arc appended after a sail cut-off (a Kepler arc: few are enough)


@dataclass
class PhaseSpec:
    kind: str  # "relaxed" | "thrust" | "coast" | "ballistic" (after a sail cut-off: esail_opt.ocp.cutoff)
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
    departure: EndpointKind,
    arrival: EndpointKind,
    guess: Guess,
    free_departure_window: float = 0.0,
    warm: bool = False,
    multipliers: tuple[np.ndarray, np.ndarray] | None = None,
    max_iter: int | None = None,
    warm_mode: str = "warm",
    cache: NlpCache | None = None,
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
    quickly is no use to a caller that can start cold instead). ``cache``: where built NLPs are kept
    (default: :data:`~esail_opt.ocp.nlp_cache.PROCESS_CACHE`).
    """
    t_build = time.perf_counter()
    cutoff = Cutoff.of(model.problem)
    if cutoff is not None:  # the flight ends in a ballistic arc from the cut-off on
        phases = with_ballistic_tail(phases, cutoff, guess, model, TAIL_SEGMENTS)
    cache = PROCESS_CACHE if cache is None else cache
    shape_key = structure_key(model, transcription, phases, departure, arrival, free_departure_window)
    form = symbolic_form(cache, shape_key, warm)
    built = cache.get(
        shape_key + ((SYMBOLIC, form),),
        lambda: _symbolic_nlp(
            model, transcription, phases, departure, arrival, free_departure_window, SYMBOLIC_TYPES[form]
        ),
    )
    w0, lbw, ubw, grids = _initial_values(model, transcription, phases, guess, free_departure_window, built.w)
    lbg, ubg = built.lbg.copy(), built.ubg.copy()
    lbg[built.g.rows("sun_distance.")] = model.problem.path.min_sun_distance_au
    if cutoff is not None and cutoff.by_distance:  # powered flight inside the cut-off distance
        ubg[built.g.rows("cutoff_path.")] = cutoff.value()
    fixed_tf = OBJECTIVES[model.problem.objective.kind](model.problem.objective.values()).fixed_tf_days()
    if fixed_tf is not None:  # the objective fixes the flight time: both bounds of the flight_time row
        lbg[built.g.rows("flight_time")] = ubg[built.g.rows("flight_time")] = fixed_tf / CANONICAL.time_days
    duals = multipliers is not None and multipliers[0].size == w0.size and multipliers[1].size == lbg.size
    powered = [p for p in phases if p.kind != BALLISTIC]
    finding_structure = not warm and len(powered) == 1 and powered[0].coasting_relaxed
    mode = "dual" if (warm and duals) else (warm_mode if warm else ("structure" if finding_structure else "cold"))
    options = ipopt_options(model, mode)
    if max_iter is not None:
        options["max_iter"] = min(options["max_iter"], max_iter)
    solver_key = (mode, repr(sorted(options.items())))
    solver = built.solvers.get(solver_key)
    if solver is None:
        # no evaluation warnings: where a trial point gives NaN, IPOPT steps back from it by itself
        solver = ca.nlpsol(
            "transfer",
            "ipopt",
            {"x": built.x, "f": built.f, "g": built.g_expr, "p": built.p_expr},
            {"ipopt": options, "print_time": False, "show_eval_warnings": False, **built.derivatives()},
        )
        built.solvers[solver_key] = solver
    p_value = _parameter_values(model, phases, departure, arrival, guess, built)
    build_seconds = time.perf_counter() - t_build
    args = {"x0": w0, "lbx": lbw, "ubx": ubw, "lbg": lbg, "ubg": ubg, "p": p_value}
    if mode == "dual":
        assert multipliers is not None  # the dual mode is chosen only with multipliers
        args["lam_x0"], args["lam_g0"] = multipliers
    t0 = time.perf_counter()
    inputs = {k: ca.DM(v) for k, v in args.items()}
    with stdout_to_stderr(options.get("print_level", 0) > 0), signals_delivered_after():  # Ctrl-C stops the command
        sol = solver(**inputs)
    solve_seconds = time.perf_counter() - t0
    stats = solver.stats()
    status = stats.get("return_status", "unknown")
    z = np.array(sol["x"]).ravel()
    gv = np.array(sol["g"]).ravel()
    violation = float(max(np.max(np.maximum(lbg - gv, 0.0)), np.max(np.maximum(gv - ubg, 0.0))))
    if not stats.get("success", False):
        hint = IPOPT_HINTS.get(status, "try more segments, the other transcription, or a warm start")
        if status == "Invalid_Option":  # IPOPT did not start: its statistics are not set
            raise SolveError(f"{model.problem.source}: IPOPT did not start (status {status}); hint: {hint}")
        raise SolveError(
            f"{model.problem.source}: IPOPT did not converge (status {status}, {stats.get('iter_count', 0)} "
            f"iterations, constraint violation {violation:.2e}); hint: {hint}",
        )
    values = built.w.unpack(z)
    return NlpResult(
        phases=_unpack(values, phases, grids),
        t_dep=float(values["t_dep"]) if free_departure_window > 0 else guess.t_dep,
        status=status,
        success=True,
        iterations=int(stats.get("iter_count", 0)),
        solve_seconds=solve_seconds,
        build_seconds=build_seconds,
        max_violation=violation,
        stats={k: stats[k] for k in ("return_status", "iter_count") if k in stats},
        multipliers=(np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel()),
    )


# --- the built NLPs: one per structure ----------------------------------------------------------


@dataclass(frozen=True)
class Reference:
    """What a built NLP's parameters are measured against: the law's a_c and the epoch of its ephemeris."""

    characteristic_acceleration_m_s2: float
    epoch_jd: float


# nlpsol's options that take a derivative function, and the names IPOPT's interface gives the ones it builds
DERIVATIVE_FUNCTIONS = {"grad_f": "nlp_grad_f", "jac_g": "nlp_jac_g", "hess_lag": "nlp_hess_l"}


@dataclass
class _SymbolicNlp:
    """The expressions of one structure's NLP in its named variables and parameters, and its IPOPT solvers."""

    w: NlpLayout  # decision variables
    p: NlpLayout  # parameters
    g: NlpLayout  # constraint blocks
    f: ca.SX | ca.MX
    reference: Reference
    solvers: dict = field(default_factory=dict)  # (warm-start mode, options) -> nlpsol

    @property
    def x(self) -> ca.SX | ca.MX:
        return self.w.vector()

    @property
    def p_expr(self) -> ca.SX | ca.MX:
        return self.p.vector()

    @property
    def g_expr(self) -> ca.SX | ca.MX:
        return self.g.vector()

    def derivatives(self) -> dict[str, ca.Function]:
        """The derivative functions of a solver built before for this NLP, as IPOPT's ``nlpsol`` options.

        Every solver of one structure (IPOPT options differ between a cold start, a warm start and a
        capped one) differentiates the same expressions; the first solver's gradient, constraint Jacobian
        and Lagrangian Hessian serve the others, which then skip two thirds of their build (earth_mars,
        30 segments: 0.067 s -> 0.021 s). Empty for the first solver; without the Hessian when the first
        solver approximated it (``hessian_approximation = "limited-memory"``).
        """
        if not self.solvers:
            return {}
        first = next(iter(self.solvers.values()))
        return {
            option: first.get_function(name)
            for option, name in DERIVATIVE_FUNCTIONS.items()
            if first.has_function(name)
        }

    @property
    def lbg(self) -> np.ndarray:
        return self.g.bounds()[0]

    @property
    def ubg(self) -> np.ndarray:
        return self.g.bounds()[1]


def structure_key(
    model: TransferModel,
    transcription,
    phases: list[PhaseSpec],
    departure: EndpointKind,
    arrival: EndpointKind,
    free_departure_window: float,
) -> tuple:
    """Everything that shapes the NLP's expressions and options, and nothing that is a parameter: each part's own key."""
    problem = model.problem
    objective = OBJECTIVES[problem.objective.kind](problem.objective.values())
    return (
        ("model",) + model.cache_key(),
        ("transcription",) + transcription.cache_key(),
        ("phases",) + tuple((p.kind, len(p.mesh)) for p in phases),
        ("departure",) + departure.cache_key(),
        ("arrival",) + arrival.cache_key(),
        ("objective",) + objective.cache_key(),
        ("free_departure", free_departure_window > 0),
        ("sun_distance_limit", problem.path.min_sun_distance_au > 0 and not model.planar),
        ("max_tf_days", problem.solver.max_tf_days),
        Cutoff.key_of(problem),
    )


# The expression type an NLP is built in. SX evaluates fastest, but IPOPT's derivative functions of an SX
# NLP are slow to build, in proportion to its size: the 234-segment round of the flat-sail Mars flyby
# (5,511 variables) builds in 3.06 s and iterates in 26 ms; in MX, where each phase's dynamics stay one
# mapped call, it builds in 0.46 s and iterates in 46 ms (1.75x; 2.2x at 1,875 variables). Building in
# MX pays for itself below about 130 iterations: a warm solve of a structure not built before (a
# refinement round on a new mesh, tens of iterations). A cold solve (hundreds) and a structure solved
# a second time (the points of a sweep, re-plans: built once, iterated many times) are built in SX.
# The phased solve seeded by the relaxed one (9-13 iterations for most transfers) would build faster in
# MX too (earth_mars_3d's 859 variables: 0.105 s against 0.539 s), but its other rounding sent the quoted
# flat-sail case of tests/test_search.py to its 1195.4-day local optimum instead of 1169.8 d: it stays SX.
SYMBOLIC = "symbolic"
SYMBOLIC_TYPES: dict[str, Any] = {"sx": ca.SX, "mx": ca.MX}


def symbolic_form(cache: NlpCache, shape_key: tuple, warm: bool) -> str:
    """``"sx"`` or ``"mx"``: the type the NLP of ``shape_key`` is solved in (see :data:`SYMBOLIC_TYPES`).

    An SX build already in ``cache`` is used; a warm solve of a structure not built in either type is built
    in MX; a cold solve, or the second solve of a structure, in SX.
    """
    if shape_key + ((SYMBOLIC, "sx"),) in cache:
        return "sx"
    if warm and shape_key + ((SYMBOLIC, "mx"),) not in cache:
        return "mx"
    return "sx"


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
    "warm": {
        "mu_init": 1e-6,
        "warm_start_init_point": "yes",
        "warm_start_bound_push": 1e-9,
        "warm_start_mult_bound_push": 1e-9,
    },
    "plain": {},
    "dual": {
        "mu_strategy": "monotone",
        "mu_init": 1e-9,
        "warm_start_init_point": "yes",
        "warm_start_bound_push": 1e-9,
        "warm_start_mult_bound_push": 1e-9,
    },
}


def reference_of(model: TransferModel) -> Reference:
    return Reference(model.law.characteristic_acceleration_m_s2, model.problem.epoch_jd)


def _parameter_values(model, phases, departure, arrival, guess, built: _SymbolicNlp) -> np.ndarray:
    """The NLP's parameters (module docstring) for this problem, against a built NLP's reference."""
    ref = built.reference
    values = {
        "thrust_scale": model.law.characteristic_acceleration_m_s2 / ref.characteristic_acceleration_m_s2,
        "t_dep0": guess.t_dep,
        "epoch_shift": (model.problem.epoch_jd - ref.epoch_jd) / CANONICAL.time_days,
        "departure": departure.data(),
        "arrival": arrival.data(),
        "cone": model.cone_constants(),
    }
    cutoff = Cutoff.of(model.problem)
    if cutoff is not None:
        values["cutoff"] = [cutoff.value()]
    values.update({f"mesh{i}": np.asarray(p.mesh, dtype=float) for i, p in enumerate(phases)})
    return built.p.pack(values)


def _symbolic_nlp(
    model, transcription, phases, departure, arrival, free_departure_window, symbolic: Any = ca.SX
) -> _SymbolicNlp:
    """The NLP's expressions in its named decision variables and parameters (of type ``symbolic``), and its
    constraint blocks."""
    nx = model.nx
    tf_max = model.problem.solver.max_tf_days / CANONICAL.time_days
    w, p, g = NlpLayout("w", symbolic), NlpLayout("p", symbolic), NlpLayout("g", symbolic)
    durations = w.symbol("durations", len(phases))
    t_dep = w.symbol("t_dep", 1) if free_departure_window > 0 else None
    scale, t_dep0, shift = p.symbol("thrust_scale", 1), p.symbol("t_dep0", 1), p.symbol("epoch_shift", 1)
    p_dep, p_arr = p.symbol("departure", departure.data().size), p.symbol("arrival", arrival.data().size)
    cone = p.symbol("cone", 2)
    meshes = [p.symbol(f"mesh{i}", len(ph.mesh)) for i, ph in enumerate(phases)]
    t_dep_expr = t_dep if t_dep is not None else t_dep0
    cutoff = Cutoff.of(model.problem)
    p_cut = p.symbol("cutoff", 1) if cutoff is not None else None

    prev_end, first_state = None, None
    path_limit = model.problem.path.min_sun_distance_au > 0 and not model.planar
    for i, ph in enumerate(phases):
        coast = ph.kind in COAST_KINDS
        f = model.dynamics(ph.coasting_relaxed, coast=coast, scaled=True)
        nu = 0 if coast else model.nu(ph.coasting_relaxed)
        pv = transcription.transcribe(
            f, nx, nu, durations[i], ph.mesh, f"p{i}", mesh_symbols=meshes[i], extra=(scale,), symbolic=symbolic
        )
        w.adopt(f"x{i}", pv.states)
        if nu:
            w.adopt(f"u{i}", pv.controls)
            path, plb, pub = model.control_constraints(ph.coasting_relaxed, thrusting=True)
            m = pv.controls.shape[1]
            g.constraint(f"u{i}.path", path.map(m)(pv.controls, cone), np.tile(plb, m), np.tile(pub, m))
        g.constraint(f"x{i}.defects", pv.defects, 0.0, 0.0)
        if path_limit:
            xs = ca.SX.sym("xs", nx)
            dist = ca.Function("r", [xs], [model.sun_distance(xs)]).map(pv.states.shape[1])
            g.constraint(f"sun_distance.{i}", dist(pv.states).T, 0.0, ca.inf)  # its lower bound is set at each solve
        if cutoff is not None:
            _cutoff_constraints(g, model, cutoff, ph, i, pv.states, p_cut, t_dep_expr + ca.sum1(durations[:i]))
        if prev_end is not None:
            g.constraint(f"link{i}", pv.states[:, 0] - prev_end, 0.0, 0.0)
        else:
            first_state = pv.states[:, 0]
        prev_end = pv.states[:, -1]
    tf = ca.sum1(durations)
    contexts = {
        "departure": BoundaryContext(
            first_state, model.to_cartesian(first_state), t_dep_expr, t_dep_expr + shift, p_dep, model.planar
        ),
        "arrival": BoundaryContext(
            prev_end, model.to_cartesian(prev_end), t_dep_expr + tf, t_dep_expr + shift + tf, p_arr, model.planar
        ),
    }
    for name, ep in (("departure", departure), ("arrival", arrival)):
        b = ep.constraint(contexts[name])
        g.constraint(name, b.g, b.lower, b.upper)
    g.constraint("flight_time", tf, 1e-3, tf_max)
    objective = OBJECTIVES[model.problem.objective.kind](model.problem.objective.values())
    cost = objective.cost(ObjectiveContext(tf, scale, arrival.quantities(contexts["arrival"])))
    return _SymbolicNlp(w, p, g, cost, reference_of(model))


def _cutoff_constraints(g: NlpLayout, model, cutoff: Cutoff, phase: PhaseSpec, i: int, states, p_cut, t_start) -> None:
    """The switch at the start of the ballistic phase (|r| or the time equal to the cut-off), and (a distance
    cut-off) the powered phases inside it; see :mod:`esail_opt.ocp.cutoff`."""
    if phase.kind == BALLISTIC:
        at = model.sun_distance(states[:, 0]) if cutoff.by_distance else t_start
        g.constraint("cutoff", at - p_cut, 0.0, 0.0)
    elif cutoff.by_distance:
        xs = ca.SX.sym("xs", model.nx)
        dist = ca.Function("r", [xs], [model.sun_distance(xs)]).map(states.shape[1])
        g.constraint(f"cutoff_path.{i}", dist(states).T, 0.0, ca.inf)  # its upper bound is set at each solve


def _initial_values(model, transcription, phases, guess, free_departure_window, layout: NlpLayout):
    """Initial point and simple bounds of the decision variables (by name), and each phase's grid."""
    tf_max = model.problem.solver.max_tf_days / CANONICAL.time_days
    w0: dict[str, Any] = {"durations": [p.duration_guess for p in phases]}
    lb: dict[str, Any] = {"durations": [0.0 if p.kind != "relaxed" else 1e-3 for p in phases]}
    ub: dict[str, Any] = {"durations": [tf_max] * len(phases)}
    if free_departure_window > 0:
        w0["t_dep"], lb["t_dep"], ub["t_dep"] = guess.t_dep, 0.0, free_departure_window
    x_lb, x_ub = _state_bounds(model)
    grids, t_start = [], 0.0
    for i, p in enumerate(phases):
        grid = transcription.grid(p.mesh)
        grids.append(grid)
        n_states = layout.blocks[f"x{i}"].shape[1]
        w0[f"x{i}"] = guess.at(t_start + p.duration_guess * grid.state_tau, "x")
        lb[f"x{i}"], ub[f"x{i}"] = np.tile(x_lb[:, None], n_states), np.tile(x_ub[:, None], n_states)
        if f"u{i}" in layout:
            n_controls = layout.blocks[f"u{i}"].shape[1]
            w0[f"u{i}"] = _controls_for(model, p, guess.at(t_start + p.duration_guess * grid.control_tau, "u"))
            u_lb, u_ub = model.control_bounds(p.coasting_relaxed)
            lb[f"u{i}"] = np.tile(np.asarray(u_lb, dtype=float)[:, None], n_controls)
            ub[f"u{i}"] = np.tile(np.asarray(u_ub, dtype=float)[:, None], n_controls)
        t_start += p.duration_guess
    return layout.pack(w0), layout.pack(lb), layout.pack(ub), grids


def _state_bounds(model: TransferModel) -> tuple[np.ndarray, np.ndarray]:
    big = 1e3
    if model.planar:
        r_min = max(model.problem.path.min_sun_distance_au, 0.02)
        return np.array([r_min, -big, -big, -big]), np.array([big, big, big, big])
    if model.coordinates == "mee":  # p > 0, bound orbits of moderate eccentricity and inclination
        e, n = MEE_ECCENTRICITY_LIMIT, MEE_NODE_LIMIT
        return np.array([0.01, -e, -e, -n, -n, -big]), np.array([big, e, e, n, n, big])
    return np.full(6, -big), np.full(6, big)


def _controls_for(model: TransferModel, p: PhaseSpec, u_guess: np.ndarray) -> np.ndarray:
    """Adapt a control guess to a phase's control layout (normalize for full-throttle phases)."""
    n = model.n_attitude
    att = u_guess[:n]
    if p.kind == "thrust" or not model.is_thrust_vector:
        norm = np.linalg.norm(att, axis=0)
        att = att / np.where(norm > 1e-9, norm, 1.0)
        att[0, norm <= 1e-9] = 1.0
    if p.coasting_relaxed and not model.is_thrust_vector:
        thr = u_guess[n] if u_guess.shape[0] > n else np.ones(att.shape[1])
        return np.vstack([att, thr])
    return att


def _unpack(values: dict, phases, grids) -> list[PhaseResult]:
    out, t = [], 0.0
    for i, (p, grid) in enumerate(zip(phases, grids)):
        dur = float(np.atleast_1d(values["durations"]).ravel()[i])
        us = values.get(f"u{i}", np.zeros((0, len(grid.control_tau))))
        out.append(PhaseResult(p.kind, p.mesh, t, dur, grid.state_tau, grid.control_tau, values[f"x{i}"], us))
        t += dur
    return out
