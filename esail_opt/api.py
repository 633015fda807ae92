"""The Python API in one place: problem, solve, plan, replay, export and figures.

Everything here is also importable from the top of the package (``import esail_opt as es``;
``es.solve(...)``), loaded the first time it is used so that ``import esail_opt`` stays light. The
path of a transfer, as the command ``esail-opt run`` takes it:

1. a :class:`~esail_opt.ocp.problem.Problem`, read with :func:`load_problem` (a shipped name or a
   TOML file) or built with :class:`~esail_opt.ocp.builder.ProblemBuilder`;
2. :func:`solve`: the minimum (or the objective's optimum) found by direct collocation and IPOPT,
   its mesh refined until the navigation plan replays within tolerance in the independent
   propagator; the result says whether it was verified, and a failure raises
   :class:`~esail_opt.errors.SolveError` unless ``require=False``;
3. :func:`save_plan` / :func:`load_plan` (JSON), :func:`replay` (the validating propagator),
   :func:`export_csv` and :func:`export_oem` (CCSDS OEM, with the ``oem`` extra);
4. :func:`write_figures`: the trajectory, controls, Sun distance and replay figures.
"""

from __future__ import annotations

from pathlib import Path

from esail_opt.nav.io import export_csv, export_oem, load_plan, save_plan
from esail_opt.nav.propagate import ReplayResult, replay
from esail_opt.nav.verify import VerifiedSolve
from esail_opt.ocp.builder import ProblemBuilder
from esail_opt.ocp.problem import Problem


def load_problem(name_or_path: str | Path, overrides: list[str] | None = None) -> Problem:
    """A problem from a TOML file, or a shipped problem by name (``"earth_mars"``; ``esail-opt problems`` lists them).

    ``overrides`` are ``section.key=value`` strings, as ``--set`` takes them on the command line.
    """
    from esail_opt.ocp.catalog import resolve_problem_path

    return Problem.from_file(resolve_problem_path(name_or_path), overrides)


def solve(
    problem: Problem, tolerance_km: float | None = None, tolerance_m_s: float | None = None, require: bool = True
) -> VerifiedSolve:
    """Solve ``problem`` and verify its navigation plan by replay.

    Parameters
    ----------
    problem
        A validated problem.
    tolerance_km, tolerance_m_s
        The arrival miss the replayed plan may have (default: the problem's ``solver.replay_tol_km``
        and ``solver.replay_tol_m_s``); the mesh is refined until they are met.
    require
        When True (the default) a solve that does not converge or does not verify raises
        :class:`~esail_opt.errors.SolveError`; when False it is returned with ``verified`` False,
        to be looked at, never to be flown.

    Returns
    -------
    VerifiedSolve
        ``.solution`` (the optimum on the final mesh), ``.plan`` (the navigation plan), ``.replay``
        (its replay), ``.verified`` and ``.summary()`` (the figures ``esail-opt solve --json`` prints).
    """
    from esail_opt.nav.verify import solve_verified

    return solve_verified(problem, tolerance_km, tolerance_m_s, require=require)


def write_figures(outcome: VerifiedSolve, folder: str | Path) -> list[Path]:
    """Write trajectory.png, controls.png, sun_distance.png and replay.png of a solve into ``folder``."""
    from esail_opt import plots

    folder = Path(folder)
    figures = plots.solution_figures(outcome.solution, folder)
    figures.append(plots.replay_figure(outcome.plan, outcome.replay, folder / "replay.png"))
    return figures


__all__ = [
    "Problem",
    "ProblemBuilder",
    "ReplayResult",
    "VerifiedSolve",
    "export_csv",
    "export_oem",
    "load_plan",
    "load_problem",
    "replay",
    "save_plan",
    "solve",
    "write_figures",
]
