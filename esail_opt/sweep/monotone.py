"""Physical monotonicity of a sweep, as a check and a repair: no point is worse than one it can emulate.

With a throttle in [0, 1], a sail with a larger characteristic acceleration can fly the trajectory
of a weaker one (its throttle scaled down by the ratio of the accelerations), and a sail with a
wider cone (or pitch) limit the trajectory of a narrower one: so the minimum t_f never rises with
either (:data:`EMULATES`). In a launch-window scan a spacecraft can wait at Earth for a later
departure: so the arrival date never comes later for an earlier departure (the scan is causal).

:func:`repair` finds every point whose t_f is worse than a neighbour's that it can emulate by more
than :data:`SLACK_DAYS` (or that failed where such a neighbour verified), re-solves it with the
neighbour's trajectory as the start of its relaxed solve (made exactly flyable: throttle scaled;
in a scan, the departure moved to the later date and the window widened to reach it), and keeps the
better verified optimum; the row's ``notes`` say what changed. A scan's point whose re-solve still
arrives after the later departure's flies that point's plan instead (:func:`repair_window`), so a
scan with a verified later point is always causal. What a repair cannot mend stays in the notes too.
"""

from __future__ import annotations

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError

EMULATES = ("sail.characteristic_acceleration_mm_s2", "sail.max_cone_angle_deg")
"""Swept keys along which a larger value can fly what a smaller one flies (t_f never rises)."""
SLACK_DAYS = 0.05  # differences below this are the meshes', not the optima's
MAX_PASSES = 3


def scaled_throttle(guess, factor: float, thrust_vector: bool):
    """The guess with its throttle multiplied by ``factor`` (the weaker sail's trajectory, flown by a stronger one)."""
    from esail_opt.ocp.guess import Guess

    u = guess.controls.copy()
    if thrust_vector:
        u = u * factor  # |w| is the throttle
    else:
        u[-1] = np.clip(u[-1] * factor, 0.0, 1.0)
    return Guess(guess.tf, guess.t_dep, guess.times, guess.states, u)


def shifted_departure(guess, solution, epoch_jd: float):
    """The guess of ``solution`` with its departure time measured from another epoch (a problem dated otherwise)."""
    from esail_opt.ocp.guess import Guess

    t_dep = (solution.departure_jd - epoch_jd) / CANONICAL.time_days
    return Guess(guess.tf, t_dep, guess.times, guess.states, guess.controls)


def _rank(axis) -> list[int]:
    order = sorted(range(len(axis.values)), key=lambda i: axis.values[i])
    rank = [0] * len(order)
    for r, i in enumerate(order):
        rank[i] = r
    return rank


def weaker_neighbours(axes, index: int) -> list[tuple[int, str]]:
    """The grid points next to ``index`` that it can emulate (one step down an :data:`EMULATES` axis)."""
    shape = [len(a.values) for a in axes]
    coords = list(np.unravel_index(index, shape))
    out = []
    for d, axis in enumerate(axes):
        if axis.key not in EMULATES:
            continue
        rank = _rank(axis)
        below = [j for j in range(len(axis.values)) if rank[j] == rank[coords[d]] - 1]
        for j in below:
            c = [int(i) for i in coords]
            c[d] = j
            out.append((int(np.ravel_multi_index(c, shape)), axis.key))
    return out


def violations(axes, rows) -> list[tuple[int, int, float]]:
    """(point, weaker neighbour, days worse) of every point worse than a neighbour it can emulate."""
    out = []
    for p in range(len(rows)):
        for q, _ in weaker_neighbours(axes, p):
            if rows[q]["verified"] and (
                not rows[p]["verified"] or rows[p]["tf_days"] > rows[q]["tf_days"] + SLACK_DAYS
            ):
                out.append((p, q, (rows[p]["tf_days"] or float("inf")) - rows[q]["tf_days"]))
    return out


def repair(axes, table, point_problem, solve_point) -> int:
    """Re-solve every point worse than a neighbour it can emulate, from that neighbour; returns how many improved.

    ``table`` is the sweep's :class:`~esail_opt.sweep.table.Table`; ``point_problem(i)`` the problem of grid
    point i, ``solve_point(problem, guess)`` a verified solve from an explicit start (VerifiedSolve, or
    raises EsailError).
    """
    rows, solutions = table.rows, table.solutions
    from esail_opt.ocp.model import build_model

    if not any(a.key in EMULATES for a in axes):
        return 0
    improved = 0
    strength = lambda i: sum(
        _rank(a)[c]
        for a, c in zip(axes, np.unravel_index(i, [len(x.values) for x in axes]))  # noqa: E731
        if a.key in EMULATES
    )
    for _ in range(MAX_PASSES):
        changed = False
        for p in sorted(range(len(rows)), key=strength):  # weakest first: a repair propagates in one pass
            for q, key in weaker_neighbours(axes, p):
                row, other = rows[p], rows[q]
                if not other["verified"] or q not in solutions:
                    continue
                if row["verified"] and row["tf_days"] <= other["tf_days"] + SLACK_DAYS:
                    continue
                problem = point_problem(p)
                model = build_model(problem)
                guess = solutions[q].as_guess(model)
                if key == "sail.characteristic_acceleration_mm_s2":
                    guess = scaled_throttle(guess, other[key] / row[key], model.is_thrust_vector)
                try:
                    outcome = solve_point(problem, guess)
                except EsailError as exc:
                    table.note(p, f"monotonicity: re-solved from point {q}, failed: {exc}")
                    continue
                if table.adopt(
                    p,
                    outcome,
                    f"from point {q} (monotonicity)",
                    f"monotonicity: re-solved from point {q} ({key} {other[key]} -> {row[key]})",
                ):
                    improved += 1
                    changed = True
        if not changed:
            break
    for p, q, days in violations(axes, rows):  # what no repair mended, said
        table.note(p, f"monotonicity: still {days:.3f} d above point {q}, which it can emulate")
    return improved


def repair_window(axis, table, point_problem, solve_point) -> int:
    """Make a launch-window scan causal: a point arriving later than a later departure is re-solved to wait for it.

    Where that re-solve fails or still arrives later than the later point (a worse local optimum than the
    start it was given), the point flies the later point's verified plan, which its window reaches.
    Returns how many points were mended.
    """
    from esail_opt.ocp.model import build_model

    rows, solutions = table.rows, table.solutions
    arrival = lambda i: (
        (solutions[i].departure_jd + solutions[i].tf_days) if rows[i]["verified"] and i in solutions else np.inf
    )  # noqa: E731
    order = sorted(range(len(rows)), key=lambda i: axis.values[i])
    improved = 0
    for pos in range(len(order) - 2, -1, -1):  # from the latest departure back, so that waits chain
        i = order[pos]
        later = [k for k in order[pos + 1 :] if np.isfinite(arrival(k))]
        if not later:
            continue
        j = min(later, key=arrival)
        if arrival(i) <= arrival(j) + SLACK_DAYS:
            continue
        base = point_problem(i)
        wait = solutions[j].departure_jd - base.epoch_jd
        # the window reaches the later departure and no further: a minimum-time solve departs as late as it may, so
        # waiting longer than the later point would only trade a shorter flight for a later arrival
        problem = base.with_overrides([f"departure.window_days={wait!r}"])
        guess = shifted_departure(solutions[j].as_guess(build_model(problem)), solutions[j], problem.epoch_jd)
        before, mended = rows[i]["arrival_date"], False
        try:
            outcome = solve_point(problem, guess)
        except EsailError as exc:
            table.note(i, f"causality: waiting for point {j} failed: {exc}")
        else:
            sooner = arrival(i) - (outcome.solution.departure_jd + outcome.solution.tf_days) > 1e-6
            if table.adopt(
                i,
                outcome,
                f"waits for point {j} (causality)",  # arrival dates, not t_f: a wait flies less
                f"causality: arrived {before}, later than departing with point {j}; waits",
                better=sooner,
            ):
                mended = True
        if arrival(i) > arrival(j) + SLACK_DAYS:
            # the re-solve found no flight that arrives with point j (or failed): point j's own verified
            # flight is one of this point's (wait at the departure until its date), and arrives sooner
            table.copy_point(
                i,
                j,
                f"flies point {j}'s plan (causality)",
                f"causality: arrived {before}, later than departing with point {j}; waits and flies its plan",
            )
            mended = True
        improved += mended
    for pos, i in enumerate(order[:-1]):  # what no repair mended, said
        later = [k for k in order[pos + 1 :] if np.isfinite(arrival(k))]
        if later and arrival(i) > min(arrival(k) for k in later) + SLACK_DAYS:
            table.note(i, "causality: a later departure still arrives sooner")
    return improved
