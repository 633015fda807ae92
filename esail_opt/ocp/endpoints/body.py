"""A body by name: a planet of the problem's ephemeris or a small body of the shipped catalogue (rendezvous).

Departure: the spacecraft starts at the planet's heliocentric state at ``date``, or at a date free
in [date, date + window_days]; with a launcher (``c3_km2_s2``) it starts at the planet's position
with a hyperbolic excess speed of at most sqrt(C3) in a free direction (the patched-conic view of a
launch: the escape from the planet's sphere of influence takes no time). Arrival: it ends at the planet's state (position and velocity) at the
arrival date, free or fixed by ``date``. Planets come from ``ephemeris`` (Standish's mean elements,
JPL's DE421, or an SPK kernel of the user's); the plan's target names which (and the kernel's path), so the replay measures the miss against the planet
the optimizer aimed at. Ensembles approach the planet with its own radius and gravity.

A small body of the catalogue (:mod:`esail_opt.astro.small_bodies`: ``body = "apophis"``) moves on
its catalogue elements by two-body motion; its plan target is the ``elements`` kind with those
elements, so a plan does not depend on the catalogue it was made with.
"""

from __future__ import annotations

from typing import ClassVar

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.ocp.endpoints.base import Boundary, TargetBody
from esail_opt.ocp.endpoints.moving import ARRIVAL_DATE, MovingBody
from esail_opt.ocp.schema import DATE, FLOAT, TEXT, Key


def _planets() -> tuple:
    from esail_opt.astro.ephemeris import PLANETS

    return PLANETS


def _bodies() -> tuple:
    from esail_opt.astro.small_bodies import small_body_names

    return _planets() + small_body_names()


BODY = Key(
    "body",
    TEXT,
    "a planet or a small body of the catalogue (lower case; esail-opt bodies lists them)",
    required=True,
    choices=_bodies,
)
DEPARTURE_DATE = Key("date", DATE, "departure date (ISO); with window_days the first date of the window", required=True)
C3 = Key(
    "c3_km2_s2",
    FLOAT,
    "the launcher's characteristic energy: the departure's hyperbolic excess speed squared "
    "relative to the planet, its direction free (absent: leave with the planet's velocity)",
    low=0.0,
    high=400.0,
)
WINDOW = Key(
    "window_days",
    FLOAT,
    "days after date in which the departure date is free (0: fixed)",
    default=0.0,
    low=0.0,
    high=20000.0,
)


class Planet(MovingBody):
    kind = "body"
    summary = "a planet or a catalogued small body at the departure or arrival date (rendezvous; 3-D)"
    target_kind = "planet"
    target_fields: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = (("name",), ("ephemeris", "kernel"))
    uses_planet_ephemeris = True

    @classmethod
    def keys(cls, role):
        return (BODY, DEPARTURE_DATE, WINDOW, C3) if role == "departure" else (BODY, ARRIVAL_DATE)

    @property
    def c3(self) -> float | None:
        """The launcher's C3 in canonical units (speed squared), or None: no launcher."""
        v = self.values.get("c3_km2_s2") if self.role == "departure" else None
        return None if v is None else float(v) * 1e6 / CANONICAL.speed_m_s**2

    def cache_key(self):
        return super().cache_key() + (self.c3 is not None,)

    def data(self):
        return np.concatenate([super().data(), [] if self.c3 is None else [self.c3]])

    def constraint(self, ctx):
        if self.c3 is None:
            return super().constraint(ctx)
        body = self.state_function(ctx.t_ephemeris)  # at the body, with a hyperbolic excess |v_inf|^2 <= C3
        g = ca.vertcat(ctx.cartesian[0:3] - body[0:3], ca.sumsqr(ctx.cartesian[3:6] - body[3:6]) - ctx.data[-1])
        return Boundary(g, (0.0, 0.0, 0.0, -ca.inf), (0.0, 0.0, 0.0, 0.0))

    def guess_state(self, t_tu, radius_hint):
        x = self.state_at(t_tu)
        if self.c3 is not None:  # the launcher's excess along the planet's motion: the fastest start outward
            v = x[3:6]
            x = np.concatenate([x[:3], v * (1.0 + np.sqrt(self.c3) / np.linalg.norm(v))])
        return x

    def report(self, cartesian, t_tu):
        if self.c3 is None:
            return {}
        v_inf = self.relative_speed_km_s(cartesian, t_tu)
        return {"departure_v_inf_km_s": v_inf, "departure_c3_km2_s2": v_inf**2}

    @classmethod
    def window_days(cls, values, role):
        return float(values.get("window_days") or 0.0) if role == "departure" else 0.0

    @property
    def name(self) -> str:
        return str(self["body"]).lower()

    @classmethod
    def orbit_elements(cls, values):
        from esail_opt.astro.small_bodies import find_small_body

        name = str(values.get("body", "")).lower()
        entry = None if name in _planets() else find_small_body(name)
        return None if entry is None else entry.elements()

    @property
    def small_body(self):
        """The catalogue entry of a small body (:class:`~esail_opt.astro.small_bodies.SmallBodyEntry`), else None."""
        from esail_opt.astro.small_bodies import find_small_body

        return None if self.name in _planets() else find_small_body(self.name)

    def build_state_function(self):
        from esail_opt.astro.symbolic_ephemeris import body_state_function, planet_state_function

        entry = self.small_body
        if entry is not None:
            self.ephemeris = "catalogue"
            return body_state_function(entry.elements(), self.epoch_jd)
        span, kernel = None, None
        self.ephemeris = "standish"
        if self.problem.ephemeris in ("de421", "spk"):
            from esail_opt.astro.jpl import spline_span

            source = self.problem.ephemeris_source
            kernel = source if self.problem.ephemeris == "spk" else None
            span = self.problem.ephemeris_span_jd()
            table = spline_span(*span, self.name, source)
            self.ephemeris = f"{source}:{table[0]:.1f}-{table[1]:.1f}"
        return planet_state_function(self.name, self.epoch_jd, self.problem.ephemeris, span, kernel)

    def identity(self):
        entry = self.small_body
        if entry is None:
            return ("planet", self.name)
        el = entry.elements()
        return (
            "small_body",
            self.name,
            el.semi_major_axis_m,
            el.eccentricity,
            el.inclination_rad,
            el.raan_rad,
            el.argument_of_perihelion_rad,
            el.mean_anomaly_rad,
            el.epoch_jd,
        )

    def small_body_target(self) -> dict:
        """The elements fields (SI) of a small body's plan target."""
        from esail_opt.ocp.endpoints.elements import elements_target

        return elements_target(self.small_body.elements())

    def plan_target(self):
        if self.small_body is not None:
            return {"kind": "elements", "name": self.name, **self.small_body_target()}
        return {"kind": "planet", "name": self.name, **self.ephemeris_target()}

    def ephemeris_target(self) -> dict:
        """The plan target's fields naming a planet's ephemeris: its name, and for "spk" the kernel's path."""
        if self.problem.ephemeris == "spk":
            return {"ephemeris": "spk", "kernel": self.problem.ephemeris_source}
        return {"ephemeris": self.problem.ephemeris}

    def label(self):
        entry = self.small_body
        return self.name.capitalize() if entry is None else entry.full_name

    def elements_at(self, jd):
        from esail_opt.astro.ephemeris import planet_elements

        entry = self.small_body
        return planet_elements(self.name, jd) if entry is None else entry.elements()

    @classmethod
    def target_text(cls, target):
        source = target.get("kernel", target.get("ephemeris", "standish"))
        return f"target: {target['name'].capitalize()}'s ephemeris state at t_f\n  ({source})"

    @classmethod
    def check_target(cls, target, check):
        from esail_opt.astro.ephemeris import EPHEMERIDES, PLANETS

        if not isinstance(target["name"], str) or target["name"] not in PLANETS:
            check.bad("target.name", target["name"], f"allowed: {', '.join(PLANETS)}")
        if "ephemeris" in target and (
            not isinstance(target["ephemeris"], str) or target["ephemeris"] not in EPHEMERIDES
        ):
            check.bad("target.ephemeris", target["ephemeris"], f"allowed: {', '.join(EPHEMERIDES)} (absent: standish)")
        if target.get("ephemeris") == "spk" and not (isinstance(target.get("kernel"), str) and target["kernel"]):
            check.bad(
                "target.kernel",
                target.get("kernel"),
                "the path of the SPK kernel the plan was made with (ephemeris = 'spk')",
            )

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        import numpy as np

        from esail_opt.units import DAY_S

        ephemeris = target.get("ephemeris", "standish")  # plans written before the field existed used Standish
        if ephemeris in ("de421", "spk"):
            from esail_opt.astro import jpl

            source = jpl.DE421 if ephemeris == "de421" else target["kernel"]
            r, v = jpl.planet_state(target["name"], epoch_jd + t_s / DAY_S, source)
        else:
            from esail_opt.astro.ephemeris import planet_state

            r, v = planet_state(target["name"], epoch_jd + t_s / DAY_S)
        return np.concatenate([r, v])

    @classmethod
    def body(cls, target):
        from esail_opt.astro.ephemeris import planet_body

        return TargetBody(target["name"].capitalize(), *planet_body(target["name"]))
