"""The navigation modes: one registry that the command line, the ensembles, the checkpoints and the notebooks read.

Three strategies fly a plan through a real wind (:data:`NAVIGATION_MODES`):

* ``passive``: the plan's commands at the nominal voltage (T&J 2009 Sec. 5);
* ``active``: the plan's commands, the tether voltage stepped by T&J 2009 Eq. (8) on a measured speed
  against the plan's. Two options: ``reading``, what "orbital speed" means (:data:`READINGS`:
  ``speed-gain``, the accelerometer-integrated propulsive speed gain, the default; ``orbital-speed``,
  the heliocentric speed), and ``extend_days``, days flown on past the arrival date, coasting, while
  the closest approach is sought (default :data:`ACTIVE_EXTEND_DAYS`);
* ``closed-loop``: onboard navigation, the rest of the transfer re-solved from the estimated state,
  the voltage servoed to the commanded thrust (:mod:`esail_opt.nav.closed_loop`); ``replan`` is its
  older name.

The names of the previous versions ("active-speed-gain", "active-orbital-speed-extended", ...) are
accepted and resolve to ``active`` with the options they spell (:func:`resolve_mode`). This module
imports no CasADi: the command line parses with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from esail_opt.errors import PhysicalRangeError

READINGS = ("speed-gain", "orbital-speed")  # the readings of Eq. (8)'s "orbital speed" (esail_opt.nav.flight)
ACTIVE_EXTEND_DAYS = 60.0  # esail_opt.nav.flight.EXTEND_DAYS
MAX_EXTEND_DAYS = 115.0  # the spare wind an ensemble draws beyond the plan's arrival (REPLAN_SPARE_HOURS)
EXTENDED_SUFFIX = "-extended"


@dataclass(frozen=True)
class NavigationMode:
    """A navigation strategy: its name, what it does, and the options it takes."""

    name: str
    summary: str
    reference: str
    closed_loop: bool = False
    options: tuple[str, ...] = ()


NAVIGATION_MODES: dict[str, NavigationMode] = {
    m.name: m
    for m in (
        NavigationMode("passive", "the plan's commands at the nominal voltage", "T&J 2009 Sec. 5"),
        NavigationMode(
            "active",
            "the plan's commands, the voltage stepped by Eq. (8) on a measured speed against the plan's",
            "T&J 2009 Sec. 6, Eq. (8)",
            options=("reading", "extend_days"),
        ),
        NavigationMode(
            "closed-loop",
            "onboard navigation, the rest of the transfer re-solved from the estimate, the "
            "voltage servoed to the commanded thrust",
            "esail_opt.nav.closed_loop",
            closed_loop=True,
        ),
    )
}
ALIASES = {"replan": "closed-loop"}
MODE_NAMES = tuple(NAVIGATION_MODES) + tuple(ALIASES)


@dataclass(frozen=True)
class ResolvedMode:
    """A mode with its options settled: what an ensemble flies and what its checkpoint records."""

    mode: NavigationMode
    reading: str | None = None
    extend_days: float = 0.0

    @property
    def name(self) -> str:
        return self.mode.name

    @property
    def flight_mode(self) -> str:
        """The name :mod:`esail_opt.nav.flight` flies (or "replan" for the closed loop)."""
        if self.mode.closed_loop:
            return "replan"
        base = "passive" if self.name == "passive" else f"active-{self.reading}"
        return base + (EXTENDED_SUFFIX if self.extend_days > 0 else "")

    @property
    def label(self) -> str:
        if self.name != "active":
            return self.name
        return f"active (reading {self.reading}, {self.extend_days:g} days flown on past the arrival)"

    def as_dict(self) -> dict:
        return {"mode": self.name, "reading": self.reading, "extend_days": self.extend_days}


def resolve_mode(name: str, reading: str | None = None, extend_days: float | None = None) -> ResolvedMode:
    """The mode called ``name`` (a name of :data:`MODE_NAMES`, an alias or a legacy name) with its options.

    Raises
    ------
    PhysicalRangeError
        An unknown name, a reading that is not one of :data:`READINGS`, an ``extend_days`` outside
        [0, :data:`MAX_EXTEND_DAYS`], or options given to a mode that takes none.
    """
    if not isinstance(name, str):
        raise PhysicalRangeError(f"navigation mode = {name!r}; allowed: {', '.join(MODE_NAMES)}")
    legacy_reading, legacy_extend = None, None
    base = ALIASES.get(name, name)
    if base not in NAVIGATION_MODES:  # a name of the previous versions: active-<reading>[-extended], passive-extended
        stem = base[: -len(EXTENDED_SUFFIX)] if base.endswith(EXTENDED_SUFFIX) else base
        legacy_extend = ACTIVE_EXTEND_DAYS if stem != base else 0.0
        if stem in ("active", "passive"):
            base = stem
        elif stem.startswith("active-") and stem[len("active-") :] in READINGS:
            base, legacy_reading = "active", stem[len("active-") :]
        else:
            raise PhysicalRangeError(f"navigation mode = {name!r}; allowed: {', '.join(MODE_NAMES)}")
    mode = NAVIGATION_MODES[base]
    if reading is not None and legacy_reading is not None and reading != legacy_reading:
        raise PhysicalRangeError(f"navigation mode {name!r} reads {legacy_reading}, but reading = {reading!r}")
    reading = reading if reading is not None else legacy_reading
    extend = extend_days if extend_days is not None else legacy_extend
    if base != "active":
        if reading is not None or (extend_days is not None and mode.closed_loop):
            raise PhysicalRangeError(f"navigation mode {base!r} takes no reading or extend_days (options of 'active')")
        return ResolvedMode(mode, None, float(extend or 0.0))
    reading = reading or READINGS[0]
    if reading not in READINGS:
        raise PhysicalRangeError(f"Eq. (8) reading = {reading!r}; allowed: {', '.join(READINGS)}")
    extend = ACTIVE_EXTEND_DAYS if extend is None else extend
    if (
        isinstance(extend, bool)
        or not isinstance(extend, (int, float))
        or not math.isfinite(extend)
        or not 0.0 <= extend <= MAX_EXTEND_DAYS
    ):
        raise PhysicalRangeError(f"extend_days = {extend!r}; allowed: [0, {MAX_EXTEND_DAYS:g}] days")
    return ResolvedMode(mode, reading, float(extend))


__all__ = [
    "ACTIVE_EXTEND_DAYS",
    "ALIASES",
    "MODE_NAMES",
    "NAVIGATION_MODES",
    "READINGS",
    "NavigationMode",
    "ResolvedMode",
    "resolve_mode",
]
