"""Sail sizing: the smallest characteristic acceleration that makes a transfer in a given time.

The minimum flight time t_f(a_c) falls as the characteristic acceleration a_c grows, so the
smallest a_c that makes the transfer in T is the root of t_f(a_c) = T. Low-thrust flight times go
roughly as a power of a_c (t_f ~ a_c^-k with k near 1: the velocity change a_c t_f is about fixed),
so the root is found by secant steps on log t_f against log a_c, kept inside the bracket found so
far (a bisection in log a_c when a step leaves it). Every t_f(a_c) is a verified minimum-time solve
(its replay and its search included), warm-started from the step before.
"""

from __future__ import annotations

import math

from esail_opt.errors import SolveError

SIZING_TF_TOLERANCE = 1e-5  # the sized transfer's t_f within this share of the asked time
MAX_SIZING_STEPS = 15
MAX_STEP_FACTOR = 4.0  # one step changes a_c by at most this factor
FIRST_EXPONENT = 1.0  # k of t_f ~ a_c^-k before two solves measure it
A_C_RANGE_MM_S2 = (1e-3, 100.0)  # the range of sail.characteristic_acceleration_mm_s2


def size_sail(problem, tf_days: float, solve_verified):
    """The minimum-time transfer of the smallest sail (a_c) that makes ``problem`` in ``tf_days``.

    Parameters
    ----------
    problem
        A problem whose objective is ``minimum_acceleration``; its a_c is the first try.
    tf_days
        The flight time to make (days).
    solve_verified
        ``(problem, warm_start) -> VerifiedSolve``: the verified minimum-time solve of one a_c.

    Returns
    -------
    The last step's VerifiedSolve: a minimum-time transfer of the sized sail with t_f within
    :data:`SIZING_TF_TOLERANCE` of ``tf_days``; its summary gives ``characteristic_acceleration_mm_s2``,
    ``sizing_tf_days`` (the asked time) and ``sizing_steps`` (every a_c tried and its t_f).

    Raises
    ------
    SolveError
        No a_c in the allowed range makes the transfer, or the steps did not converge; the message
        lists the steps.
    """
    base = problem.with_overrides(['objective.kind="minimum_time"'])
    a_c = float(problem.sail.characteristic_acceleration_mm_s2)
    steps: list[tuple[float, float]] = []
    below = above = None  # (a_c, t_f) with t_f > T and with t_f < T
    exponent, warm = FIRST_EXPONENT, None
    for _ in range(MAX_SIZING_STEPS):
        outcome = solve_verified(base.with_overrides([f"sail.characteristic_acceleration_mm_s2={a_c!r}"]), warm)
        tf = outcome.solution.tf_days
        steps.append((a_c, tf))
        if abs(tf - tf_days) <= SIZING_TF_TOLERANCE * tf_days:
            return _sized(outcome, a_c, tf_days, steps)
        if tf > tf_days:
            below = (a_c, tf)
        else:
            above = (a_c, tf)
        if len(steps) >= 2 and steps[-1][0] != steps[-2][0]:
            (a0, t0), (a1, t1) = steps[-2], steps[-1]
            measured = -math.log(t1 / t0) / math.log(a1 / a0)
            exponent = measured if measured > 0.05 else exponent
        step = (tf / tf_days) ** (1.0 / exponent)
        nxt = a_c * min(max(step, 1.0 / MAX_STEP_FACTOR), MAX_STEP_FACTOR)
        if below is not None and above is not None and not below[0] < nxt < above[0]:
            nxt = math.sqrt(below[0] * above[0])
        if not A_C_RANGE_MM_S2[0] <= nxt <= A_C_RANGE_MM_S2[1]:
            raise SolveError(
                f"{problem.source}: objective.tf_days = {tf_days!r}: the sail would need a_c = {nxt:.4g} "
                f"mm/s^2, outside {A_C_RANGE_MM_S2} mm/s^2 ({_steps_text(steps)})"
            )
        a_c, warm = nxt, outcome.solution
    raise SolveError(
        f"{problem.source}: sizing for objective.tf_days = {tf_days!r} did not converge in "
        f"{MAX_SIZING_STEPS} steps ({_steps_text(steps)})"
    )


def _steps_text(steps) -> str:
    return "tried: " + ", ".join(f"a_c {a:.6g} mm/s^2 -> t_f {t:.3f} d" for a, t in steps)


def _sized(outcome, a_c: float, tf_days: float, steps):
    outcome.solution.extra.update(
        {
            "characteristic_acceleration_mm_s2": a_c,
            "sizing_tf_days": tf_days,
            "sizing_steps": [{"characteristic_acceleration_mm_s2": a, "tf_days": t} for a, t in steps],
        }
    )
    return outcome


__all__ = ["SIZING_TF_TOLERANCE", "size_sail"]
