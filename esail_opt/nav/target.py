"""The target of a plan, in SI, read by the endpoint kind that wrote it (:mod:`esail_opt.ocp.endpoints`).

A plan's ``target`` is a dict with a ``kind`` (circular, distance, state, planet, elements, ...):
the endpoint kind registered for that target kind knows its fields, its state at a time, how a
final state misses it and whether a miss meets the replay tolerance, the track a flight approaches
and the body it approaches. The functions here are the plan-side entry points to that.
``target_state(target, epoch_jd, t_s)`` gives the target's heliocentric ecliptic J2000 state at
``t_s`` seconds after the plan's epoch (moving targets only); a planet target names its ephemeris
(``"standish"`` or ``"de421"``, absent in older plans, which mean "standish"), so the replay
measures the miss against the planet the optimizer aimed at.
"""

from __future__ import annotations

import numpy as np

from esail_opt.ocp.endpoints import target_class
from esail_opt.ocp.endpoints.base import ArrivalMiss, TargetBody


def target_from_problem(problem, departure_offset_s: float = 0.0) -> dict:
    """The plan's target dictionary of a problem's arrival (times refer to the plan epoch, the actual departure)."""
    return problem.endpoint("arrival").plan_target()


def target_state(target: dict, epoch_jd: float, t_s: float) -> np.ndarray:
    """Target state (m, m/s) at ``t_s`` seconds after the plan epoch (targets that have one)."""
    return target_class(target).target_state(target, epoch_jd, t_s)


def measure_miss(target: dict, epoch_jd: float, t_s: float, state: np.ndarray) -> ArrivalMiss:
    """How ``state`` (m, m/s) at ``t_s`` misses the target, as its endpoint kind measures it."""
    return target_class(target).measure_miss(target, epoch_jd, t_s, np.asarray(state, dtype=float))


def arrival_miss(target: dict, epoch_jd: float, t_s: float, state: np.ndarray) -> tuple[float, float]:
    """Position (m) and velocity (m/s) miss of ``state`` against the target at ``t_s`` (see :func:`measure_miss`)."""
    miss = measure_miss(target, epoch_jd, t_s, state)
    return miss.position_m, miss.velocity_m_s


def target_track(plan, times_s: np.ndarray) -> np.ndarray:
    """The target's states (6, n) at times after the plan epoch: what a flight approaches."""
    return target_class(plan.target).track(plan.target, plan, np.asarray(times_s, dtype=float))


def target_body(plan) -> TargetBody | None:
    """The body a plan's flights approach (its gravity and radius), or None where the target has none."""
    return target_class(plan.target).body(plan.target)


__all__ = [
    "arrival_miss",
    "measure_miss",
    "target_class",
    "target_body",
    "target_from_problem",
    "target_state",
    "target_track",
]
