"""The build-once engine: a transfer's NLP built once per structure and re-solved with new numbers."""

from pathlib import Path

import pytest

from esail_opt.ocp.nlp_cache import NlpCache
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def test_new_numbers_re_solve_the_built_nlp_and_reach_the_fresh_optimum():
    cache = NlpCache()
    first = solve(Problem.from_file(PROBLEMS / "earth_mars.toml"), cache=cache)
    built = cache.builds
    assert built == len(cache) >= 2  # the relaxed structure-finding NLP and the phased one
    moved = first.problem.with_overrides(["sail.characteristic_acceleration_mm_s2=0.505", "departure.radius_au=1.01"])
    primal = solve(moved, warm_start=first, cache=cache)
    dual = solve(moved, warm_start=first, warm_duals=True, cache=cache)
    assert cache.builds == built and cache.reuses >= 2  # a_c and the departure orbit are parameters: nothing new built
    fresh = solve(moved, cache=NlpCache())
    assert primal.tf_days == pytest.approx(fresh.tf_days, abs=1e-4)
    assert dual.tf_days == pytest.approx(fresh.tf_days, abs=1e-4)
    assert dual.tf_days < first.tf_days  # more thrust, from a little further out: sooner
    # starting from the neighbouring optimum (and its multipliers) is what the engine is for
    assert dual.iterations < primal.iterations < fresh.iterations
