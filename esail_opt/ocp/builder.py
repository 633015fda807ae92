"""Problems built in Python one section at a time, each section checked the moment it is given.

``Problem(departure=EndpointSpec(...), ...)`` validates a whole problem at once; a builder lets a
script (or a notebook) say the transfer step by step and hear at once which key is wrong::

    from esail_opt import ProblemBuilder

    problem = (ProblemBuilder("earth_venus_fast", frame="planar")
               .departure("circular", radius_au=1.0)
               .arrival("circular", radius_au=0.723)
               .sail("cone", characteristic_acceleration_mm_s2=1.5)
               .build())
    problem.write_toml("earth_venus_fast.toml")

Every call checks what it is given against the same schema as a problem file (unknown keys,
types, ranges, the endpoint kind and the sail law, by name); :meth:`ProblemBuilder.build` then
checks the sections against one another (dates, objectives, ephemeris coverage) and returns the
validated :class:`~esail_opt.ocp.problem.Problem`.
"""

from __future__ import annotations

from typing import Any

from esail_opt.errors import ProblemError
from esail_opt.ocp import problem as problem_module
from esail_opt.ocp.problem import TOP_KEYS, Problem


class ProblemBuilder:
    """Build a :class:`~esail_opt.ocp.problem.Problem` section by section; each method returns the builder.

    Parameters
    ----------
    name
        The problem's short name (it names the solve folder and the plan).
    **top
        Further top-level keys: ``description``, ``frame`` ("planar" or "3d"), ``ephemeris``,
        ``ephemeris_kernel`` (see the problem file reference).
    """

    def __init__(self, name: str = "unnamed", **top: Any) -> None:
        self._source = f"ProblemBuilder({name!r})"
        known = {k.name: k for k in TOP_KEYS}
        self._data: dict[str, Any] = {}
        for key, value in {"name": name, **top}.items():
            if key not in known:
                raise ProblemError(f"{self._source}: unknown top-level key {key!r}; allowed: {', '.join(known)}")
            value = known[key].coerce(value, key, self._source)
            known[key].check(value, key, self._source)
            self._data[key] = value

    @property
    def frame(self) -> str:
        return self._data.get("frame", "planar")

    def _section(self, section: str, values: dict[str, Any]):
        spec = problem_module._build_section(section, {k: v for k, v in values.items() if v is not None}, self._source)
        self._data[section] = dict(spec.values())
        return spec

    def departure(self, kind: str, **keys: Any) -> "ProblemBuilder":
        """Where the transfer starts: an endpoint ``kind`` (``circular``, ``body``, ``c3``, ...) and its keys."""
        return self._endpoint("departure", kind, keys)

    def arrival(self, kind: str, **keys: Any) -> "ProblemBuilder":
        """Where it ends: an endpoint ``kind`` (``circular``, ``body``, ``flyby``, ``sun_distance``, ...) and its keys."""
        return self._endpoint("arrival", kind, keys)

    def _endpoint(self, role: str, kind: str, keys: dict) -> "ProblemBuilder":
        spec = self._section(role, {"kind": kind, **keys})
        problem_module.endpoint_section(spec, role, self.frame, self._source)
        return self

    def sail(self, law: str = "cone", **keys: Any) -> "ProblemBuilder":
        """The sail: a thrust-vector ``law`` and ``characteristic_acceleration_mm_s2`` (or a physical design)."""
        problem_module.sail_section(self._section("sail", {"law": law, **keys}), self._source)
        return self

    def objective(self, kind: str = "minimum_time", **keys: Any) -> "ProblemBuilder":
        """What is optimized: ``minimum_time`` (the default), ``minimum_acceleration``, ``maximum_v_inf``."""
        problem_module.objective_section(self._section("objective", {"kind": kind, **keys}), self._source)
        return self

    def path(self, **keys: Any) -> "ProblemBuilder":
        """Path constraints, such as ``min_sun_distance_au``."""
        return self._checked_dataclass("path", keys)

    def coasting(self, **keys: Any) -> "ProblemBuilder":
        """Whether the sail may be switched off: ``allowed``."""
        return self._checked_dataclass("coasting", keys)

    def solver(self, **keys: Any) -> "ProblemBuilder":
        """Transcription, mesh, IPOPT and verification settings (``segments``, ``replay_tol_km``, ...)."""
        return self._checked_dataclass("solver", keys)

    def _checked_dataclass(self, section: str, keys: dict) -> "ProblemBuilder":
        spec = problem_module._build_section(section, keys, self._source)
        for key in problem_module.section_keys(section).values():
            key.check(getattr(spec, key.name), f"{section}.{key.name}", self._source)
        self._data[section] = dict(keys)
        return self

    def to_dict(self) -> dict[str, Any]:
        """What has been given so far, in the layout of a problem file."""
        return {k: (dict(v) if isinstance(v, dict) else v) for k, v in self._data.items()}

    def build(self) -> Problem:
        """The validated problem (the sections checked against one another); ProblemError names what is wrong."""
        return Problem.from_dict(self.to_dict(), source=self._source)
