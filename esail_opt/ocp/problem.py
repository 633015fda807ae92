"""Transfer problems: one documented schema, read from TOML files or built in Python.

A problem file has the sections below; every key is optional except where marked. Units are in
the key names. ``esail-opt solve FILE --set section.key=value`` overrides any key.

``name``, ``description``, ``frame`` ("planar": polar coordinates in the ecliptic; "3d": Cartesian
heliocentric ecliptic J2000), ``ephemeris``: where the planets of "body" endpoints come from,
"standish" (default: Standish's mean elements, embedded) or "de421" (JPL DE421 through the optional
packages jplephem and de421, ``pip install esail_opt[jpl]``; dates 1899-12-04 .. 2200-02-01); it
applies to the whole problem (departure, arrival, and the plan's target in the replay).

``[departure]`` and ``[arrival]``: ``kind`` is one of
  * "circular": a circular ecliptic orbit of ``radius_au`` (phase free);
  * "body": a planet of the embedded ephemeris (``body``), at ``date`` (ISO) for the departure, with
    ``window_days`` > 0 making the departure date free in [date, date + window]; on arrival the
    spacecraft meets the body at the arrival date (rendezvous);
  * "elements": a small body given by ``semi_major_axis_au``, ``eccentricity``, ``inclination_deg``,
    ``raan_deg``, ``argument_of_perihelion_deg``, ``mean_anomaly_deg`` at ``epoch`` (ISO); rendezvous;
  * "state": fixed ``position_au`` and ``velocity_km_s`` (3-vectors);
  * "distance" (arrival only): reach Sun distance ``radius_au``, any velocity.

``[sail]``: ``law`` in "cone", "flat", "shaped", "coned" (see :mod:`esail_opt.physics.vectoring`),
``characteristic_acceleration_mm_s2`` (at 1 au), ``radial_exponent``, ``max_cone_angle_deg`` (cone:
thrust direction from the Sun line; sail laws: pitch of the sail normal), ``p_coefficient``,
``m_coefficient``, ``force_ratio_k``; or a physical design: ``max_voltage_kv`` with
``payload_fraction`` and the wind of :class:`esail_opt.physics.thrust_law.SailDesign` (then the
characteristic acceleration follows from T&J 2009 Eqs. 2-7 in the design wind).

``[path]``: ``min_sun_distance_au``. ``[coasting]``: ``allowed``. ``[objective]``: ``kind`` =
"minimum_time". ``[solver]``: see :class:`SolverSpec`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from esail_opt.errors import ProblemError
from esail_opt.ocp.ipopt_options import LINEAR_SOLVERS, validate_ipopt_options
from esail_opt.physics.vectoring import LAWS as THRUST_LAWS

FRAMES = ("planar", "3d")
DEPARTURE_KINDS = ("circular", "body", "elements", "state")
ARRIVAL_KINDS = ("circular", "body", "elements", "state", "distance")
LAWS = tuple(THRUST_LAWS)  # the names of the thrust-vector laws, as the physics layer registers them
TRANSCRIPTIONS = ("hermite_simpson", "radau")


@dataclass(frozen=True)
class EndpointSpec:
    """Departure or arrival condition."""

    kind: str = "circular"
    radius_au: float = 1.0
    body: str = ""
    date: str = ""
    window_days: float = 0.0
    position_au: tuple = ()
    velocity_km_s: tuple = ()
    semi_major_axis_au: float = 0.0
    eccentricity: float = 0.0
    inclination_deg: float = 0.0
    raan_deg: float = 0.0
    argument_of_perihelion_deg: float = 0.0
    mean_anomaly_deg: float = 0.0
    epoch: str = ""


@dataclass(frozen=True)
class SailSpec:
    """The sail: a thrust-vector law and its parameters, or a physical design."""

    law: str = "cone"
    characteristic_acceleration_mm_s2: float = 1.0
    radial_exponent: float = 7.0 / 6.0
    max_cone_angle_deg: float = 35.0
    p_coefficient: float = 1.0
    m_coefficient: float = 0.0
    force_ratio_k: float = 0.1
    max_voltage_kv: float = 0.0
    payload_fraction: float = 0.0


@dataclass(frozen=True)
class PathSpec:
    min_sun_distance_au: float = 0.0


@dataclass(frozen=True)
class CoastingSpec:
    allowed: bool = True


@dataclass(frozen=True)
class ObjectiveSpec:
    kind: str = "minimum_time"


@dataclass(frozen=True)
class SolverSpec:
    """Transcription and IPOPT settings.

    ``segments``: collocation segments of the relaxed solve (the phased re-solve splits them over
    the phases in proportion to their durations); ``radau_degree``: LGR points per segment;
    ``max_tf_days``: upper bound of the final time (a problem that needs more is infeasible);
    ``mesh_tol``: largest allowed local state error (canonical units) for mesh refinement, 0 = off;
    ``multistart``: number of departure dates tried when the date is free; ``ipopt``: IPOPT options,
    among those :mod:`esail_opt.ocp.ipopt_options` allows, each checked for type and range (for
    example ``linear_solver = "ma57"`` with HSL); ``coordinates``: the
    state the transcription collocates, "auto" (planar: polar; 3-D: modified equinoctial elements,
    smooth under low thrust), or "cartesian" for 3-D; ``mesh_spacing``: "uniform" in time, or
    "sundman": segments evenly spaced in the regularized time dt / r^(3/2) of the guess (dense where
    the orbit is fast, for transfers that dive toward the Sun and then go far out);
    ``continuation_steps`` = n > 0: solve first with 2^n, 2^(n-1), ... times the characteristic
    acceleration (easier, shorter transfers), each warm-starting the next, down to the real sail.
    ``replay_tol_km``, ``replay_tol_m_s``: the position and velocity misses a replayed plan may have
    at a body, state or circular-orbit target to count as verified; ``replay_tol_days``: the arrival
    time error allowed at a Sun-distance target (see :mod:`esail_opt.nav.verify`).
    """

    transcription: str = "hermite_simpson"
    segments: int = 40
    radau_degree: int = 3
    tol: float = 1e-8
    max_iter: int = 3000
    linear_solver: str = "mumps"
    max_tf_days: float = 5000.0
    mesh_tol: float = 0.0
    mesh_iterations: int = 3
    multistart: int = 1
    print_level: int = 0
    coordinates: str = "auto"
    mesh_spacing: str = "uniform"
    continuation_steps: int = 0
    replay_tol_km: float = 100.0
    replay_tol_m_s: float = 0.1
    replay_tol_days: float = 5.0
    ipopt: dict = field(default_factory=dict)


_SECTIONS = {
    "departure": EndpointSpec,
    "arrival": EndpointSpec,
    "sail": SailSpec,
    "path": PathSpec,
    "coasting": CoastingSpec,
    "objective": ObjectiveSpec,
    "solver": SolverSpec,
}
_TOP_KEYS = ("name", "description", "frame", "ephemeris")


@dataclass(frozen=True)
class Problem:
    """A minimum-time E-sail transfer. Build it with :meth:`from_file`, :meth:`from_dict` or directly."""

    name: str = "unnamed"
    description: str = ""
    frame: str = "planar"
    ephemeris: str = "standish"
    departure: EndpointSpec = EndpointSpec(kind="circular", radius_au=1.0)
    arrival: EndpointSpec = EndpointSpec(kind="circular", radius_au=1.524)
    sail: SailSpec = SailSpec()
    path: PathSpec = PathSpec()
    coasting: CoastingSpec = CoastingSpec()
    objective: ObjectiveSpec = ObjectiveSpec()
    solver: SolverSpec = SolverSpec()
    source: str = "<python>"

    # --- construction -----------------------------------------------------------------------------
    @classmethod
    def from_file(cls, path: str | Path, overrides: list[str] | None = None) -> "Problem":
        """Read a TOML problem file and apply ``section.key=value`` overrides."""
        path = Path(path)
        if path.is_dir():
            raise ProblemError(f"{path}: is a folder; a problem is a TOML file (or the name of a shipped problem)")
        try:
            data = tomllib.loads(path.read_bytes().decode("utf-8"))
        except FileNotFoundError as exc:
            raise ProblemError(f"{path}: problem file not found") from exc
        except UnicodeDecodeError as exc:
            raise ProblemError(f"{path}: not a text file in UTF-8 (byte {exc.start}: {exc.reason}); "
                               "a problem is a TOML file") from exc
        except tomllib.TOMLDecodeError as exc:
            raise ProblemError(f"{path}: not valid TOML: {exc}") from exc
        except OSError as exc:
            raise ProblemError(f"{path}: cannot be read ({exc.strerror or exc})") from exc
        for item in overrides or []:
            apply_override(data, item, str(path))
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>") -> "Problem":
        """Build and validate a problem from nested dictionaries (the TOML layout)."""
        kwargs: dict[str, Any] = {"source": source}
        for key, value in data.items():
            if key in _TOP_KEYS:
                if not isinstance(value, str):
                    raise ProblemError(f"{source}: key '{key}' = {value!r} must be a string")
                kwargs[key] = value
            elif key in _SECTIONS:
                if not isinstance(value, dict):
                    raise ProblemError(f"{source}: '{key}' must be a table [{key}], got {value!r}")
                kwargs[key] = _build_section(_SECTIONS[key], value, key, source)
            else:
                allowed = ", ".join(_TOP_KEYS + tuple(_SECTIONS))
                raise ProblemError(f"{source}: unknown key '{key}'; allowed top-level keys: {allowed}")
        problem = cls(**kwargs)
        problem.validate()
        return problem

    def with_overrides(self, overrides: list[str]) -> "Problem":
        """A copy with ``section.key=value`` overrides applied."""
        data = self.to_dict()
        for item in overrides:
            apply_override(data, item, self.source)
        return Problem.from_dict(data, source=self.source)

    def to_dict(self) -> dict:
        """The problem in the TOML layout."""
        out: dict[str, Any] = {k: getattr(self, k) for k in _TOP_KEYS}
        for key in _SECTIONS:
            out[key] = dataclasses.asdict(getattr(self, key))
        return out

    # --- validation -------------------------------------------------------------------------------
    def validate(self) -> None:
        """Raise :class:`ProblemError` naming the key, value and what is allowed."""
        src = self.source
        for key in ("name", "description"):
            text = getattr(self, key)
            limit = 100 if key == "name" else 1000
            if len(text) > limit or any(not c.isprintable() for c in text):
                raise ProblemError(f"{src}: {key} = {text[:60]!r}{'...' if len(text) > 60 else ''} must be printable text "
                                   f"of at most {limit} characters (no newlines or control characters)")
        _choice(src, "frame", self.frame, FRAMES)
        _choice(src, "departure.kind", self.departure.kind, DEPARTURE_KINDS)
        _choice(src, "arrival.kind", self.arrival.kind, ARRIVAL_KINDS)
        _choice(src, "sail.law", self.sail.law, LAWS)
        _choice(src, "objective.kind", self.objective.kind, ("minimum_time",))
        _choice(src, "solver.transcription", self.solver.transcription, TRANSCRIPTIONS)
        _choice(src, "solver.coordinates", self.solver.coordinates, ("auto", "cartesian", "mee"))
        _choice(src, "solver.mesh_spacing", self.solver.mesh_spacing, ("uniform", "sundman"))
        if self.frame == "planar" and self.solver.coordinates not in ("auto",):
            raise ProblemError(f"{src}: solver.coordinates = '{self.solver.coordinates}' needs frame = '3d'; planar problems use polar coordinates ('auto')")
        for name, spec in (("departure", self.departure), ("arrival", self.arrival)):
            self._validate_endpoint(name, spec)
        self._validate_ephemeris()
        if self.frame == "planar":
            for name, spec in (("departure", self.departure), ("arrival", self.arrival)):
                if spec.kind not in ("circular", "distance"):
                    raise ProblemError(
                        f"{src}: {name}.kind = '{spec.kind}' needs frame = '3d'; planar problems allow "
                        "'circular' and (arrival) 'distance'"
                    )
        s = self.sail
        if s.max_voltage_kv:
            _range(src, "sail.max_voltage_kv", s.max_voltage_kv, 1.0, 100.0)
            _range(src, "sail.payload_fraction", s.payload_fraction, 0.0, 0.99)
        else:
            _range(src, "sail.characteristic_acceleration_mm_s2", s.characteristic_acceleration_mm_s2, 1e-3, 100.0, low_open=True)
        _range(src, "sail.radial_exponent", s.radial_exponent, 0.0, 3.0)
        _range(src, "sail.max_cone_angle_deg", s.max_cone_angle_deg, 0.0, 89.0, low_open=True)
        _range(src, "sail.p_coefficient", s.p_coefficient, 0.0, 1.0)
        _range(src, "sail.m_coefficient", s.m_coefficient, 0.0, 1.0)
        _range(src, "sail.force_ratio_k", s.force_ratio_k, 0.0, 1.0)
        _range(src, "path.min_sun_distance_au", self.path.min_sun_distance_au, 0.0, 10.0)
        v = self.solver
        _range(src, "solver.segments", v.segments, 4, 2000)
        _range(src, "solver.radau_degree", v.radau_degree, 1, 9)
        _range(src, "solver.tol", v.tol, 1e-14, 1e-2)
        _range(src, "solver.max_iter", v.max_iter, 1, 100000)
        _range(src, "solver.max_tf_days", v.max_tf_days, 1.0, 1e6)
        _range(src, "solver.mesh_tol", v.mesh_tol, 0.0, 1.0)
        _range(src, "solver.mesh_iterations", v.mesh_iterations, 0, 20)
        _range(src, "solver.multistart", v.multistart, 1, 50)
        _range(src, "solver.continuation_steps", v.continuation_steps, 0, 6)
        _range(src, "solver.replay_tol_km", v.replay_tol_km, 1e-3, 1e7, low_open=False)
        _range(src, "solver.replay_tol_m_s", v.replay_tol_m_s, 1e-6, 1e4)
        _range(src, "solver.replay_tol_days", v.replay_tol_days, 1e-3, 1e3)
        _range(src, "solver.print_level", v.print_level, 0, 12)
        _choice(src, "solver.linear_solver", v.linear_solver, LINEAR_SOLVERS)
        validate_ipopt_options(v.ipopt, src)
        if v.continuation_steps and s.max_voltage_kv:
            raise ProblemError(f"{src}: solver.continuation_steps = {v.continuation_steps} needs a sail given by "
                               "characteristic_acceleration_mm_s2, not by a physical design (max_voltage_kv)")

    def _validate_endpoint(self, name: str, e: EndpointSpec) -> None:
        src = self.source
        if e.kind in ("circular", "distance"):
            _range(src, f"{name}.radius_au", e.radius_au, 0.05, 1000.0)
        elif e.kind == "body":
            from esail_opt.astro.ephemeris import PLANETS

            _choice(src, f"{name}.body", e.body.lower(), PLANETS)
            if name == "departure":
                _date(src, f"{name}.date", e.date)
                _range(src, f"{name}.window_days", e.window_days, 0.0, 20000.0)
        elif e.kind == "elements":
            _range(src, f"{name}.semi_major_axis_au", e.semi_major_axis_au, 0.05, 1000.0, low_open=True)
            _range(src, f"{name}.eccentricity", e.eccentricity, 0.0, 0.99)
            _date(src, f"{name}.epoch", e.epoch)
        elif e.kind == "state":
            for key in ("position_au", "velocity_km_s"):
                vec = getattr(e, key)
                if len(vec) != 3 or not all(isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
                                            for c in vec):
                    raise ProblemError(f"{src}: {name}.{key} = {list(vec)!r} must be three finite numbers")
            r_au = math.sqrt(sum(c * c for c in e.position_au))
            if not 0.05 <= r_au <= 1000.0:
                raise ProblemError(f"{src}: {name}.position_au = {list(e.position_au)!r} is {r_au:.3g} au from the Sun; "
                                   "allowed: 0.05 to 1000 au")
        if self.departure.kind == "body" and self.departure.window_days < 0:
            raise ProblemError(f"{src}: departure.window_days must be >= 0")

    def _validate_ephemeris(self) -> None:
        from esail_opt.astro.ephemeris import EPHEMERIDES

        src = self.source
        if self.ephemeris not in EPHEMERIDES:
            raise ProblemError(f"{src}: ephemeris = {self.ephemeris!r} is not allowed; choose one of: {', '.join(EPHEMERIDES)} "
                               "(standish: Standish's mean elements, embedded; de421: JPL DE421, optional packages)")
        if self.ephemeris == "standish":
            return
        from esail_opt.astro import jpl

        if not jpl.available():
            raise ProblemError(f"{src}: ephemeris = 'de421' needs the optional packages jplephem and de421: {jpl.INSTALL_HINT}")
        if "body" not in (self.departure.kind, self.arrival.kind):
            return
        from esail_opt.astro.ephemeris import iso_from_jd

        start, end = self.ephemeris_span_jd()
        if start < jpl.COVERAGE_JD[0] or end > jpl.COVERAGE_JD[1]:
            first, last = iso_from_jd(jpl.COVERAGE_JD[0])[:10], iso_from_jd(jpl.COVERAGE_JD[1])[:10]
            raise ProblemError(
                f"{src}: ephemeris = 'de421' covers {first} .. {last}, but this problem's dates reach "
                f"{iso_from_jd(start)[:10]} .. {iso_from_jd(end)[:10]} (departure.date + departure.window_days + "
                "solver.max_tf_days); lower solver.max_tf_days, move the date, or use ephemeris = 'standish'")

    def ephemeris_span_jd(self) -> tuple[float, float]:
        """First and last Julian date a planet may be needed at: the problem's epoch (as
        :func:`esail_opt.ocp.boundary.epoch_jd`) to the window's end plus ``solver.max_tf_days``."""
        from esail_opt.astro.ephemeris import J2000_JD, jd_from_iso

        start = J2000_JD
        bodies = [s.date for s in (self.departure, self.arrival) if s.kind == "body" and s.date]
        if self.departure.date:
            start = jd_from_iso(self.departure.date)
        elif bodies:
            start = jd_from_iso(bodies[0])
        elif self.departure.kind == "elements":
            start = jd_from_iso(self.departure.epoch)
        return start, start + self.departure.window_days + self.solver.max_tf_days

    @property
    def has_free_departure_date(self) -> bool:
        return self.departure.kind == "body" and self.departure.window_days > 0


def _build_section(cls, values: dict, section: str, source: str):
    known = {f.name: f for f in fields(cls)}
    kwargs = {}
    for key, value in values.items():
        if key not in known:
            raise ProblemError(
                f"{source}: unknown key '{section}.{key}'; allowed keys in [{section}]: {', '.join(known)}"
            )
        default = known[key].default if known[key].default is not dataclasses.MISSING else known[key].default_factory()
        kwargs[key] = _coerce(value, default, f"{section}.{key}", source)
    return cls(**kwargs)


def _coerce(value, default, key: str, source: str):
    if isinstance(default, bool):
        if isinstance(value, bool):
            return value
        raise ProblemError(f"{source}: {key} = {value!r} must be true or false")
    if isinstance(default, int):
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ProblemError(f"{source}: {key} = {value!r} must be an integer")
    if isinstance(default, float):
        if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
            return float(value)
        raise ProblemError(f"{source}: {key} = {value!r} must be a finite number")
    if isinstance(default, str):
        if isinstance(value, str):
            return value
        raise ProblemError(f"{source}: {key} = {value!r} must be a string")
    if isinstance(default, tuple):
        if isinstance(value, (list, tuple)):
            return tuple(value)
        raise ProblemError(f"{source}: {key} = {value!r} must be a list of numbers")
    if isinstance(default, dict):
        if isinstance(value, dict):
            return dict(value)
        raise ProblemError(f"{source}: {key} = {value!r} must be a table")
    return value


def _choice(source: str, key: str, value, allowed) -> None:
    if value not in allowed:
        raise ProblemError(f"{source}: {key} = {value!r} is not allowed; choose one of: {', '.join(allowed)}")


def _range(source: str, key: str, value, low, high, low_open: bool = False) -> None:
    ok = (value > low if low_open else value >= low) and value <= high
    if not ok:
        lb = "(" if low_open else "["
        raise ProblemError(f"{source}: {key} = {value!r} is out of range; allowed: {lb}{low}, {high}]")


def _date(source: str, key: str, value: str) -> None:
    from esail_opt.astro.ephemeris import jd_from_iso

    if not value:
        raise ProblemError(f"{source}: {key} is required (an ISO date such as '2030-01-15')")
    try:
        jd_from_iso(value)
    except ProblemError as exc:
        raise ProblemError(f"{source}: {key}: {exc}") from exc


def apply_override(data: dict, item: str, source: str) -> None:
    """Apply one ``section.key=value`` override (value read as a TOML literal, else a string)."""
    if "=" not in item:
        raise ProblemError(f"{source}: override {item!r} must read section.key=value")
    key, raw = item.split("=", 1)
    key = key.strip()
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    parts = key.split(".")
    if len(parts) == 1:
        if key not in _TOP_KEYS:
            raise ProblemError(f"{source}: override key '{key}' unknown; use section.key (sections: {', '.join(_SECTIONS)})")
        data[key] = value
        return
    if len(parts) != 2 or parts[0] not in _SECTIONS:
        raise ProblemError(f"{source}: override key '{key}' unknown; sections: {', '.join(_SECTIONS)}")
    known = [f.name for f in fields(_SECTIONS[parts[0]])]
    if parts[1] not in known:
        raise ProblemError(f"{source}: unknown key '{key}'; allowed keys in [{parts[0]}]: {', '.join(known)}")
    data.setdefault(parts[0], {})[parts[1]] = value
