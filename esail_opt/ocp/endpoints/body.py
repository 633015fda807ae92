"""A planet of the problem's ephemeris: leave it at the departure date, meet it at the arrival (rendezvous).

Departure: the spacecraft starts at the planet's heliocentric state at ``date``, or at a date free
in [date, date + window_days]. Arrival: it ends at the planet's state (position and velocity) at the
arrival date, free or fixed by ``date``. Planets come from ``ephemeris`` (Standish's mean elements,
or JPL's DE421); the plan's target names both, so the replay measures the miss against the planet
the optimizer aimed at. Ensembles approach the planet with its own radius and gravity.
"""

from __future__ import annotations

from esail_opt.ocp.endpoints.base import TargetBody
from esail_opt.ocp.endpoints.moving import ARRIVAL_DATE, MovingBody
from esail_opt.ocp.schema import DATE, FLOAT, TEXT, Key


def _planets() -> tuple:
    from esail_opt.astro.ephemeris import PLANETS

    return PLANETS


BODY = Key("body", TEXT, "the planet (lower case)", required=True, choices=_planets)
DEPARTURE_DATE = Key("date", DATE, "departure date (ISO); with window_days the first date of the window", required=True)
WINDOW = Key("window_days", FLOAT, "days after date in which the departure date is free (0: fixed)", default=0.0,
             low=0.0, high=20000.0)


class Planet(MovingBody):
    kind = "body"
    summary = "a planet of the ephemeris at the departure or arrival date (rendezvous; 3-D)"
    target_kind = "planet"
    target_fields = (("name",), ("ephemeris",))
    uses_planet_ephemeris = True

    @classmethod
    def keys(cls, role):
        return (BODY, DEPARTURE_DATE, WINDOW) if role == "departure" else (BODY, ARRIVAL_DATE)

    @classmethod
    def window_days(cls, values, role):
        return float(values.get("window_days") or 0.0) if role == "departure" else 0.0

    @property
    def name(self) -> str:
        return str(self["body"]).lower()

    def build_state_function(self):
        from esail_opt.astro.symbolic_ephemeris import planet_state_function

        span = None
        self.ephemeris = "standish"
        if self.problem.ephemeris == "de421":
            from esail_opt.astro.jpl import spline_span

            span = self.problem.ephemeris_span_jd()
            table = spline_span(*span)
            self.ephemeris = f"de421:{table[0]:.1f}-{table[1]:.1f}"
        return planet_state_function(self.name, self.epoch_jd, self.problem.ephemeris, span)

    def identity(self):
        return ("planet", self.name)

    def plan_target(self):
        return {"kind": "planet", "name": self.name, "ephemeris": self.problem.ephemeris}

    def label(self):
        return self.name.capitalize()

    def elements_at(self, jd):
        from esail_opt.astro.ephemeris import planet_elements

        return planet_elements(self.name, jd)

    @classmethod
    def target_text(cls, target):
        return f"target: {target['name'].capitalize()}'s ephemeris state at t_f\n  ({target.get('ephemeris', 'standish')})"

    @classmethod
    def check_target(cls, target, check):
        from esail_opt.astro.ephemeris import EPHEMERIDES, PLANETS

        if not isinstance(target["name"], str) or target["name"] not in PLANETS:
            check.bad("target.name", target["name"], f"allowed: {', '.join(PLANETS)}")
        if "ephemeris" in target and (not isinstance(target["ephemeris"], str) or target["ephemeris"] not in EPHEMERIDES):
            check.bad("target.ephemeris", target["ephemeris"], f"allowed: {', '.join(EPHEMERIDES)} (absent: standish)")

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        import numpy as np

        from esail_opt.units import DAY_S

        if target.get("ephemeris", "standish") == "de421":  # plans written before the field existed used Standish
            from esail_opt.astro.jpl import planet_state
        else:
            from esail_opt.astro.ephemeris import planet_state
        r, v = planet_state(target["name"], epoch_jd + t_s / DAY_S)
        return np.concatenate([r, v])

    @classmethod
    def body(cls, target):
        from esail_opt.astro.ephemeris import planet_body

        return TargetBody(target["name"].capitalize(), *planet_body(target["name"]))
