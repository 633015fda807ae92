"""Minimum means minimum: more than one descent, and the evidence of how far the search went.

A collocation solve is a local descent: from one start it finds one local optimum, and E-sail
transfers have many (a long coast instead of four short ones, a revolution more, a shallower solar
dive). Each solve finds its thrust/coast structure in a relaxed solve (throttle free in [0, 1]) and
then solves linked phases; the relaxed solve is the cheap part, and its flight time tells what a
basin is worth (the relaxed problem contains the phased one, so its t_f is at or a little below the
phased optimum of the same basin). The search after the primary verified solve, by
``solver.search``:

* ``"single"``: none (the primary solve only);
* ``"quick"`` (the default): a *probe*: a cold start in the problem's own transcription when the
  primary was warm-started (a sweep's neighbour), else the other transcription; a probe whose relaxed t_f is lower than
  the best verified t_f by more than :data:`FOLLOW_FRACTION` is followed: its structure is solved as
  linked phases; where that phased t_f is better by as much, it is verified by replay (and carried
  over to the problem's transcription), and the better verified optimum is kept. When the primary
  solve fails, the probes and a continuation from twice the acceleration are tried before the
  transfer is called impossible;
* ``"thorough"``: also partial-throttle arcs read with other pulse counts, a continuation from
  twice the acceleration, a wider cone, more departure dates (a free date), and basin hopping from the best verified solution (its trajectory with the
  throttle reset, its flight time stretched and shrunk), until :data:`HOPS_WITHOUT_GAIN` hops in a
  row gain nothing or :data:`THOROUGH_BUDGET_S` seconds have passed.

Every start is recorded (``starts``: its family, its relaxed t_f, whether it was followed, its
verified t_f or its error), and the summary says how many verified optima were found, their spread,
and what the other transcription's probe gave (``optimality``). Where the problem's own
transcription does not verify but the other one does, the other's verified solution is returned,
and its summary names that transcription.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import EsailError, SolveError
from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.objectives import OBJECTIVES
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import Structure, find_structures, solve

SEARCH_LEVELS = ("single", "quick", "thorough")
FOLLOW_FRACTION = 0.002  # a probe is followed when its relaxed t_f is this much below the best verified t_f
AGREEMENT_FRACTION = 0.005  # the other transcription agrees when its t_f is within this of the best
HOPS_WITHOUT_GAIN = 3
THOROUGH_BUDGET_S = 120.0
STRETCH = (0.9, 1.15)  # basin hopping: the best trajectory's flight time scaled by these
CONE_WIDENING_DEG = 15.0
CUTOFF_STEPS = 3  # steps of the cut-off date from the uncut flight's arrival back to the date asked


@dataclass
class Start:
    """One start of the search: where it came from and what it gave."""

    family: str
    relaxed_tf_days: float | None = None
    tf_days: float | None = None
    verified: bool | None = None
    followed: bool = False
    other_tf_days: float | None = None  # a structure of the other transcription, solved there first
    # the followed structure's phased t_f, where that promised no better optimum (then not verified)
    phased_tf_days: float | None = None
    error: str | None = None

    def record(self) -> dict:
        out = {"start": self.family}
        out.update({k: v for k, v in vars(self).items() if v is not None and k != "family"})
        return out


def other_transcription(problem: Problem) -> str:
    return "hermite_simpson" if problem.solver.transcription == "radau" else "radau"


class Search:
    """The starts of one problem's search and the best verified optimum among them."""

    def __init__(self, problem: Problem, tolerance, refine, cache: NlpCache | None):
        self.problem, self.tolerance, self.refine, self.cache = problem, tolerance, refine, cache
        self.best = None  # the best VerifiedSolve so far
        self.starts: list[Start] = []
        self.t0 = time.perf_counter()

    @property
    def best_tf(self) -> float:
        return self.best.solution.tf_days if self.best is not None and self.best.verified else float("inf")

    def offer(self, outcome, start: Start) -> None:
        """A verified (or not) outcome of a start: kept when it is the better verified optimum."""
        start.tf_days, start.verified = outcome.solution.tf_days, outcome.verified
        if self.best is None or (outcome.verified, -outcome.solution.tf_days) > (self.best.verified, -self.best_tf):
            self.best = outcome

    def probe(self, family: str, variant: Problem, guess=None, across: bool = False) -> list[Structure]:
        """The relaxed solves of ``variant`` (or from ``guess``), recorded; each one followed when it promises more."""
        try:
            structures = find_structures(variant, cache=self.cache, guess=guess)
        except EsailError as exc:
            self.starts.append(Start(family, error=str(exc)))
            return []
        for st in structures:
            if isinstance(st, dict):
                self.starts.append(Start(family, error=st["error"]))
                continue
            start = Start(family, relaxed_tf_days=st.relaxed_tf_days)
            self.starts.append(start)
            if st.relaxed_tf_days < self.best_tf * (1.0 - FOLLOW_FRACTION):
                self.follow(st, start, variant if across else None)
        return [st for st in structures if not isinstance(st, dict)]

    def follow(self, structure: Structure, start: Start, variant: Problem | None = None) -> None:
        """Solve a structure as linked phases and verify it in the problem's transcription.

        A structure of the other transcription (``variant``) is first solved and verified there, as that
        transcription's own solve would; its verified solution then warm-starts the problem's transcription on
        a mesh at least as fine as the one it verified on (a coarser one may not hold its thrust pulses).
        """
        start.followed = True
        try:
            if variant is None:
                phased = solve(self.problem, structure=structure, cache=self.cache)
                if self._no_gain(phased, start):
                    return
                self.offer(self.refine(self.problem, phased), start)
                return
            phased = solve(variant, structure=structure, cache=self.cache)
            if self._no_gain(phased, start):
                return
            there = self.refine(variant, phased)
            start.other_tf_days = there.solution.tf_days
            if self.best is None or not self.best.verified:  # the problem's transcription has not verified:
                own = Start(f"{start.family}, verified in {variant.solver.transcription}", followed=True)
                self.starts.append(own)  # the other transcription's own verified optimum is a candidate too
                self.offer(there, own)
            segments = max(self.problem.solver.segments, there.rounds[-1]["segments"])
            here = self.problem.with_overrides([f"solver.segments={segments}"])
            self.offer(
                self.refine(here, solve(here, warm_start=there.solution, warm_mode="plain", cache=self.cache)), start
            )
        except EsailError as exc:
            start.error = str(exc)

    def _no_gain(self, phased, start: Start) -> bool:
        """Whether a followed structure's phased solve (before any refinement round of the replay) is no better
        than the best verified optimum by :data:`FOLLOW_FRACTION`: then it is recorded (``phased_tf_days``) and
        not verified.

        A relaxed t_f lies below the phased optimum of its basin by a gap of the transfer's own (earth_jupiter:
        2322.1 d relaxed, 2355.4 d verified), so a probe's relaxed t_f can promise what its phased solve does not
        keep; the phased t_f moves little under mesh refinement (a round that moves it by more than
        :data:`esail_opt.nav.verify.BASIN_LOSS` lengthens it), so a phased solve that is no better is not verified.
        earth_jupiter's other-transcription probe (2323.6 d relaxed) was verified and carried over for 25 s of
        its 36 s, to give 2355.43 d.
        """
        if self.best is None or not self.best.verified or phased.tf_days < self.best_tf * (1.0 - FOLLOW_FRACTION):
            return False
        start.phased_tf_days = phased.tf_days
        return True

    def quick(self, warm_started: bool) -> None:
        """A warm-started solve (a sweep's neighbour, a refinement) is probed by a cold start in its own
        transcription; a cold one by the other transcription."""
        if warm_started:
            self.probe("cold start", self.problem)
            return
        self.probe(
            f"other transcription ({other_transcription(self.problem)})",
            self.problem.with_overrides([f'solver.transcription="{other_transcription(self.problem)}"']),
            across=True,
        )

    def continuation(self) -> None:
        """From twice the acceleration (an easier, shorter transfer): its trajectory as the relaxed solve's start."""
        p = self.problem
        if p.sail.characteristic_acceleration_mm_s2 is None:
            return
        easier = p.with_overrides(
            [f"sail.characteristic_acceleration_mm_s2={2 * p.sail.characteristic_acceleration_mm_s2!r}"]
        )
        self._probe_from("continuation from 2 a_c", easier)

    def uncut(self) -> None:
        """A cut-off date the automatic guess does not reach (it knows nothing of the date): solve the flight
        without the cut-off, then move the cut-off from that flight's arrival back to the date asked, in
        :data:`CUTOFF_STEPS` steps, each warm-started from the last step that converged."""
        from esail_opt.astro.dynamics import CANONICAL
        from esail_opt.astro.ephemeris import iso_from_jd
        from esail_opt.ocp.cutoff import Cutoff

        cut = Cutoff.of(self.problem)
        if cut is None or cut.by_distance:
            return
        family = "cut-off date moved back from the flight without it"
        data = self.problem.to_dict()
        data["sail"].pop("cutoff_date", None)
        try:
            previous = solve(Problem.from_dict(data, self.problem.source), cache=self.cache)
        except EsailError as exc:
            self.starts.append(Start(family, error=str(exc)))
            return
        tu_days = CANONICAL.time_days
        assert cut is not None and cut.time_tu is not None  # only a date cut-off comes here
        free_end = (previous.departure_offset_days + previous.tf_days) / tu_days
        asked = self.problem.sail.get("cutoff_date")
        for k in range(1, CUTOFF_STEPS + 1):
            last = k == CUTOFF_STEPS
            t = free_end + (cut.time_tu - free_end) * k / CUTOFF_STEPS
            date = asked if last else iso_from_jd(self.problem.epoch_jd + t * tu_days)[:10]
            try:
                previous = solve(
                    self.problem.with_overrides([f'sail.cutoff_date="{date}"']), warm_start=previous, cache=self.cache
                )
            except SolveError as exc:
                if last:
                    self.starts.append(Start(family, error=str(exc)))
                    return
        start = Start(family, followed=True)
        self.starts.append(start)
        try:
            self.offer(self.refine(self.problem, previous), start)
        except EsailError as exc:
            start.error = str(exc)

    def wider_cone(self) -> None:
        p = self.problem
        wider = min(89.0, p.sail.max_cone_angle_deg + CONE_WIDENING_DEG)
        if wider > p.sail.max_cone_angle_deg:
            self._probe_from(
                f"continuation from a {wider:g} deg cone", p.with_overrides([f"sail.max_cone_angle_deg={wider!r}"])
            )

    def _probe_from(self, family: str, easier: Problem) -> None:
        from esail_opt.ocp.model import build_model

        try:
            seed = solve(easier, cache=self.cache)
        except EsailError as exc:
            self.starts.append(Start(family, error=str(exc)))
            return
        self.probe(family, self.problem, guess=seed.as_guess(build_model(self.problem)))

    def pulses(self) -> None:
        """Partial-throttle (singular) arcs flown with more and with fewer thrust pulses than the default reading."""
        for st in self.probe("pulse counts: the relaxed solve", self.problem):
            for variant in st.pulse_variants(self.problem):
                start = Start(f"pulse counts: {variant.layout}", relaxed_tf_days=variant.relaxed_tf_days)
                self.starts.append(start)
                self.follow(variant, start)

    def more_dates(self) -> None:
        p = self.problem
        if p.has_free_departure_date and p.solver.multistart < 3:
            self.probe("three departure dates", p.with_overrides(["solver.multistart=3"]))

    def hop(self) -> None:
        """Basin hopping from the best verified solution: perturbed trajectories as relaxed solves' starts."""
        from esail_opt.ocp.model import build_model

        model = build_model(self.problem)
        without_gain = 0
        perturbations = [("best, throttle reset", None)] + [(f"best, flight time x{f:g}", f) for f in STRETCH]
        while without_gain < HOPS_WITHOUT_GAIN and perturbations and self.best is not None and self.best.verified:
            if time.perf_counter() - self.t0 > THOROUGH_BUDGET_S:
                self.starts.append(
                    Start("basin hopping", error=f"stopped: the budget of {THOROUGH_BUDGET_S:g} s is spent")
                )
                return
            name, factor = perturbations.pop(0)
            before = self.best_tf
            guess = perturbed(self.best.solution.as_guess(model), factor, model.is_thrust_vector)
            self.probe(f"basin hopping: {name}", self.problem, guess=guess)
            without_gain = without_gain + 1 if self.best_tf >= before * (1.0 - FOLLOW_FRACTION) else 0

    def evidence(self) -> dict:
        """What the summary says of the search: starts, verified optima and their spread, the other transcription.

        The other transcription agrees when its probe promised no better optimum (its relaxed t_f not
        below the best by more than :data:`FOLLOW_FRACTION`, or, followed, its phased t_f not: see
        :meth:`_no_gain`) or, followed and verified, gave a t_f within :data:`AGREEMENT_FRACTION` of the best.
        """
        verified = [s.tf_days for s in self.starts if s.verified and s.tf_days is not None]
        other = [s for s in self.starts if s.family.startswith("other transcription") and s.relaxed_tf_days is not None]
        relaxed = [s.relaxed_tf_days for s in other if s.relaxed_tf_days is not None]
        best = self.best_tf
        out = {
            "search": self.problem.solver.search,
            "starts_tried": len(self.starts),
            "verified_optima": len(verified),
            "search_seconds": time.perf_counter() - self.t0,
        }
        if verified:
            out["verified_tf_spread_days"] = max(verified) - min(verified)
        if other:
            out["other_transcription_relaxed_tf_days"] = min(relaxed)
            followed = [s.other_tf_days for s in other if s.other_tf_days is not None]
            if followed:
                out["other_transcription_tf_days"] = min(followed)
            phased = [s.phased_tf_days for s in other if s.phased_tf_days is not None]
            if phased:  # followed to its phased solve, no better: the figure to compare with the kept t_f
                out["other_transcription_phased_tf_days"] = min(phased)
            out["other_transcription_agrees"] = bool(
                all(
                    (s.other_tf_days if s.other_tf_days is not None else float(s.relaxed_tf_days or 0.0))
                    >= best * (1.0 - (AGREEMENT_FRACTION if s.other_tf_days is not None else FOLLOW_FRACTION))
                    or (s.phased_tf_days is not None and s.phased_tf_days >= best * (1.0 - FOLLOW_FRACTION))
                    for s in other
                )
            )
        return out


def perturbed(guess, factor: float | None, thrust_vector: bool):
    """A basin-hopping start: the guess with its throttle reset to full (``factor`` None) or its time scaled."""
    from esail_opt.ocp.guess import Guess

    if factor is None:
        u = guess.controls.copy()
        if thrust_vector:  # w: full length in its direction (a coast, w = 0, thrusts sunward)
            size = np.linalg.norm(u, axis=0)
            u = np.where(
                size > 1e-9,
                u / np.maximum(size, 1e-12),
                np.vstack([np.ones(u.shape[1]), np.zeros((u.shape[0] - 1, u.shape[1]))]),
            )
        else:  # a sail normal followed by its throttle
            u[-1] = 1.0
        return Guess(guess.tf, guess.t_dep, guess.times, guess.states, u)
    return Guess(guess.tf * factor, guess.t_dep, guess.times * factor, guess.states, guess.controls)


def run_search(
    problem: Problem,
    outcome,
    tolerance,
    refine,
    cache: NlpCache | None,
    warm_started: bool,
    failure: SolveError | None = None,
):
    """The search after the primary solve (``outcome``, or ``failure`` when it raised); the best verified outcome.

    Raises SolveError naming what was tried when no start converged at all.
    """
    level = problem.solver.search
    search = Search(problem, tolerance, refine, cache)
    earlier = [dict(s) for s in (outcome.starts or []) if s.get("start") != outcome.kept] if outcome is not None else []
    if outcome is not None:
        search.best = outcome
        search.starts.append(
            Start(outcome.kept or "primary", tf_days=outcome.solution.tf_days, verified=outcome.verified)
        )
    else:
        search.starts.append(Start("primary", error=str(failure)))
    if level == "single" and failure is None:
        return outcome
    objective = OBJECTIVES[problem.objective.kind]
    if not objective.searchable and failure is None:  # the starts are ranked by t_f, which this objective fixes
        outcome.search = {
            "search": "single",
            "reason": f"objective.kind = '{objective.kind}' fixes the flight time; "
            "the multi-start search ranks optima by it, so one descent was made",
        }
        return outcome
    search.quick(warm_started)
    if level == "thorough" or (search.best is None or not search.best.verified):
        search.continuation()
    if level == "thorough" or (search.best is None or not search.best.verified):
        search.uncut()
    if level == "thorough":
        search.pulses()
        search.wider_cone()
        search.more_dates()
        search.hop()
    if search.best is None:
        tried = "; ".join(f"{s.family}: {s.error or 'converged, not followed'}" for s in search.starts)
        raise SolveError(f"{failure}; also tried, none converging: {tried}") from None
    best = search.best
    best.starts = earlier + [s.record() for s in search.starts]
    best.kept = (
        next(s.family for s in search.starts if s.tf_days == best.solution.tf_days and s.verified)
        if best.verified
        else (best.kept or "primary")
    )
    best.search = search.evidence()
    return best


__all__ = ["FOLLOW_FRACTION", "SEARCH_LEVELS", "Search", "run_search"]
