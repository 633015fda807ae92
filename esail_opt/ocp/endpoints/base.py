"""The contract of an endpoint kind: what a departure or an arrival condition must say about itself.

An endpoint kind is a class derived from :class:`EndpointKind` and registered under the name that
problem files give it (``[arrival] kind = "..."``; :func:`esail_opt.ocp.endpoints.register_endpoint`).
It owns every rule of its kind, so that nothing else in esail_opt compares kind names:

* **its keys** (:meth:`EndpointKind.keys`, :class:`~esail_opt.ocp.schema.Key` descriptors: type,
  unit, default, range, documentation), the roles and frames it allows, and checks that involve
  several keys (:meth:`EndpointKind.check`);
* **the NLP**: its boundary constraints on the state at the phase's end (:meth:`constraint`), the
  numbers those constraints compare with as NLP parameters (:meth:`data`: a sweep over them
  re-solves a built NLP), named quantities for objectives (:meth:`quantities`), and its share of
  the NLP cache key (:meth:`cache_key`: everything that shapes the expressions and is not a parameter);
* **guesses**: a state at a time (:meth:`guess_state`) and a mean Sun distance (:meth:`mean_radius_au`);
* **the plan**: its target (:meth:`plan_target`, a JSON-ready dict), and, as class methods keyed by
  :attr:`target_kind`, everything the replay and the ensembles do with that target: its fields and
  their check, its state at a time, the arrival miss and whether a miss meets the replay tolerance,
  the track a Monte Carlo flight approaches and the body it approaches (size and gravity);
* **reports**: what a solution's summary says about the arrival (:meth:`report`) and the labels of
  its figures (:meth:`label`, :meth:`radius_au`, :meth:`elements_at`).

Units: canonical (au, TU, mu = 1) inside the NLP (states in the model's coordinates or Cartesian,
times in TU after the problem's epoch); SI in plans and misses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import PlanError
from esail_opt.ocp.schema import Key
from esail_opt.units import DAY_S, MU_SUN_M3_S2

DEPARTURE, ARRIVAL = "departure", "arrival"
PLANAR, SPATIAL = "planar", "3d"


@dataclass(frozen=True)
class BoundaryContext:
    """What a boundary constraint is written in: the state at the boundary and its time, as CasADi symbols.

    ``x`` is the model state (planar: polar r, theta, v_r, v_theta; 3-D: modified equinoctial or
    Cartesian), ``cartesian`` the same state as a Cartesian 6-vector (canonical), ``t`` the time in TU
    after the problem's epoch, ``t_ephemeris`` the same instant in TU after the epoch the endpoint's
    state function was built for (a built NLP is re-solved for other epochs), ``data`` the endpoint's
    NLP parameters (the symbols that stand for :meth:`EndpointKind.data`).
    """

    x: Any
    cartesian: Any
    t: Any
    t_ephemeris: Any
    data: Any
    planar: bool


@dataclass(frozen=True)
class Boundary:
    """Constraints g with lower <= g <= upper (equalities: lower = upper)."""

    g: Any
    lower: tuple
    upper: tuple

    @classmethod
    def equal(cls, g) -> "Boundary":
        n = g.shape[0]
        return cls(g, (0.0,) * n, (0.0,) * n)


@dataclass(frozen=True)
class ArrivalMiss:
    """How a replayed (or flown) final state misses a plan's target, in SI.

    ``time_days`` is the arrival-time error where the target is a condition met at some time (a Sun
    distance): positive when the flight arrives late. ``extra`` holds what the target kind reports
    besides (for a flyby, the arrival hyperbolic excess speed).
    """

    position_m: float
    velocity_m_s: float
    time_days: float | None = None
    extra: Mapping = field(default_factory=dict)


@dataclass(frozen=True)
class TargetBody:
    """Gravity and size of the body an arrival approaches (for closest approaches and arrival classes)."""

    name: str
    gm_m3_s2: float
    radius_m: float


class EndpointKind:
    """Base class of the endpoint kinds (see the module docstring for the contract)."""

    kind: ClassVar[str] = ""
    summary: ClassVar[str] = ""  # one line: what the kind means
    roles: ClassVar[tuple[str, ...]] = (DEPARTURE, ARRIVAL)
    frames: ClassVar[tuple[str, ...]] = (PLANAR, SPATIAL)
    target_kind: ClassVar[str | None] = None  # the plan target kind it writes (arrivals)
    target_fields: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = ((), ())  # (required, optional)
    moving: ClassVar[bool] = False  # whether its state is a function of time (planets, small bodies)
    uses_planet_ephemeris: ClassVar[bool] = (
        False  # whether the problem's ephemeris (standish, de421, spk) must cover it
    )
    quantity_names: ClassVar[tuple[str, ...]] = ()  # the names :meth:`quantities` gives (objectives check them)
    rendezvous_statistics: ClassVar[bool] = True  # whether ensembles may grade its arrivals (distance, relative speed)
    template_kind: ClassVar[str] = "circular"  # the arrival kind of the planar template of a 3-D guess
    guess: ClassVar[str] = "spiral"  # the family of initial guesses (esail_opt.ocp.guess): "spiral" or "outbound"

    # --- the problem file -------------------------------------------------------------------------
    @classmethod
    def keys(cls, role: str) -> tuple[Key, ...]:
        """The keys of this kind in the ``role`` section (besides ``kind``)."""
        return ()

    @classmethod
    def check(cls, values: Mapping, problem, role: str, source: str) -> None:
        """Checks across keys, after each key has passed its own (raise ProblemError)."""

    @classmethod
    def calendar_date(cls, values: Mapping, role: str) -> str | None:
        """The calendar date (ISO) this endpoint fixes, if any (the problem's epoch comes from it)."""
        return values.get("date") or None

    @classmethod
    def window_days(cls, values: Mapping, role: str) -> float:
        """Days of free departure after the date (0: the date is fixed)."""
        return 0.0

    # --- a resolved endpoint ------------------------------------------------------------------------
    def __init__(self, problem, role: str, values: Mapping):
        self.problem = problem
        self.role = role
        self.values = values
        self.planar = problem.frame == PLANAR
        self.epoch_jd = problem.epoch_jd
        self.state_function = None  # moving kinds: CasADi Function t [TU after the epoch] -> canonical 6-state
        self.ephemeris = ""  # where a moving endpoint's states come from (part of the cache key)

    def __getitem__(self, key: str):
        return self.values[key]

    def state_at(self, t_tu: float) -> np.ndarray:
        """The canonical Cartesian 6-state at ``t_tu`` TU after the epoch (moving kinds)."""
        if self.state_function is None:
            raise ValueError(f"{self.kind} endpoint has no state of its own at a time")
        return np.array(self.state_function(t_tu)).ravel()

    def cache_key(self) -> tuple:
        """What shapes the NLP's expressions (not its parameters): two endpoints with equal keys share a built NLP."""
        return (self.kind, self.role, self.planar)

    def data(self) -> np.ndarray:
        """The numbers the constraints compare with, passed to a built NLP as parameters."""
        return np.zeros(0)

    def constraint(self, ctx: BoundaryContext) -> Boundary:
        """The boundary constraints at the start (departure) or end (arrival) of the transfer."""
        raise NotImplementedError

    def quantities(self, ctx: BoundaryContext) -> dict:
        """Named expressions at the boundary that an objective may use (e.g. ``v_inf_squared``)."""
        return {}

    def guess_state(self, t_tu: float, radius_hint: float) -> np.ndarray:
        """A state of the endpoint at ``t_tu`` for initial guesses (planar: polar; 3-D: Cartesian, canonical)."""
        raise NotImplementedError

    def guess_reached(self):
        """Outbound guesses: a function of the canonical Cartesian state that crosses zero where this arrival's
        condition is met (None: where the Sun distance :meth:`mean_radius_au` is reached)."""
        return None

    def mean_radius_au(self) -> float:
        """A representative Sun distance (the planar template of a 3-D transfer is built between these)."""
        x = self.guess_state(0.0, 1.0)
        return float(x[0] if self.planar else np.linalg.norm(x[:3]))

    def report(self, cartesian: np.ndarray, t_tu: float) -> dict:
        """Keys the solution's summary adds for this endpoint, from the final (or first) Cartesian state."""
        return {}

    def plan_target(self) -> dict:
        """The plan's target (arrivals): ``{"kind": target_kind, ...}`` in SI."""
        raise NotImplementedError(f"{self.kind!r} is not an arrival kind")

    def label(self) -> str:
        """A short human name of the endpoint (figures, messages)."""
        return self.kind

    def radius_au(self) -> float | None:
        """The Sun distance the endpoint lies at (circular orbits, Sun distances), else None."""
        return None

    def elements_at(self, jd: float):
        """The orbit the endpoint moves on at ``jd`` (OrbitalElements), else None."""
        return None

    # --- the plan's target (class methods: a plan holds only the dict) -----------------------------
    @classmethod
    def check_target(cls, target: Mapping, check) -> None:
        """Validate a plan's target dict beyond its fields (``check`` is the plan's checker: bad, real, vector)."""

    @classmethod
    def target_state(cls, target: Mapping, epoch_jd: float, t_s: float) -> np.ndarray:
        """The target's state (m, m/s) at ``t_s`` after the plan's epoch."""
        raise PlanError(f"plan: target kind {target['kind']!r} has no state of its own")

    @classmethod
    def measure_miss(cls, target: Mapping, epoch_jd: float, t_s: float, state: np.ndarray) -> ArrivalMiss:
        """The miss of a final state (m, m/s) at ``t_s``: position and velocity against the target's state."""
        x = cls.target_state(target, epoch_jd, t_s)
        return ArrivalMiss(float(np.linalg.norm(state[:3] - x[:3])), float(np.linalg.norm(state[3:] - x[3:])))

    @classmethod
    def meets(cls, miss: ArrivalMiss, tolerance) -> bool:
        """Whether a miss meets the replay tolerance (position_km, velocity_m_s, arrival_days)."""
        return miss.position_m / 1e3 <= tolerance.position_km and miss.velocity_m_s <= tolerance.velocity_m_s

    @classmethod
    def target_text(cls, target: Mapping) -> str:
        """What the target is and how its miss is measured, for a figure (a line or three)."""
        return "target: the fixed arrival state"

    @classmethod
    def tolerance_text(cls, tolerance) -> str:
        return f"{tolerance.position_km:g} km and {tolerance.velocity_m_s:g} m/s"

    @classmethod
    def miss_text(cls, miss: ArrivalMiss) -> str:
        """A replayed miss as the verification message prints it."""
        if miss.time_days is not None:
            return f"{miss.time_days:+.2f} days of arrival time"
        return f"{miss.position_m / 1e3:.3f} km, {miss.velocity_m_s:.4f} m/s"

    @classmethod
    def track(cls, target: Mapping, plan, times_s: np.ndarray) -> np.ndarray:
        """The target's states (6, n) at the times, for closest approaches of flights."""
        return np.column_stack([cls.target_state(target, plan.epoch_jd, t) for t in times_s])

    @classmethod
    def body(cls, target: Mapping) -> TargetBody | None:
        """The body an arrival approaches (None: no body, e.g. a Sun distance)."""
        return None


# --- shared pieces of the kinds ----------------------------------------------------------------------


def circular_state(radius_au: float, planar: bool) -> np.ndarray:
    """The canonical state on a circular ecliptic orbit at longitude 0 (planar: polar; 3-D: Cartesian)."""
    v = 1.0 / math.sqrt(radius_au)
    return np.array([radius_au, 0.0, 0.0, v]) if planar else np.array([radius_au, 0.0, 0.0, 0.0, v, 0.0])


def canonical_state(position_m, velocity_m_s) -> np.ndarray:
    return np.concatenate([np.asarray(position_m) / CANONICAL.length_m, np.asarray(velocity_m_s) / CANONICAL.speed_m_s])


def si_state(x: np.ndarray) -> np.ndarray:
    return np.concatenate([np.asarray(x[:3]) * CANONICAL.length_m, np.asarray(x[3:6]) * CANONICAL.speed_m_s])


def circular_velocity_miss(state: np.ndarray, radius_m: float) -> tuple[float, float]:
    """Radius error (m) and velocity error (m/s) of a state against the circular orbit through it."""
    pos, vel = state[:3], state[3:]
    r = float(np.linalg.norm(pos))
    h = np.cross(pos, vel)
    t_hat = np.cross(h / np.linalg.norm(h), pos / r)
    v_circ = math.sqrt(MU_SUN_M3_S2 / radius_m) * t_hat
    return abs(r - radius_m), float(np.linalg.norm(vel - v_circ))


def time_to_radius_days(state: np.ndarray, radius_m: float) -> float:
    """Days until the radial motion of ``state`` (m, m/s) reaches ``radius_m`` (positive: still short of it)."""
    pos, vel = state[:3], state[3:]
    r = float(np.linalg.norm(pos))
    radial_speed = float(np.dot(pos, vel) / r)
    return (radius_m - r) / radial_speed / DAY_S


__all__ = [
    "ARRIVAL",
    "DEPARTURE",
    "PLANAR",
    "SPATIAL",
    "ArrivalMiss",
    "Boundary",
    "BoundaryContext",
    "EndpointKind",
    "TargetBody",
    "canonical_state",
    "circular_state",
    "circular_velocity_miss",
    "si_state",
    "time_to_radius_days",
]
