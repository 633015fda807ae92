"""Transfer problems: one documented schema, read from TOML files or built in Python, validated either way.

A problem file has the sections below. Every key is described by a
:class:`~esail_opt.ocp.schema.Key` (type, unit in the name, default, allowed range, meaning);
:func:`problem_keys` lists them all, and the documentation's reference page is generated from them.
``esail-opt solve FILE --set section.key=value`` overrides any key.

* top level: ``name``, ``description``, ``frame`` ("planar": polar coordinates in the ecliptic;
  "3d": Cartesian heliocentric ecliptic J2000) and ``ephemeris`` (where planets come from:
  "standish", Standish's mean elements, embedded; or "de421", JPL DE421 through the optional
  packages jplephem and de421, ``pip install esail_opt[jpl]``, dates 1899-12-04 .. 2200-02-01);
* ``[departure]`` and ``[arrival]`` (required): ``kind`` names an endpoint kind of
  :mod:`esail_opt.ocp.endpoints` (circular orbit, planet, small body by elements, fixed state, Sun
  distance, ...), which says which further keys apply;
* ``[sail]`` (required): ``law`` names a thrust-vector law of :mod:`esail_opt.physics.laws` (cone,
  flat, shaped, coned, ...); the sail is given by ``characteristic_acceleration_mm_s2`` (at 1 au) or
  by a physical design, ``max_voltage_kv`` with ``payload_fraction`` (T&J 2009 Eqs. 2-7 in the
  design wind), never both; ``radial_exponent``, ``max_cone_angle_deg`` and the law's own parameters;
* ``[path]``, ``[coasting]``, ``[objective]`` (``kind`` names an objective of
  :mod:`esail_opt.ocp.objectives`), ``[solver]`` (see :class:`SolverSpec`).

A key that does not apply to the chosen kind or law is refused, naming the keys that do; changing
``kind`` (or ``law``) by an override clears the keys of the old kind that the new one does not have.
Built in Python (``Problem(departure=EndpointSpec(kind="circular", radius_au=1.0), ...)``), a problem
is validated the same way when it is made; its sections are immutable.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from esail_opt.errors import ProblemError
from esail_opt.frozen import FrozenDict, frozen, thawed
from esail_opt.ocp import endpoints as endpoint_registry
from esail_opt.ocp import objectives as objective_registry
from esail_opt.ocp import transcription as transcription_registry
from esail_opt.ocp.ipopt_options import LINEAR_SOLVERS, validate_ipopt_options
from esail_opt.ocp.schema import BOOL, DATE, FLOAT, INT, TABLE, TEXT, Key, Section
from esail_opt.physics import laws as law_registry

FRAMES = ("planar", "3d")
J2000_JD = 2451545.0


def _ephemerides() -> tuple:
    from esail_opt.astro.ephemeris import EPHEMERIDES

    return EPHEMERIDES


TOP_KEYS = (
    Key("name", TEXT, "a short name (at most 100 printable characters)", default="unnamed"),
    Key("description", TEXT, "one line on what the problem is (at most 1000 printable characters)", default=""),
    Key(
        "frame",
        TEXT,
        "planar: polar coordinates in the ecliptic; 3d: heliocentric ecliptic J2000",
        default="planar",
        choices=FRAMES,
    ),
    Key(
        "ephemeris",
        TEXT,
        "where planet states come from: standish (embedded mean elements), de421 (JPL, optional "
        "packages) or spk (an SPK kernel of your own: ephemeris_kernel)",
        default="standish",
        choices=_ephemerides,
    ),
    Key(
        "ephemeris_kernel",
        TEXT,
        "ephemeris = 'spk': the SPK kernel's path (a JPL planetary kernel such as de440s.bsp); "
        "a relative path is looked for beside the problem file, then in the current folder",
        default="",
    ),
)
SAIL_KEYS = (
    Key(
        "law",
        TEXT,
        "the thrust-vector law (esail_opt.physics.laws)",
        default="cone",
        choices=lambda: tuple(law_registry.LAWS),
    ),
    Key(
        "characteristic_acceleration_mm_s2",
        FLOAT,
        "acceleration of the Sun-facing sail at full voltage at 1 au (or give max_voltage_kv)",
        low=1e-3,
        high=100.0,
        low_open=True,
    ),
    Key(
        "radial_exponent",
        FLOAT,
        "the acceleration falls as (1 au / r)^radial_exponent",
        default=7.0 / 6.0,
        low=0.0,
        high=3.0,
    ),
    Key(
        "max_cone_angle_deg",
        FLOAT,
        "cone model: largest angle of the thrust from the Sun line; sails: largest pitch of the sail normal",
        default=35.0,
        low=0.0,
        high=89.0,
        low_open=True,
    ),
    Key(
        "max_voltage_kv",
        FLOAT,
        "a physical design instead of an acceleration: the tether voltage V0 (T&J 2009 Eqs. 2-7 in the design wind)",
        low=1.0,
        high=100.0,
    ),
    Key("payload_fraction", FLOAT, "with max_voltage_kv: the payload's share of the mass", low=0.0, high=0.99),
    Key(
        "cutoff_sun_distance_au",
        FLOAT,
        "the sail is jettisoned (or switched off) where the flight first reaches this "
        "Sun distance: the rest is ballistic (absent: no cut-off)",
        low=0.05,
        high=1000.0,
    ),
    Key("cutoff_date", DATE, "the sail is jettisoned on this date (ISO): the rest is ballistic (absent: no cut-off)"),
)
PATH_KEYS = (
    Key(
        "min_sun_distance_au",
        FLOAT,
        "the flight stays at least this far from the Sun (0: no limit)",
        default=0.0,
        low=0.0,
        high=10.0,
    ),
)
COASTING_KEYS = (Key("allowed", BOOL, "whether the sail may be switched off (coast arcs)", default=True),)
SOLVER_KEYS = (
    Key(
        "transcription",
        TEXT,
        "the collocation: hermite_simpson or radau (Legendre-Gauss-Radau)",
        default="hermite_simpson",
        choices=lambda: tuple(transcription_registry.TRANSCRIPTIONS),
    ),
    Key(
        "segments",
        INT,
        "collocation segments of the relaxed solve (the phases share them by duration)",
        default=40,
        low=4,
        high=2000,
    ),
    Key("radau_degree", INT, "Radau collocation points per segment", default=3, low=1, high=9),
    Key("tol", FLOAT, "IPOPT's convergence tolerance", default=1e-8, low=1e-14, high=1e-2),
    Key("max_iter", INT, "IPOPT's iteration limit of each NLP", default=3000, low=1, high=100000),
    Key(
        "linear_solver",
        TEXT,
        "IPOPT's linear solver (mumps ships with CasADi)",
        default="mumps",
        choices=LINEAR_SOLVERS,
    ),
    Key(
        "max_tf_days",
        FLOAT,
        "upper bound of the flight time (a problem that needs more is infeasible)",
        default=5000.0,
        low=1.0,
        high=1e6,
    ),
    Key(
        "mesh_tol",
        FLOAT,
        "largest local state error (canonical) of mesh refinement; 0: off",
        default=0.0,
        low=0.0,
        high=1.0,
    ),
    Key("mesh_iterations", INT, "rounds of mesh refinement by the local error", default=3, low=0, high=20),
    Key(
        "multistart",
        INT,
        "departure dates tried when the date is free (and dive depths of outbound problems)",
        default=1,
        low=1,
        high=50,
    ),
    Key("print_level", INT, "IPOPT's printing (to standard error)", default=0, low=0, high=12),
    Key(
        "coordinates",
        TEXT,
        "the state collocated in 3-D: auto (modified equinoctial) or cartesian",
        default="auto",
        choices=("auto", "cartesian", "mee"),
    ),
    Key(
        "mesh_spacing",
        TEXT,
        "uniform in time, or sundman: evenly spaced in dt / r (dives toward the Sun)",
        default="uniform",
        choices=("uniform", "sundman"),
    ),
    Key(
        "continuation_steps",
        INT,
        "n > 0: solve with 2^n, ..., 2 times the acceleration first, each warm-starting the next",
        default=0,
        low=0,
        high=6,
    ),
    Key(
        "replay_tol_km",
        FLOAT,
        "position miss the replayed plan may have at a body, state or orbit",
        default=100.0,
        low=1e-3,
        high=1e7,
    ),
    Key("replay_tol_m_s", FLOAT, "velocity miss the replayed plan may have", default=0.1, low=1e-6, high=1e4),
    Key(
        "replay_tol_days",
        FLOAT,
        "arrival-time error the replayed plan may have at a Sun distance",
        default=5.0,
        low=1e-3,
        high=1e3,
    ),
    Key(
        "search",
        TEXT,
        "how far a verified solve searches for the minimum: single (one descent), quick (probes in "
        "both transcriptions) or thorough (also continuation, a wider cone, more dates, basin hopping)",
        default="quick",
        choices=("single", "quick", "thorough"),
    ),
    Key("ipopt", TABLE, "further IPOPT options, among those esail_opt.ocp.ipopt_options allows", default=FrozenDict()),
)


class EndpointSpec(Section):
    """A departure or arrival condition: ``kind`` and the keys that kind takes (:mod:`esail_opt.ocp.endpoints`)."""

    __slots__ = ()

    @staticmethod
    def known():
        return ("kind",) + tuple(
            _union(k for c in endpoint_registry.ENDPOINTS.values() for role in c.roles for k in c.keys(role))
        )


class SailSpec(Section):
    """The sail: a thrust-vector law and its parameters, and an acceleration or a physical design."""

    __slots__ = ()

    @staticmethod
    def known():
        return tuple(k.name for k in SAIL_KEYS) + tuple(
            _union(k for i in law_registry.LAWS.values() for k in _law_keys(i))
        )


class ObjectiveSpec(Section):
    """What the transfer optimizes: ``kind`` and that objective's keys (:mod:`esail_opt.ocp.objectives`)."""

    __slots__ = ()

    @staticmethod
    def known():
        return ("kind",) + tuple(_union(k for c in objective_registry.OBJECTIVES.values() for k in c.keys()))


def _union(keys) -> dict:
    out: dict[str, Key] = {}
    for k in keys:
        out.setdefault(k.name, k)
    return out


def _law_keys(info) -> tuple[Key, ...]:
    return tuple(Key(p.key, FLOAT, p.doc, default=p.default, low=p.low, high=p.high) for p in info.parameters)


@dataclass(frozen=True)
class PathSpec:
    min_sun_distance_au: float = 0.0


@dataclass(frozen=True)
class CoastingSpec:
    allowed: bool = True


@dataclass(frozen=True)
class SolverSpec:
    """Transcription and IPOPT settings (every key: :data:`SOLVER_KEYS`).

    ``segments``: collocation segments of the relaxed solve (the phased re-solve splits them over
    the phases in proportion to their durations); ``mesh_spacing`` "sundman" spaces them evenly in
    dt / r^(3/2) of the guess, for transfers that dive toward the Sun and then go far out;
    ``continuation_steps`` = n > 0 solves first with 2^n, 2^(n-1), ... times the characteristic
    acceleration; ``replay_tol_km``, ``replay_tol_m_s``, ``replay_tol_days``: what a replayed plan
    must meet to count as verified (:mod:`esail_opt.nav.verify`). ``ipopt``: IPOPT options among
    those :mod:`esail_opt.ocp.ipopt_options` allows (an immutable table).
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
    search: str = "quick"
    ipopt: FrozenDict = field(default_factory=FrozenDict)

    def __post_init__(self) -> None:
        if not isinstance(self.ipopt, FrozenDict):
            object.__setattr__(self, "ipopt", frozen(self.ipopt) if isinstance(self.ipopt, dict) else self.ipopt)


_DATACLASS_SECTIONS = {
    "path": (PathSpec, PATH_KEYS),
    "coasting": (CoastingSpec, COASTING_KEYS),
    "solver": (SolverSpec, SOLVER_KEYS),
}
_GENERIC_SECTIONS = {"departure": EndpointSpec, "arrival": EndpointSpec, "sail": SailSpec, "objective": ObjectiveSpec}
SECTIONS = ("departure", "arrival", "sail", "path", "coasting", "objective", "solver")
REQUIRED_SECTIONS = ("departure", "arrival", "sail")
_REQUIRED_TEXT = {
    "departure": 'where the transfer starts, e.g. [departure] kind = "circular", radius_au = 1.0',
    "arrival": 'where it ends, e.g. [arrival] kind = "circular", radius_au = 1.524',
    "sail": 'the sail, e.g. [sail] law = "cone", characteristic_acceleration_mm_s2 = 0.5',
}


@dataclass(frozen=True)
class Problem:
    """An E-sail transfer. Build it with :meth:`from_file`, :meth:`from_dict` or directly; it validates itself.

    ``departure``, ``arrival`` and ``sail`` are required. After validation every section holds its
    kind's (or law's) keys with their defaults filled in.
    """

    name: str = "unnamed"
    description: str = ""
    frame: str = "planar"
    ephemeris: str = "standish"
    ephemeris_kernel: str = ""
    # required: a problem without them is refused when it is made, so a Problem always has all three
    departure: EndpointSpec = None  # type: ignore[assignment]
    arrival: EndpointSpec = None  # type: ignore[assignment]
    sail: SailSpec = None  # type: ignore[assignment]
    path: PathSpec = PathSpec()
    coasting: CoastingSpec = CoastingSpec()
    objective: ObjectiveSpec = ObjectiveSpec()
    solver: SolverSpec = SolverSpec()
    source: str = "<python>"

    def __post_init__(self) -> None:
        self.validate()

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
            raise ProblemError(
                f"{path}: not a text file in UTF-8 (byte {exc.start}: {exc.reason}); a problem is a TOML file"
            ) from exc
        except tomllib.TOMLDecodeError as exc:
            raise ProblemError(f"{path}: not valid TOML: {exc}") from exc
        except RecursionError as exc:
            raise ProblemError(f"{path}: not a problem file: its tables or arrays are nested too deeply") from exc
        except OSError as exc:
            raise ProblemError(f"{path}: cannot be read ({exc.strerror or exc})") from exc
        for item in overrides or []:
            apply_override(data, item, str(path))
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>") -> "Problem":
        """Build and validate a problem from nested dictionaries (the TOML layout)."""
        if not isinstance(data, dict):
            raise ProblemError(f"{source}: a problem is a table of sections, got {type(data).__name__}")
        kwargs: dict[str, Any] = {"source": source}
        top = {k.name: k for k in TOP_KEYS}
        for key, value in data.items():
            if key in top:
                kwargs[key] = top[key].coerce(value, key, source)
            elif key in _DATACLASS_SECTIONS or key in _GENERIC_SECTIONS:
                if not isinstance(value, dict):
                    raise ProblemError(f"{source}: '{key}' must be a table [{key}], got {value!r:.60}")
                kwargs[key] = _build_section(key, value, source)
            else:
                allowed = ", ".join([k.name for k in TOP_KEYS] + list(SECTIONS))
                raise ProblemError(f"{source}: unknown key '{key}'; allowed top-level keys: {allowed}")
        return cls(**kwargs)

    def with_overrides(self, overrides: list[str]) -> "Problem":
        """A copy with ``section.key=value`` overrides applied (validated)."""
        data = self.to_dict()
        for item in overrides:
            apply_override(data, item, self.source)
        return Problem.from_dict(data, source=self.source)

    def to_dict(self) -> dict:
        """The problem in the TOML layout (only the keys that are set)."""
        out: dict[str, Any] = {k.name: getattr(self, k.name) for k in TOP_KEYS}
        for key in SECTIONS:
            section = getattr(self, key)
            if section is None:
                continue
            if isinstance(section, Section):
                out[key] = thawed(section.values())
            else:
                out[key] = {f.name: thawed(getattr(section, f.name)) for f in fields(section)}
        return out

    def to_toml(self) -> str:
        """The problem as the text of a TOML problem file (reading it back gives an equal problem)."""
        from esail_opt.ocp.toml_text import toml_text

        return toml_text(self.to_dict())

    def write_toml(self, path: str | Path) -> Path:
        """Write :meth:`to_toml` to ``path`` (whole or not at all); return the path."""
        from esail_opt.io_atomic import write_text_atomic

        return write_text_atomic(path, self.to_toml())

    # --- validation -------------------------------------------------------------------------------
    def validate(self) -> None:
        """Raise :class:`ProblemError` naming the key, value and what is allowed; fill in defaults."""
        src = self.source
        for key in TOP_KEYS:
            value = getattr(self, key.name)
            key.coerce(value, key.name, src)
            key.check(value, key.name, src)
        for name, limit in (("name", 100), ("description", 1000)):
            text = getattr(self, name)
            if len(text) > limit or any(not c.isprintable() for c in text):
                raise ProblemError(
                    f"{src}: {name} = {text[:60]!r}{'...' if len(text) > 60 else ''} must be printable text "
                    f"of at most {limit} characters (no newlines or control characters)"
                )
        for section, (cls, keys) in _DATACLASS_SECTIONS.items():
            spec = getattr(self, section)
            if not isinstance(spec, cls):
                raise ProblemError(f"{src}: {section} must be a {cls.__name__}, got {type(spec).__name__}")
            for key in keys:
                key.check(getattr(spec, key.name), f"{section}.{key.name}", src)
        validate_ipopt_options(dict(self.solver.ipopt), src)
        if self.sail is not None:
            object.__setattr__(self, "sail", self._validated_sail())
        for role in ("departure", "arrival"):
            if getattr(self, role) is not None:
                object.__setattr__(self, role, self._validated_endpoint(role))
        for section in REQUIRED_SECTIONS:
            if getattr(self, section) is None:
                raise ProblemError(f"{src}: [{section}] is required: {_REQUIRED_TEXT[section]}")
        object.__setattr__(self, "objective", self._validated_objective())
        if self.sail.cutoff_date is not None and not self.departure_date:
            raise ProblemError(
                f"{src}: sail.cutoff_date = {self.sail.cutoff_date!r} needs a dated departure "
                "(departure.date); without one, cut off by sail.cutoff_sun_distance_au"
            )
        if self.frame == "planar" and self.solver.coordinates != "auto":
            raise ProblemError(
                f"{src}: solver.coordinates = '{self.solver.coordinates}' needs frame = '3d'; planar "
                "problems use polar coordinates ('auto')"
            )
        if self.solver.continuation_steps and self.sail.max_voltage_kv is not None:
            raise ProblemError(
                f"{src}: solver.continuation_steps = {self.solver.continuation_steps} needs a sail given by "
                "characteristic_acceleration_mm_s2, not by a physical design (max_voltage_kv)"
            )
        self._validate_ephemeris()

    def _validated_endpoint(self, role: str) -> EndpointSpec:
        cls, values = endpoint_section(getattr(self, role), role, self.frame, self.source)
        cls.check(values, self, role, self.source)
        return EndpointSpec(**values)

    def _validated_sail(self) -> SailSpec:
        return sail_section(self.sail, self.source)

    def _validated_objective(self) -> ObjectiveSpec:
        cls, values = objective_section(self.objective, self.source)
        cls.check(values, self, self.source)
        return ObjectiveSpec(**values)

    def _validate_ephemeris(self) -> None:
        src = self.source
        if self.ephemeris_kernel and self.ephemeris != "spk":
            raise ProblemError(
                f"{src}: ephemeris_kernel = {self.ephemeris_kernel!r} applies to ephemeris = 'spk' only "
                f"(ephemeris = {self.ephemeris!r})"
            )
        if self.ephemeris == "standish":
            return
        from esail_opt.astro import jpl

        if self.ephemeris == "de421" and not jpl.available():
            raise ProblemError(
                f"{src}: ephemeris = 'de421' needs the optional packages jplephem and de421: {jpl.INSTALL_HINT}"
            )
        if self.ephemeris == "spk":
            if not self.ephemeris_kernel:
                raise ProblemError(
                    f"{src}: ephemeris = 'spk' needs ephemeris_kernel, the path of an SPK kernel of the "
                    "planets (a JPL planetary kernel such as de440s.bsp)"
                )
            if not jpl.reader_available():
                raise ProblemError(f"{src}: ephemeris = 'spk' needs the optional package jplephem: {jpl.INSTALL_HINT}")
        planets = [
            self.endpoint(role).name
            for role in ("departure", "arrival")
            if self.endpoint_class(role).uses_planet_ephemeris and self.endpoint(role).small_body is None
        ]
        if not planets:
            return
        from esail_opt.astro.ephemeris import iso_from_jd

        source = self.ephemeris_source
        start, end = self.ephemeris_span_jd()
        for planet in planets:
            try:
                first_jd, last_jd = jpl.coverage_jd(planet, source)
            except ProblemError as exc:
                raise ProblemError(f"{src}: {exc}") from None
            if start < first_jd or end > last_jd:
                first, last = iso_from_jd(first_jd)[:10], iso_from_jd(last_jd)[:10]
                raise ProblemError(
                    f"{src}: ephemeris = {self.ephemeris!r} covers {first} .. {last} for {planet}, but this problem's dates "
                    f"reach {iso_from_jd(start)[:10]} .. {iso_from_jd(end)[:10]} (departure.date + departure.window_days + "
                    "solver.max_tf_days); lower solver.max_tf_days, move the date, or use ephemeris = 'standish'"
                )

    @property
    def ephemeris_source(self) -> str:
        """Where the JPL reader takes planets from: "de421", or the SPK kernel's absolute path (``ephemeris = "spk"``).

        A relative ``ephemeris_kernel`` is the file of that name beside the problem file when there is
        one there, else in the current folder (a shipped problem with ``--set ephemeris_kernel=...``).
        """
        if self.ephemeris != "spk":
            return self.ephemeris
        from esail_opt.ocp.endpoints.kernel_body import resolved_kernel

        return resolved_kernel(self.ephemeris_kernel, self.source)

    # --- what the endpoints say -------------------------------------------------------------------------
    def endpoint_class(self, role: str):
        """The endpoint kind class of ``role`` ("departure" or "arrival")."""
        return endpoint_registry.ENDPOINTS[getattr(self, role).kind]

    def endpoint(self, role: str):
        """The resolved endpoint of ``role``: an instance of its kind, bound to this problem."""
        return self.endpoint_class(role)(self, role, getattr(self, role).values())

    @property
    def departure_date(self) -> str | None:
        """The calendar date of the departure (the start of its window when it is free), if the problem has one."""
        spec = self.departure
        if spec is None or spec.kind not in endpoint_registry.ENDPOINTS:
            return None
        return endpoint_registry.ENDPOINTS[spec.kind].calendar_date(spec.values(), "departure")

    @property
    def epoch_jd(self) -> float:
        """Julian date of the problem's epoch, t = 0: the departure date, or J2000 when the problem has none."""
        from esail_opt.astro.ephemeris import jd_from_iso

        date = self.departure_date
        return jd_from_iso(date) if date else J2000_JD

    @property
    def departure_window_days(self) -> float:
        return self.endpoint_class("departure").window_days(self.departure.values(), "departure")

    @property
    def has_free_departure_date(self) -> bool:
        return self.departure_window_days > 0

    @property
    def is_dated(self) -> bool:
        """Whether the problem's times are calendar dates (a dated departure or a moving endpoint)."""
        return bool(self.departure_date) or any(self.endpoint_class(r).moving for r in ("departure", "arrival"))

    def ephemeris_span_jd(self) -> tuple[float, float]:
        """First and last Julian date a planet may be needed at: the epoch to the window's end plus ``solver.max_tf_days``."""
        start = self.epoch_jd
        return start, start + self.departure_window_days + self.solver.max_tf_days


def endpoint_section(spec, role: str, frame: str, src: str):
    """The kind class of an endpoint section and its keys with defaults filled in, checked on their own.

    What the kind checks against the rest of the problem (``cls.check``) is left to the caller.
    """
    if not isinstance(spec, EndpointSpec):
        raise ProblemError(f"{src}: {role} must be an EndpointSpec, got {type(spec).__name__}")
    cls = endpoint_registry.endpoint_kind(spec.kind, role, frame, src)
    keys = cls.keys(role)
    _refuse_keys_that_do_not_apply(src, role, spec, keys, f"{role}.kind = '{spec.kind}'")
    values = {"kind": spec.kind}
    for key in keys:
        value = spec.get(key.name, key.default)
        key.check(value, f"{role}.{key.name}", src)
        values[key.name] = value
    return cls, frozen(values)


def sail_section(sail, src: str) -> SailSpec:
    """The sail section with its law's keys and defaults filled in, checked (it depends on no other section)."""
    if not isinstance(sail, SailSpec):
        raise ProblemError(f"{src}: sail must be a SailSpec, got {type(sail).__name__}")
    law_key = SAIL_KEYS[0]
    law = sail.get("law", law_key.default)
    law_key.check(law, "sail.law", src)
    keys = SAIL_KEYS + _law_keys(law_registry.law_info(law))
    _refuse_keys_that_do_not_apply(src, "sail", sail, keys, f"sail.law = '{law}'")
    values = {}
    for key in keys:
        value = sail.get(key.name, key.default)
        key.check(value, f"sail.{key.name}", src)
        values[key.name] = value
    a_c, volts = values["characteristic_acceleration_mm_s2"], values["max_voltage_kv"]
    if a_c is not None and volts is not None:
        raise ProblemError(
            f"{src}: sail.characteristic_acceleration_mm_s2 = {a_c!r} and sail.max_voltage_kv = "
            f"{volts!r}: give the acceleration or the physical design, not both"
        )
    if a_c is None and volts is None:
        raise ProblemError(
            f"{src}: sail.characteristic_acceleration_mm_s2 is required (the acceleration at 1 au, "
            "mm/s^2; allowed: (0.001, 100.0]), or a physical design: sail.max_voltage_kv with "
            "sail.payload_fraction"
        )
    if volts is None and values["payload_fraction"] is not None:
        raise ProblemError(
            f"{src}: sail.payload_fraction = {values['payload_fraction']!r} needs sail.max_voltage_kv "
            "(a physical design); with characteristic_acceleration_mm_s2 leave it out"
        )
    if values["cutoff_sun_distance_au"] is not None and values["cutoff_date"] is not None:
        raise ProblemError(
            f"{src}: sail.cutoff_sun_distance_au = {values['cutoff_sun_distance_au']!r} and "
            f"sail.cutoff_date = {values['cutoff_date']!r}: give one cut-off, not both"
        )
    if volts is not None and values["payload_fraction"] is None:
        values["payload_fraction"] = 0.0
    return SailSpec(**values)


def objective_section(spec, src: str):
    """The objective's class and its keys with defaults filled in (its checks against the problem: the caller's)."""
    if not isinstance(spec, ObjectiveSpec):
        raise ProblemError(f"{src}: objective must be an ObjectiveSpec, got {type(spec).__name__}")
    kind = spec.get("kind", "minimum_time")
    cls = objective_registry.objective_kind(kind, src)
    keys = cls.keys()
    _refuse_keys_that_do_not_apply(src, "objective", spec, keys, f"objective.kind = '{kind}'")
    values = {"kind": kind}
    for key in keys:
        value = spec.get(key.name, key.default)
        key.check(value, f"objective.{key.name}", src)
        values[key.name] = value
    return cls, frozen(values)


def _refuse_keys_that_do_not_apply(source: str, section: str, spec: Section, keys, owner: str) -> None:
    names = [k.name for k in keys]
    for key, value in spec.values().items():
        if key not in names and key != "kind" and not (section == "sail" and key == "law"):
            raise ProblemError(
                f"{source}: {section}.{key} = {value!r:.60} does not apply to {owner}; its keys: "
                f"{', '.join(names) or '(none)'}"
            )


def section_keys(section: str) -> dict[str, Key]:
    """Every key a section may hold (of any kind or law), by name; the type that reads it."""
    if section in _DATACLASS_SECTIONS:
        return {k.name: k for k in _DATACLASS_SECTIONS[section][1]}
    if section == "sail":
        return _union(list(SAIL_KEYS) + [k for i in law_registry.LAWS.values() for k in _law_keys(i)])
    kind = Key("kind", TEXT, "the kind of this section")
    if section == "objective":
        return _union([kind] + [k for c in objective_registry.OBJECTIVES.values() for k in c.keys()])
    return _union(
        [kind] + [k for c in endpoint_registry.ENDPOINTS.values() if section in c.roles for k in c.keys(section)]
    )


def problem_keys() -> dict[str, dict[str, Key]]:
    """Every key of a problem file, by section ("" for the top level): the schema the reference documents."""
    out = {"": {k.name: k for k in TOP_KEYS}}
    out.update({s: section_keys(s) for s in SECTIONS})
    return out


def _build_section(section: str, values: dict, source: str):
    known = section_keys(section)
    kwargs = {}
    for key, value in values.items():
        if key not in known:
            raise ProblemError(
                f"{source}: unknown key '{section}.{key}'; allowed keys in [{section}]: {', '.join(known)}"
            )
        kwargs[key] = known[key].coerce(value, f"{section}.{key}", source)
    if section in _GENERIC_SECTIONS:
        return _GENERIC_SECTIONS[section](**kwargs)
    cls = _DATACLASS_SECTIONS[section][0]
    return cls(**kwargs)


def apply_override(data: dict, item: str, source: str) -> None:
    """Apply one ``section.key=value`` override (value read as a TOML literal, else a string).

    Changing an endpoint's or the objective's ``kind`` (or the sail's ``law``) removes the keys of
    the section that the new kind does not take, so that ``--set arrival.kind="body" --set
    arrival.body="mars"`` turns a circular arrival into a planet.
    """
    if not isinstance(item, str) or "=" not in item:
        raise ProblemError(f"{source}: override {item!r} must read section.key=value")
    key, raw = item.split("=", 1)
    key = key.strip()
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    except RecursionError:
        raise ProblemError(f"{source}: override {key!r}: the value is nested too deeply") from None
    parts = key.split(".")
    top = [k.name for k in TOP_KEYS]
    if len(parts) == 1:
        if key not in top:
            raise ProblemError(
                f"{source}: override key '{key}' unknown; use section.key (sections: {', '.join(SECTIONS)})"
            )
        data[key] = value
        return
    if len(parts) != 2 or parts[0] not in SECTIONS:
        raise ProblemError(f"{source}: override key '{key}' unknown; sections: {', '.join(SECTIONS)}")
    section, name = parts
    known = section_keys(section)
    if name not in known:
        raise ProblemError(f"{source}: unknown key '{key}'; allowed keys in [{section}]: {', '.join(known)}")
    table = data.setdefault(section, {})
    if not isinstance(table, dict):
        raise ProblemError(f"{source}: '{section}' must be a table [{section}], got {table!r:.60}")
    if (name == "kind" or (section == "sail" and name == "law")) and table.get(name) != value:
        keep = set(_keys_of_new_kind(section, value)) | {name}
        for old in [k for k in table if k not in keep]:
            del table[old]
    table[name] = value


def _keys_of_new_kind(section: str, kind) -> tuple[str, ...]:
    """The keys the section takes once its kind (or law) is ``kind`` (all of them when it is unknown)."""
    try:
        if section == "sail":
            return tuple(k.name for k in SAIL_KEYS + _law_keys(law_registry.law_info(kind)))
        if section == "objective":
            return tuple(k.name for k in objective_registry.OBJECTIVES[kind].keys())
        cls = endpoint_registry.ENDPOINTS[kind]
        return tuple(k.name for k in cls.keys(section))
    except (KeyError, TypeError):
        return tuple(section_keys(section))


__all__ = [
    "CoastingSpec",
    "EndpointSpec",
    "ObjectiveSpec",
    "PathSpec",
    "Problem",
    "SailSpec",
    "SolverSpec",
    "apply_override",
    "endpoint_section",
    "objective_section",
    "problem_keys",
    "sail_section",
    "section_keys",
]
