"""Solve a problem over a grid of its keys, continued along chains of neighbouring points.

The points are ordered along the grid (2-D: row by row, every other row reversed, so that
neighbours follow each other; an acceleration axis from its largest value down, the easy end) and
cut into chains of ``chain_length`` points. Within a chain every
point is warm-started from the solution of the point before it (:func:`esail_opt.nav.verify.solve_verified`
with ``warm_start``), which re-solves the NLP built for that structure with new parameters; a
point whose warm start fails or does not verify is solved again from a cold start, and the better
verified optimum is kept. The first point of a chain starts cold. Chains are independent: they run
on the local cores or a Dask cluster (:func:`esail_opt.nav.parallel.run_chunks`) and give the same
table either way, since the chains do not depend on how they are scheduled.

Passes follow the chains (:func:`_after_chains`). A 2-D grid is polished across its rows: every
point is re-solved from its neighbours in the rows above and below, and the better verified optimum
kept (a continuation along a row can follow a branch of local optima). Then physical monotonicity
is checked and repaired (:mod:`esail_opt.sweep.monotone`: no point slower than a neighbour it can
emulate, a launch-window scan causal). Every point is a row (:data:`~esail_opt.sweep.table.ROW_KEYS`),
failed points included, with their error and the passes' notes: a sweep never has holes and never
stops at a bad point. A checkpoint folder keeps finished chains (rows, plans, solutions) and the
table after the passes, keyed by a hash of everything that determines the sweep (the problem, the
axes, the chain length, the esail_opt version); the passes run on the chains' results alone, so a
resumed sweep gives the table of an uninterrupted one.

Sweeping ``departure.date`` of a problem whose departure date is free in a window makes the sweep a
launch-window scan: each point's window becomes one step of the scan (``departure.window_days`` = the
spacing of the dates), so every point is the best departure within its step, found as the problem's
free-date solve finds it (phasing the planar template to the target), and the points together cover
the scanned span without gaps. The row's ``departure_date`` is that best date. A problem with a
fixed departure date is scanned at the dates themselves.
"""

from __future__ import annotations

import csv
import io
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import esail_opt
from esail_opt.errors import EsailError
from esail_opt.io_atomic import write_text_atomic
from esail_opt.nav.checkpoint import Checkpoint
from esail_opt.nav.io import plan_to_dict
from esail_opt.nav.parallel import run_chunks
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solution import Solution
from esail_opt.sweep import monotone
from esail_opt.sweep.grid import GridAxis, check_grid
from esail_opt.sweep.table import ROW_KEYS, Table, row_of

CHAIN_LENGTH = 10  # points continued from one another; chains are the units of parallel work (18 points: 2)
NEIGHBOUR_MAX_ITER = 200  # a warm start from the neighbour that needs more is no help: start cold
AFTER_CHAINS = "after_chains"  # the checkpoint's name for the table after the passes that follow the chains


@dataclass
class SweepResult:
    """One row per grid point (:data:`ROW_KEYS` and the swept keys), in grid order."""

    problem: str
    axes: list[GridAxis]
    rows: list[dict]
    seconds: float
    scheduler: str | None = None
    files: list = field(default_factory=list)
    plans: dict = field(default_factory=dict)  # grid index -> the plan (JSON dict) of every verified point

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    def summary(self) -> dict:
        verified = [r for r in self.rows if r["verified"]]
        best = min(verified, key=lambda r: r["tf_days"]) if verified else None
        return {
            "problem": self.problem,
            "axes": {a.key: list(a.values) for a in self.axes},
            "points": len(self.rows),
            "verified": len(verified),
            "failed": len(self.rows) - len(verified),
            "wall_seconds": self.seconds,
            "best": best,
            "esail_opt_version": esail_opt.__version__,
        }

    def to_json(self) -> str:
        return json.dumps({"summary": self.summary(), "rows": self.rows}, indent=1, allow_nan=False)

    def to_csv(self) -> str:
        keys = [a.key for a in self.axes] + [k for k in ROW_KEYS if k not in ("coast_arcs_days", "notes")]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(keys)
        for r in self.rows:
            w.writerow(
                [
                    ""
                    if r.get(k) is None
                    else (";".join(f"{a:.3f}-{b:.3f}" for a, b in r[k]) if k == "coast_arcs_days" else r.get(k))
                    for k in keys
                ]
            )
        return buf.getvalue()

    def save(self, directory: str | Path, plans: bool = False) -> list[Path]:
        """Write sweep.json and sweep.csv, and with ``plans`` a plan per verified point (``plans/plan_0007.json``)."""
        d = Path(directory)
        files = [write_text_atomic(d / "sweep.json", self.to_json()), write_text_atomic(d / "sweep.csv", self.to_csv())]
        if plans:
            for index, plan in sorted(self.plans.items()):
                files.append(
                    write_text_atomic(
                        d / "plans" / f"plan_{index:04d}.json", json.dumps(plan, indent=1, allow_nan=False)
                    )
                )
        return files


EASY_END_FIRST = ("sail.characteristic_acceleration_mm_s2",)  # continued from the largest value down


def _axis_order(axis: GridAxis) -> list[int]:
    """The order in which an axis is walked: the easy end first where it is known (large accelerations
    give short, simple transfers, as in ``solver.continuation_steps``), else as given."""
    idx = list(range(len(axis.values)))
    if axis.key in EASY_END_FIRST:
        idx.sort(key=lambda i: -axis.values[i])
    return idx


def grid_points(axes: list[GridAxis]) -> list[tuple[int, tuple]]:
    """(grid index, value tuple) of every point, in continuation order (2-D: serpentine rows)."""
    if len(axes) == 1:
        return [(i, (axes[0].values[i],)) for i in _axis_order(axes[0])]
    a, b = axes
    out = []
    for k, i in enumerate(_axis_order(a)):
        cols = _axis_order(b) if k % 2 == 0 else list(reversed(_axis_order(b)))
        out += [(i * len(b.values) + j, (a.values[i], b.values[j])) for j in cols]
    return out


def sweep(
    problem: Problem,
    axes: list[GridAxis],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    checkpoint: str | Path | None = None,
    progress: bool = False,
    chain_length: int = CHAIN_LENGTH,
) -> SweepResult:
    """Solve ``problem`` at every point of the grid ``axes`` (one or two), with continuation along it.

    Parameters
    ----------
    problem
        The base problem; each point applies its ``key=value`` overrides to it.
    axes
        One or two :class:`GridAxis` (:func:`esail_opt.sweep.grid.parse_grid`); every value is checked
        against the problem before any point is solved (ProblemError naming the key and value).
    scheduler, workers
        Run the chains on a Dask cluster (an address, or "dask-local") or on ``workers`` local processes.
    checkpoint
        A folder that keeps finished chains (their rows, plans and solutions) and the polish of a 2-D
        grid; a rerun with the same inputs resumes and gives the same table. One run at a time may
        use the folder.

    The result holds a plan per verified point (:attr:`SweepResult.plans`; :meth:`SweepResult.save`
    writes them with ``plans=True``).
    """
    check_grid(problem, axes, lambda _: _point_extras(problem, axes))
    t0 = time.perf_counter()
    order = grid_points(axes)
    chains = [order[k : k + chain_length] for k in range(0, len(order), chain_length)]
    inputs = {
        "kind": "sweep",
        "problem": problem.to_dict(),
        "axes": [[a.key, list(a.values)] for a in axes],
        "chain_length": chain_length,
        "esail_opt_version": esail_opt.__version__,
    }
    inputs = json.loads(json.dumps(inputs))  # as the manifest keeps them (lists, not tuples)
    ckpt = Checkpoint(checkpoint, inputs, check=_check_chain) if checkpoint else None
    try:
        done: dict[int, dict] = {}
        todo = []
        for c, chain in enumerate(chains):
            saved = ckpt.load(c, [i for i, _ in chain]) if ckpt else None
            if saved is not None:
                done[c] = saved
            else:
                todo.append((c, (problem, axes, chain)))

        def finished(c, result):
            done[c] = result
            if ckpt:
                ckpt.save(c, result)

        workers = workers or min(len(todo), os.cpu_count() or 1) or 1
        run_chunks(
            _solve_chain,
            todo,
            finished,
            workers=workers,
            scheduler=scheduler,
            progress=progress,
            desc="sweep points",
            sizes={c: len(chains[c]) for c, _ in todo},
            unit="point",
        )
        rows = sorted((r for c in range(len(chains)) for r in done[c]["rows"]), key=lambda r: r["index"])
        post = ckpt.load(len(chains), [r["index"] for r in rows], name=AFTER_CHAINS) if ckpt else None
        if post is None:  # the passes after the chains, from the chains' results alone: a resumed run repeats them
            table = Table(
                rows,
                {i: p for c in range(len(chains)) for i, p in done[c]["plans"].items()},
                {
                    int(i): Solution.from_dict(d, f"sweep point {i}")
                    for c in range(len(chains))
                    for i, d in done[c]["solutions"].items()
                },
            )
            _after_chains(problem, axes, table)
            post = {"rows": table.rows, "plans": table.plans}
            if ckpt:
                ckpt.save(len(chains), post, name=AFTER_CHAINS)
        rows, plans = post["rows"], {int(i): p for i, p in post["plans"].items()}
        return SweepResult(problem.name, list(axes), rows, time.perf_counter() - t0, scheduler, plans=plans)
    finally:
        if ckpt:
            ckpt.close()  # the folder is free for the next run


def _overrides(problem: Problem, axes: list[GridAxis], values: tuple) -> list[str]:
    return [a.override(v) for a, v in zip(axes, values)] + _point_extras(problem, axes)


def _point_extras(problem: Problem, axes: list[GridAxis]) -> list[str]:
    """Overrides every point adds besides its grid values: in a launch-window scan, each point's window
    is one step of the scan (the best departure within its step)."""
    step = _date_step_days(axes) if problem.has_free_departure_date else None
    return [f"departure.window_days={step!r}"] if step is not None else []


def _after_chains(problem: Problem, axes: list[GridAxis], table: Table) -> None:
    """The passes after the chains: the polish of a 2-D grid, then physical monotonicity and causal launch windows."""
    cache = NlpCache()

    def point_problem(i: int) -> Problem:
        coords = np.unravel_index(i, [len(a.values) for a in axes])
        return problem.with_overrides(_overrides(problem, axes, tuple(a.values[c] for a, c in zip(axes, coords))))

    def from_guess(point: Problem, guess):
        single = point.with_overrides(['solver.search="single"'])  # a targeted repair: one descent from the start given
        return solve_verified(single, require=False, cache=cache, guess=guess)

    if len(axes) == 2:
        _polish(axes, table, point_problem, cache)
    monotone.repair(axes, table, point_problem, from_guess)
    if problem.has_free_departure_date:
        for axis in axes:
            if axis.key == "departure.date":
                monotone.repair_window(axis, table, point_problem, from_guess)


def _polish(axes: list[GridAxis], table: Table, point_problem, cache: NlpCache) -> None:
    """Across the rows of a 2-D grid: re-solve each point from its neighbours in the rows above and
    below (the serpentine chain continued it only along its own row), and from a cold start where the
    chain had warm-started it, keeping the better verified optimum. A continuation can follow a branch
    of local optima along a row; the other starts find the better branch where one exists. Each row's
    ``notes`` say what the polish changed, and any start that failed, with its error."""
    a, b = axes
    nb = len(b.values)
    rows, solutions = table.rows, table.solutions

    def attempt(here: int, warm_from: int | None) -> None:
        start = "cold (polish)" if warm_from is None else f"from point {warm_from} (polish)"
        point = point_problem(here).with_overrides(['solver.search="single"'])  # the polish is the search here
        t = time.perf_counter()
        try:
            if warm_from is None:
                o = solve_verified(point, require=False, cache=cache)
            else:
                o = solve_verified(
                    point,
                    warm_start=solutions[warm_from],
                    require=False,
                    first_max_iter=NEIGHBOUR_MAX_ITER,
                    warm_mode="plain",
                    cache=cache,
                )
        except EsailError as exc:
            table.note(here, f"polish {start} failed: {exc}")
            return
        finally:
            rows[here]["seconds"] = (rows[here]["seconds"] or 0.0) + time.perf_counter() - t
        table.adopt(here, o, start, f"polish {start}")

    for direction in (1, -1):
        order = range(len(a.values)) if direction == 1 else reversed(range(len(a.values)))
        for i in order:
            j = i - direction
            for k in range(nb):
                if 0 <= j < len(a.values) and (j * nb + k) in solutions:
                    attempt(i * nb + k, j * nb + k)
    for here, row in enumerate(rows):
        if row["start"] != "cold":
            attempt(here, None)


def _date_step_days(axes: list[GridAxis]) -> float | None:
    """The spacing of a ``departure.date`` axis (days), or None when the sweep is no launch-window scan."""
    from esail_opt.astro.ephemeris import jd_from_iso

    for a in axes:
        if a.key == "departure.date" and len(a.values) > 1:
            jds = sorted(jd_from_iso(v) for v in a.values)
            return max(1.0, min(b - c for b, c in zip(jds[1:], jds[:-1])))
    return None


def _solve_chain(problem: Problem, axes: list[GridAxis], chain: list) -> dict:
    """One chain: its rows, the plans and the solutions of its verified points (for the passes after the
    chains), all as JSON values keyed by grid index. Each point is warm-started from the one before it,
    a cold start where that fails.

    The chain builds its NLPs in a cache of its own, so that it gives the same numbers whichever
    process runs it and whatever that process solved before (the table does not depend on scheduling).
    """
    cache = NlpCache()
    rows, previous, plans, solutions = [], None, {}, {}
    step = _date_step_days(axes) if problem.has_free_departure_date else None
    for index, values in chain:
        overrides = _overrides(problem, axes, values)
        row = {a.key: v for a, v in zip(axes, values)}
        row.update(index=index, status="error", verified=False, start="")
        t = time.perf_counter()
        try:
            point = problem.with_overrides(overrides)
            outcome, start = _best_verified(point, previous, warm_first=step is None, cache=cache)
            previous = outcome if outcome.verified else previous
            if outcome.verified:
                plans[str(index)] = plan_to_dict(outcome.plan)
                solutions[str(index)] = outcome.solution.to_dict()
            row.update(row_of(outcome), start=start)
        except EsailError as exc:
            row["error"] = str(exc)
        row["seconds"] = time.perf_counter() - t
        rows.append({k: row.get(k) for k in [a.key for a in axes] + list(ROW_KEYS)})
    return json.loads(json.dumps({"rows": rows, "plans": plans, "solutions": solutions}, default=_json_default))


def _json_default(o):
    if hasattr(o, "item"):
        return o.item()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(f"cannot write {type(o).__name__}")


def _best_verified(point: Problem, previous, warm_first: bool = True, cache: NlpCache | None = None):
    """The warm start from ``previous`` when it verifies, else the cold start (the better when both verify).

    A launch-window scan (``warm_first`` False) starts cold, since the free-date solve phases its
    template to the target better than the neighbouring date's trajectory does, and falls back on
    the warm start.
    """
    if not warm_first:
        try:
            cold = solve_verified(point, require=False, cache=cache)
            if cold.verified or previous is None:
                return cold, "cold"
        except EsailError:
            if previous is None:
                raise
        return solve_verified(
            point, warm_start=previous.solution, require=False, warm_mode="plain", cache=cache
        ), "warm"
    warm = None
    if previous is not None:
        try:
            warm = solve_verified(
                point,
                warm_start=previous.solution,
                require=False,
                first_max_iter=NEIGHBOUR_MAX_ITER,
                warm_mode="plain",
                cache=cache,
            )
        except EsailError:
            warm = None
        if warm is not None and warm.verified:
            return warm, "warm"
    cold = solve_verified(point, require=False, cache=cache)
    if warm is not None and warm.verified and warm.solution.tf_days < cold.solution.tf_days:
        return warm, "warm"
    return cold, "cold"


def _check_chain(result, chain_number: int, indices) -> str | None:
    """Why a checkpointed chain (or the polish) is not trusted (None when it is): its rows, plans and solutions."""
    if not isinstance(result, dict) or not {"rows", "plans"} <= set(result):
        return "lacks rows or plans"
    rows = result["rows"]
    if not isinstance(rows, list) or [r.get("index") if isinstance(r, dict) else None for r in rows] != list(indices):
        return f"does not hold the rows of points {list(indices)}"
    missing = sorted({k for r in rows for k in ROW_KEYS if k not in r})
    if missing:
        return f"has rows without the keys {missing}"
    if not isinstance(result["plans"], dict) or not isinstance(result.get("solutions", {}), dict):
        return "has plans or solutions that are not tables"
    verified = {str(r["index"]) for r in rows if r["verified"]}
    if not verified <= set(result["plans"]):
        return f"lacks the plans of verified points {sorted(verified - set(result['plans']))}"
    if "solutions" in result and not verified <= set(result["solutions"]):
        return f"lacks the solutions of verified points {sorted(verified - set(result['solutions']))}"
    return None
