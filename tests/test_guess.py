"""The 3-D template guesses: the planar minimum-time flight rotated to the departure and phased to the target.

A departure window in which no date phases the template to the target (earth_mars_3d in April 2030: the
587-day flight would reach Mars' orbit far from Mars) also gets a guess that first coasts on the
departure's orbit until the target comes round, then flies the template.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.ocp.guess import WAITED_MISMATCH_RAD
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import _Run

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def _starts(date: str, window_days: float):
    problem = Problem.from_file(
        PROBLEMS / "earth_mars_3d.toml", [f'departure.date="{date}"', f"departure.window_days={window_days}"]
    )
    run = _Run.of(problem, None, False, None, "warm", None)
    return run, run.automatic_starts()


def _cartesian(run, guess) -> np.ndarray:
    return np.column_stack(
        [np.asarray(run.model.to_cartesian(guess.states[:, k])).ravel() for k in range(guess.states.shape[1])]
    )


def test_a_window_phased_for_no_date_gets_a_guess_that_waits_on_the_departure_orbit():
    run, starts = _starts("2030-04-02", 31.0)
    multistart = run.model.problem.solver.multistart
    assert len(starts) == multistart + 1
    template, waiting = starts[0], starts[-1]
    wait_tu = waiting.tf - template.tf
    assert wait_tu * CANONICAL.time_days > 31.0  # longer than the window could wait
    x = _cartesian(run, waiting)
    during = waiting.times < wait_tu
    assert during.sum() > 2
    earth = np.column_stack([run.departure.state_at(waiting.t_dep + t)[:3] for t in waiting.times[during]])
    assert np.max(np.linalg.norm(x[:3, during] - earth, axis=0)) < 0.01  # au: coasting along with the Earth
    assert np.all(waiting.controls[:, during] == 0.0)  # the cone model's w: a coast
    # and it arrives where the target is: the template's longitude swept matches Mars' within the phasing tolerance
    mars = run.arrival.state_at(waiting.t_dep + waiting.tf)[:3]
    angle = math.acos(np.dot(x[:2, -1], mars[:2]) / np.linalg.norm(x[:2, -1]) / np.linalg.norm(mars[:2]))
    assert angle <= WAITED_MISMATCH_RAD + math.radians(0.5)  # the wait's day grid


def test_a_window_with_a_phased_date_gets_the_template_guesses_only():
    run, starts = _starts("2030-09-01", 365.0)  # the shipped window: its best date is phased
    assert len(starts) == run.model.problem.solver.multistart
    assert all(s.tf == pytest.approx(starts[0].tf) for s in starts)
