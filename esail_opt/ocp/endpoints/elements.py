"""A small body given by its osculating elements at an epoch (two-body motion): rendezvous or departure.

The state at any date follows from the elements by Kepler's equation (one solver for the NLP's
symbols and the replay's numbers: :mod:`esail_opt.astro.kepler`). Arrival: rendezvous (position and
velocity) at the arrival date, free or fixed by ``date``. In a plan the target carries the
elements in SI and their epoch.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from esail_opt.ocp.endpoints.moving import ARRIVAL_DATE, MovingBody
from esail_opt.ocp.schema import DATE, FLOAT, TEXT, Key
from esail_opt.units import AU_M, DAY_S

if TYPE_CHECKING:
    from esail_opt.astro.ephemeris import OrbitalElements

ELEMENT_KEYS = (
    Key("semi_major_axis_au", FLOAT, "semi-major axis", required=True, low=0.05, high=1000.0, low_open=True),
    Key("eccentricity", FLOAT, "eccentricity (elliptic orbits)", default=0.0, low=0.0, high=0.99),
    Key("inclination_deg", FLOAT, "inclination to the ecliptic of J2000", default=0.0, low=0.0, high=180.0),
    Key("raan_deg", FLOAT, "longitude of the ascending node", default=0.0, low=-360.0, high=360.0),
    Key("argument_of_perihelion_deg", FLOAT, "argument of perihelion", default=0.0, low=-360.0, high=360.0),
    Key("mean_anomaly_deg", FLOAT, "mean anomaly at the epoch", default=0.0, low=-360.0, high=360.0),
    Key("epoch", DATE, "the epoch of the elements (ISO)", required=True),
    Key("body", TEXT, "a name for the body (figures and plans)", default=""),
)
DEPARTURE_DATE = Key("date", DATE, "departure date (ISO); absent: the epoch of the elements")
_ELEMENTS_SI = (
    "semi_major_axis_m",
    "eccentricity",
    "inclination_rad",
    "raan_rad",
    "argument_of_perihelion_rad",
    "mean_anomaly_rad",
    "elements_epoch_jd",
)
EPOCH_RANGE_JD = (2086308.0, 2816788.0)  # about the years 1000 to 3000


def elements_of(values) -> OrbitalElements:
    from esail_opt.astro.ephemeris import OrbitalElements, jd_from_iso

    return OrbitalElements(
        values["semi_major_axis_au"] * AU_M,
        values["eccentricity"],
        math.radians(values["inclination_deg"]),
        math.radians(values["raan_deg"]),
        math.radians(values["argument_of_perihelion_deg"]),
        math.radians(values["mean_anomaly_deg"]),
        jd_from_iso(values["epoch"]),
    )


def elements_target(el) -> dict:
    """The SI fields of an ``elements`` plan target (or a flyby's) for OrbitalElements ``el``."""
    return {f: float(getattr(el, f.replace("elements_", ""))) for f in _ELEMENTS_SI}


def has_elements(target) -> bool:
    return all(f in target for f in _ELEMENTS_SI)


class SmallBody(MovingBody):
    kind = "elements"
    summary = "a small body given by its elements at an epoch (rendezvous; 3-D)"
    target_kind = "elements"
    target_fields = (_ELEMENTS_SI, ("name",))

    @classmethod
    def keys(cls, role):
        return ELEMENT_KEYS + ((DEPARTURE_DATE,) if role == "departure" else (ARRIVAL_DATE,))

    @classmethod
    def calendar_date(cls, values, role):
        return values.get("date") or (values.get("epoch") if role == "departure" else None)

    @classmethod
    def orbit_elements(cls, values):
        return elements_of(values)

    def build_state_function(self):
        from esail_opt.astro.symbolic_ephemeris import body_state_function

        return body_state_function(elements_of(self.values), self.epoch_jd)

    def identity(self):
        el = elements_of(self.values)
        return ("elements",) + tuple(
            float(getattr(el, f))
            for f in (
                "semi_major_axis_m",
                "eccentricity",
                "inclination_rad",
                "raan_rad",
                "argument_of_perihelion_rad",
                "mean_anomaly_rad",
                "epoch_jd",
            )
        )

    def plan_target(self):
        return {
            "kind": "elements",
            "name": self.values.get("body") or "small body",
            **elements_target(elements_of(self.values)),
        }

    def label(self):
        return str(self.values.get("body") or "target body").capitalize()

    def elements_at(self, jd):
        return elements_of(self.values)

    @classmethod
    def target_text(cls, target):
        return f"target: {target.get('name', 'small body')}'s state at t_f"

    @classmethod
    def check_target(cls, target, check):
        if "name" in target:
            check.text("target.name", target["name"])
        check_elements(target, check)

    @classmethod
    def body(cls, target):
        """A catalogued body's size and gravity (by the target's name), else None: a point without gravity."""
        from esail_opt.astro.small_bodies import find_small_body
        from esail_opt.ocp.endpoints.base import TargetBody

        entry = find_small_body(target.get("name", ""))
        if entry is None or entry.radius_m is None:
            return None
        return TargetBody(entry.full_name, entry.gm_m3_s2 or 0.0, entry.radius_m)

    @classmethod
    def target_elements(cls, target):
        from esail_opt.astro.ephemeris import OrbitalElements

        return OrbitalElements(*(target[f] for f in _ELEMENTS_SI))

    @classmethod
    def target_state(cls, target, epoch_jd, t_s):
        r, v = cls.target_elements(target).state(epoch_jd + t_s / DAY_S)
        return np.concatenate([r, v])


def check_elements(target, check) -> None:
    """Check the elements fields of a plan target (``check``: the plan's checker)."""
    values = {key: check.real(f"target.{key}", target[key]) for key in _ELEMENTS_SI}
    if values["semi_major_axis_m"] <= 0:
        check.bad("target.semi_major_axis_m", target["semi_major_axis_m"], "a positive length (m)")
    if not 0 <= values["eccentricity"] < 1:
        check.bad("target.eccentricity", target["eccentricity"], "0 <= e < 1 (an elliptic orbit)")
    if not EPOCH_RANGE_JD[0] <= values["elements_epoch_jd"] <= EPOCH_RANGE_JD[1]:
        check.bad(
            "target.elements_epoch_jd",
            target["elements_epoch_jd"],
            f"a Julian date in [{EPOCH_RANGE_JD[0]}, {EPOCH_RANGE_JD[1]}]",
        )
