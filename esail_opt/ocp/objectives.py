"""Objectives of a transfer, each a class that says what it minimizes and what it needs, by name.

``[objective] kind = "..."`` names a registered objective (:func:`register_objective`). An objective
gives the NLP's cost from the symbols of a transfer (:class:`ObjectiveContext`: the flight time,
the thrust scale, the arrival's named quantities), declares its keys (:class:`~esail_opt.ocp.schema.Key`)
and whether the flight time is fixed, and names what the solution's summary reports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

from esail_opt.errors import ProblemError
from esail_opt.ocp.schema import Key


@dataclass(frozen=True)
class ObjectiveContext:
    """The symbols an objective is written in (canonical units): flight time, thrust scale, arrival quantities."""

    tf: Any
    thrust_scale: Any
    arrival: Mapping


class ObjectiveKind:
    """Base class of the objectives (see the module docstring)."""

    kind: ClassVar[str] = ""
    summary: ClassVar[str] = ""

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

    def cache_key(self) -> tuple:
        return (self.kind,)


class MinimumTime(ObjectiveKind):
    kind = "minimum_time"
    summary = "the least flight time (the default)"

    def cost(self, ctx):
        return ctx.tf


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
        raise ProblemError(f"{source}: objective.kind = {kind!r} is not allowed; choose one of: {', '.join(OBJECTIVES)}")
    return cls


register_objective(MinimumTime)

__all__ = ["OBJECTIVES", "ObjectiveContext", "ObjectiveKind", "objective_kind", "register_objective"]
