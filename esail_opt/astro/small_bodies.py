"""The shipped catalogue of small bodies: asteroids and comets by name, with their elements and sources.

``esail_opt/data/small_bodies.json`` holds, for a few dozen bodies mission designers ask for, the
heliocentric osculating elements (ecliptic and equinox J2000) at an epoch, as the public file they
were read from gives them (JPL's small-body database, ESA's NEOCC, JPL's comet table), with that
file and the orbit solution named. A comet given by its perihelion distance q and time of perihelion
tp gets a = q / (1 - e) and the mean anomaly at the epoch M = n (epoch - tp), n the mean motion.
States follow by two-body motion from the epoch (:class:`~esail_opt.astro.ephemeris.OrbitalElements`).

A body is found by its short name (``apophis``), an alias (its number, ``99942``; a comet's
designation, ``67p``) or its full name, case and spaces ignored.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

from esail_opt.errors import ProblemError
from esail_opt.units import AU_M, DAY_S, MU_SUN_M3_S2

CATALOGUE_FILE = "small_bodies.json"


@dataclass(frozen=True)
class SmallBodyEntry:
    """One body of the catalogue: its names, elements (SI and radians), size and gravity where known, and source."""

    name: str
    full_name: str
    body_class: str  # "asteroid" or "comet"
    aliases: tuple[str, ...]
    semi_major_axis_m: float
    eccentricity: float
    inclination_rad: float
    raan_rad: float
    argument_of_perihelion_rad: float
    mean_anomaly_rad: float
    epoch_jd: float
    radius_m: float | None
    gm_m3_s2: float | None
    source: str
    solution: str

    def elements(self):
        from esail_opt.astro.ephemeris import OrbitalElements

        return OrbitalElements(
            self.semi_major_axis_m,
            self.eccentricity,
            self.inclination_rad,
            self.raan_rad,
            self.argument_of_perihelion_rad,
            self.mean_anomaly_rad,
            self.epoch_jd,
        )

    def problem_elements(self) -> dict:
        """The elements as the keys of an ``elements`` endpoint (au, degrees, the epoch as an ISO date)."""
        from esail_opt.astro.ephemeris import iso_from_jd

        return {
            "semi_major_axis_au": self.semi_major_axis_m / AU_M,
            "eccentricity": self.eccentricity,
            "inclination_deg": math.degrees(self.inclination_rad),
            "raan_deg": math.degrees(self.raan_rad),
            "argument_of_perihelion_deg": math.degrees(self.argument_of_perihelion_rad),
            "mean_anomaly_deg": math.degrees(self.mean_anomaly_rad),
            "epoch": iso_from_jd(self.epoch_jd),
        }


def _entry(row: dict) -> SmallBodyEntry:
    e = float(row["e"])
    a_au = row.get("a_au")
    a_au = float(a_au) if a_au is not None else float(row["q_au"]) / (1.0 - e)
    a_m = a_au * AU_M
    if row.get("mean_anomaly_deg") is not None:
        mean_anomaly = math.radians(float(row["mean_anomaly_deg"]))
    else:  # M = n (epoch - tp)
        n = math.sqrt(MU_SUN_M3_S2 / a_m**3)
        mean_anomaly = math.remainder(n * (float(row["epoch_jd"]) - float(row["tp_jd"])) * DAY_S, 2.0 * math.pi)
    radius = row.get("radius_km")
    gm = row.get("gm_km3_s2")
    return SmallBodyEntry(
        name=row["name"],
        full_name=row["full_name"],
        body_class=row["class"],
        aliases=tuple(row.get("aliases", ())),
        semi_major_axis_m=a_m,
        eccentricity=e,
        inclination_rad=math.radians(float(row["i_deg"])),
        raan_rad=math.radians(float(row["raan_deg"])),
        argument_of_perihelion_rad=math.radians(float(row["argp_deg"])),
        mean_anomaly_rad=mean_anomaly,
        epoch_jd=float(row["epoch_jd"]),
        radius_m=None if radius is None else float(radius) * 1e3,
        gm_m3_s2=None if gm is None else float(gm) * 1e9,
        source=row["source"],
        solution=row["solution"],
    )


@lru_cache(maxsize=1)
def catalogue() -> dict[str, SmallBodyEntry]:
    """The shipped bodies by short name, in the catalogue's order."""
    text = resources.files("esail_opt.data").joinpath(CATALOGUE_FILE).read_text(encoding="utf-8")
    return {row["name"]: _entry(row) for row in json.loads(text)["bodies"]}


def _key(name: str) -> str:
    return "".join(str(name).lower().split())


@lru_cache(maxsize=1)
def _index() -> dict[str, str]:
    out: dict[str, str] = {}
    for entry in catalogue().values():
        for alias in (entry.name, entry.full_name, *entry.aliases):
            out.setdefault(_key(alias), entry.name)
    return out


def find_small_body(name: str) -> SmallBodyEntry | None:
    """The catalogue's body called ``name`` (short name, alias or full name), or None."""
    short = _index().get(_key(name)) if isinstance(name, str) else None
    return None if short is None else catalogue()[short]


def small_body(name: str) -> SmallBodyEntry:
    """The catalogue's body called ``name``; ProblemError naming the shipped bodies when there is none."""
    entry = find_small_body(name)
    if entry is None:
        raise ProblemError(f"body = {name!r} is not in the small-body catalogue; shipped: {', '.join(catalogue())}")
    return entry


def small_body_names() -> tuple[str, ...]:
    return tuple(catalogue())


__all__ = ["SmallBodyEntry", "catalogue", "find_small_body", "small_body", "small_body_names"]
