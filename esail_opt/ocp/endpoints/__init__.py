"""Endpoint kinds: departure and arrival conditions, each a class that owns its rules, by name.

``[departure] kind = "..."`` and ``[arrival] kind = "..."`` of a problem name a registered kind. The
contract of a kind is :class:`~esail_opt.ocp.endpoints.base.EndpointKind`; to add one, write a
module with its class and register it here (or from your own code) with :func:`register_endpoint`.
Nothing else in esail_opt knows the kinds by name: the problem checks its keys through the kind,
the NLP asks it for its constraints and cache key, the plan for its target, the replay for its
miss and tolerance, the ensembles for the body they approach.
"""

from __future__ import annotations

from esail_opt.errors import PlanError, ProblemError
from esail_opt.ocp.endpoints.base import EndpointKind
from esail_opt.ocp.endpoints.body import Planet
from esail_opt.ocp.endpoints.circular import CircularOrbit
from esail_opt.ocp.endpoints.distance import SunDistance
from esail_opt.ocp.endpoints.elements import SmallBody
from esail_opt.ocp.endpoints.escape import Escape
from esail_opt.ocp.endpoints.flyby import Flyby
from esail_opt.ocp.endpoints.kernel_body import KernelBody
from esail_opt.ocp.endpoints.state import FixedState

ENDPOINTS: dict[str, type[EndpointKind]] = {}
"""The endpoint kinds by the names problem files give them."""
TARGETS: dict[str, type[EndpointKind]] = {}
"""The endpoint kinds by the target kinds their plans write."""


def register_endpoint(cls: type[EndpointKind]) -> type[EndpointKind]:
    """Make ``cls`` the endpoint kind called ``cls.kind`` (and the reader of its plan target kind); returns it."""
    if not (isinstance(cls, type) and issubclass(cls, EndpointKind)) or not cls.kind:
        raise TypeError(f"an endpoint kind is an EndpointKind subclass with a kind name; got {cls!r}")
    ENDPOINTS[cls.kind] = cls
    if cls.target_kind:
        TARGETS[cls.target_kind] = cls
    return cls


def kinds_for(role: str, frame: str | None = None) -> tuple[str, ...]:
    """The kind names allowed as ``role`` (and in ``frame``, when given)."""
    return tuple(k for k, c in ENDPOINTS.items() if role in c.roles and (frame is None or frame in c.frames))


def endpoint_kind(kind, role: str, frame: str, source: str) -> type[EndpointKind]:
    """The class of ``role.kind``; ProblemError naming what is allowed when it is unknown or does not fit."""
    cls = ENDPOINTS.get(kind) if isinstance(kind, str) else None
    if cls is None or role not in cls.roles:
        raise ProblemError(
            f"{source}: {role}.kind = {kind!r} is not allowed; choose one of: {', '.join(kinds_for(role))}"
        )
    if frame not in cls.frames:
        allowed = ", ".join(f"'{k}'" for k in kinds_for(role, frame))
        raise ProblemError(
            f"{source}: {role}.kind = '{kind}' needs frame = '{cls.frames[0]}'; {frame} problems allow {allowed}"
        )
    return cls


def target_class(target, source: str = "plan") -> type[EndpointKind]:
    """The endpoint kind that reads a plan's target (by its ``kind``); PlanError when none does."""
    kind = target.get("kind") if isinstance(target, dict) else None
    cls = TARGETS.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise PlanError(f"{source}: field 'target.kind' = {kind!r} is invalid; allowed: {', '.join(TARGETS)}")
    return cls


for _kind in (CircularOrbit, SunDistance, FixedState, Planet, SmallBody, KernelBody, Flyby, Escape):
    register_endpoint(_kind)

__all__ = ["ENDPOINTS", "TARGETS", "EndpointKind", "endpoint_kind", "kinds_for", "register_endpoint", "target_class"]
