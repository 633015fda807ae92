"""Sail jettison or thrust cut-off: beyond a Sun distance, or after a date, the flight is ballistic.

``sail.cutoff_sun_distance_au`` (the E-sail module jettisoned near Saturn's distance, as in the
fast Uranus probe of Janhunen et al. 2014) or ``sail.cutoff_date`` ends the powered flight. The NLP
gets a last phase of kind ``ballistic`` (a Kepler arc, no controls) whose start is the switch: an
exact phase boundary at which |r| equals the cut-off distance, or the time equals the cut-off date;
before it the sail may thrust or coast as usual (and stays inside the cut-off distance). The
solution and its plan keep the ballistic arc as a coast, so it is replayed and exported like one;
the summary gives the switch as ``sail_cutoff_date``, ``sail_cutoff_day`` and
``sail_cutoff_sun_distance_au``.

The flight must reach the cut-off: a distance the transfer never attains (a target inside it), or
a date after the arrival, leaves the switch nowhere to be, and IPOPT reports the problem infeasible.
The automatic guess knows the cut-off only through the planar template (a distance) or not at all
(a date): a cut-off date much earlier than the unconstrained optimum's last thrust may not converge
from it. The search then solves the flight without the cut-off and moves the date back from its
arrival to the date asked, warm-starting each step (:meth:`esail_opt.nav.search.Search.uncut`); with
casadi 3.8.2 a Mars flyby cut off 214 days after launch converges only that way (tests/test_missions.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from esail_opt.astro.dynamics import CANONICAL

BALLISTIC = "ballistic"
COAST_KINDS = ("coast", BALLISTIC)  # phases without thrust
TAIL_FIRST_SHARE = 0.05  # a guess that never reaches the cut-off: the ballistic arc's first share of the flight


@dataclass(frozen=True)
class Cutoff:
    """The cut-off of a problem: by Sun distance (au) or by date (TU after the problem's epoch)."""

    sun_distance_au: float | None = None
    time_tu: float | None = None

    @classmethod
    def of(cls, problem) -> "Cutoff | None":
        sail = problem.sail
        r = sail.get("cutoff_sun_distance_au")
        date = sail.get("cutoff_date")
        if r is None and not date:
            return None
        if r is not None:
            return cls(sun_distance_au=float(r))
        from esail_opt.astro.ephemeris import jd_from_iso

        return cls(time_tu=(jd_from_iso(date) - problem.epoch_jd) / CANONICAL.time_days)

    @classmethod
    def key_of(cls, problem) -> tuple:
        """The NLP cache key's part for the cut-off of ``problem`` (its kind; its value is a parameter)."""
        cutoff = cls.of(problem)
        return ("cutoff", None) if cutoff is None else cutoff.cache_key()

    @property
    def by_distance(self) -> bool:
        return self.sun_distance_au is not None

    def cache_key(self) -> tuple:
        return ("cutoff", "distance" if self.by_distance else "date")

    def value(self) -> float:
        """The NLP parameter: the distance (au) or the time after the epoch (TU)."""
        value = self.sun_distance_au if self.by_distance else self.time_tu
        assert value is not None  # a cut-off holds one of the two
        return float(value)

    def switch_time(self, guess, model) -> float | None:
        """When (TU after departure) ``guess`` reaches the cut-off, or None."""
        if not self.by_distance:
            return self.time_tu - guess.t_dep
        r = np.linalg.norm(model.to_cartesian(guess.states)[:3], axis=0)
        beyond = np.nonzero(r >= self.sun_distance_au)[0]
        return float(guess.times[beyond[0]]) if beyond.size else None


def with_ballistic_tail(specs: list, cutoff: Cutoff, guess, model, tail_segments: int) -> list:
    """``specs`` ending in a ballistic phase: a final coast becomes it; otherwise the flight is cut where the
    guess reaches the cut-off and a ballistic phase of the rest is appended."""
    PhaseSpec = type(specs[-1])  # noqa: N806 -- the caller's spec class (esail_opt.ocp.nlp.PhaseSpec)
    if specs[-1].kind == BALLISTIC:
        return specs
    if specs[-1].kind == "coast":
        return specs[:-1] + [PhaseSpec(BALLISTIC, specs[-1].mesh, specs[-1].duration_guess)]
    total = sum(s.duration_guess for s in specs)
    t_cut = cutoff.switch_time(guess, model)
    if t_cut is None or not 0.0 < t_cut < total:
        t_cut = total * (1.0 - TAIL_FIRST_SHARE)
    out, t = [], 0.0
    for s in specs:
        if t >= t_cut:
            break
        out.append(PhaseSpec(s.kind, s.mesh, min(s.duration_guess, t_cut - t)))
        t += s.duration_guess
    return out + [PhaseSpec(BALLISTIC, np.full(tail_segments, 1.0 / tail_segments), total - t_cut)]


__all__ = ["BALLISTIC", "COAST_KINDS", "Cutoff", "with_ballistic_tail"]
