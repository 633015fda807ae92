"""Objectives of a transfer, each a class that says what it minimizes and what it needs, by name.

``[objective] kind = "..."`` names a registered objective (:func:`register_objective`). An objective
gives the NLP's cost from the symbols of a transfer (:class:`ObjectiveContext`: the flight time,
the thrust scale, the arrival's named quantities), declares its keys (:class:`~esail_opt.ocp.schema.Key`)
and whether the flight time is fixed, and names what the solution's summary reports.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar, Mapping

from esail_opt.errors import ProblemError
from esail_opt.ocp.schema import FLOAT, Key


@dataclass(frozen=True)
class ObjectiveContext:
    """The symbols an objective is written in (canonical units): flight time, thrust scale, arrival quantities."""

    tf: Any
    thrust_scale: Any
    arrival: Mapping


class ObjectiveKind:
    """Base class of the objectives (see the module docstring).

    ``searchable``: whether the multi-start search (:mod:`esail_opt.nav.search`), which ranks
    optima by their flight time, applies; an objective that is not gets one descent, and the
    summary's ``optimality`` says so.
    """

    kind: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    searchable: ClassVar[bool] = True

    @classmethod
    def keys(cls) -> tuple[Key, ...]:
        return ()

    @classmethod
    def check(cls, values: Mapping, problem, source: str) -> None:
        """Checks against the rest of the problem (raise ProblemError)."""

    def __init__(self, values: Mapping):
        self.values = values

    def cost(self, ctx: ObjectiveContext):
        raise NotImplementedError

    def fixed_tf_days(self) -> float | None:
        """The flight time this objective fixes (days), or None: the flight time is free."""
        return None

    def cache_key(self) -> tuple:
        return (self.kind,)

    def driver(self):
        """A function ``(problem, solve_verified) -> VerifiedSolve`` that solves this objective by a sequence
        of other problems (sizing by root finding), or None: the NLP's cost is the objective."""
        return None


class MinimumTime(ObjectiveKind):
    kind = "minimum_time"
    summary = "the least flight time (the default)"

    def cost(self, ctx):
        return ctx.tf


TF_DAYS = Key("tf_days", FLOAT, "the fixed flight time", low=1.0, high=1e5)


class MaximumVInf(ObjectiveKind):
    """The largest arrival hyperbolic excess speed of a flyby at a fixed time (an impactor, a fast probe entry)."""

    kind = "maximum_v_inf"
    summary = "the largest arrival v_inf of a flyby, at a fixed time (arrival.date or objective.tf_days)"
    searchable = False

    @classmethod
    def keys(cls):
        return (TF_DAYS,)

    @classmethod
    def check(cls, values, problem, source):
        arrival = problem.endpoint_class("arrival")
        if "v_inf_squared" not in arrival.quantity_names:
            with_it = [k for k, c in endpoint_kinds().items() if "v_inf_squared" in c.quantity_names]
            raise ProblemError(
                f"{source}: objective.kind = 'maximum_v_inf' needs an arrival with a v_inf; "
                f"arrival.kind = '{problem.arrival.kind}' has none (allowed: {', '.join(with_it)})"
            )
        fixed_date = bool(problem.arrival.get("date"))
        if fixed_date == (values.get("tf_days") is not None):
            raise ProblemError(
                f"{source}: objective.kind = 'maximum_v_inf' needs a fixed time: give arrival.date or "
                f"objective.tf_days, one of them (got {'both' if fixed_date else 'neither'})"
            )

        _check_within_max_tf(values, problem, source, cls.kind)

    def cost(self, ctx):
        return -ctx.arrival["v_inf_squared"]

    def fixed_tf_days(self):
        return self.values.get("tf_days")


class MinimumAcceleration(ObjectiveKind):
    """The smallest characteristic acceleration that makes the transfer in ``tf_days``: sail sizing.

    Solved as the root of t_f(a_c) = tf_days, where t_f(a_c) is the verified minimum time at a_c
    (it falls as a_c grows): each step is a minimum-time solve, with its search, warm-started from
    the step before (:mod:`esail_opt.ocp.sizing`). The solution is the minimum-time transfer of the
    sized sail; its summary gives ``characteristic_acceleration_mm_s2``.
    """

    kind = "minimum_acceleration"
    summary = "the smallest a_c that makes the transfer in objective.tf_days (sail sizing)"

    @classmethod
    def keys(cls):
        return (replace(TF_DAYS, required=True),)

    @classmethod
    def check(cls, values, problem, source):
        if problem.sail.get("characteristic_acceleration_mm_s2") is None:
            raise ProblemError(
                f"{source}: objective.kind = 'minimum_acceleration' sizes "
                "sail.characteristic_acceleration_mm_s2; a physical design (sail.max_voltage_kv = "
                f"{problem.sail.get('max_voltage_kv')!r}) is not sized here: give the acceleration"
            )
        _check_within_max_tf(values, problem, source, cls.kind)

    def cost(self, ctx):
        return ctx.tf

    def driver(self):
        from esail_opt.ocp.sizing import size_sail

        return lambda problem, solve_verified: size_sail(problem, float(self.values["tf_days"]), solve_verified)


def _check_within_max_tf(values, problem, source: str, kind: str) -> None:
    tf = values.get("tf_days")
    if tf is not None and tf > problem.solver.max_tf_days:
        raise ProblemError(
            f"{source}: objective.tf_days = {tf!r} exceeds solver.max_tf_days = "
            f"{problem.solver.max_tf_days!r} (objective.kind = '{kind}'); raise solver.max_tf_days"
        )


def endpoint_kinds() -> dict:
    from esail_opt.ocp.endpoints import ENDPOINTS

    return ENDPOINTS


OBJECTIVES: dict[str, type[ObjectiveKind]] = {}
"""The objectives by the names problem files give them."""


def register_objective(cls: type[ObjectiveKind]) -> type[ObjectiveKind]:
    """Make ``cls`` the objective called ``cls.kind``; returns it."""
    if not (isinstance(cls, type) and issubclass(cls, ObjectiveKind)) or not cls.kind:
        raise TypeError(f"an objective is an ObjectiveKind subclass with a kind name; got {cls!r}")
    OBJECTIVES[cls.kind] = cls
    return cls


def objective_kind(kind, source: str) -> type[ObjectiveKind]:
    cls = OBJECTIVES.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ProblemError(
            f"{source}: objective.kind = {kind!r} is not allowed; choose one of: {', '.join(OBJECTIVES)}"
        )
    return cls


for _objective in (MinimumTime, MinimumAcceleration, MaximumVInf):
    register_objective(_objective)

__all__ = ["OBJECTIVES", "ObjectiveContext", "ObjectiveKind", "objective_kind", "register_objective"]
