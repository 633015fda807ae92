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


def test_a_refinement_round_is_built_in_mx_once_and_in_sx_when_solved_again_with_the_same_optimum():
    from esail_opt.ocp.nlp import SYMBOLIC

    coarse = Problem.from_file(PROBLEMS / "earth_mars.toml")
    finer = coarse.with_overrides([f"solver.segments={2 * coarse.solver.segments}"])
    cache = NlpCache()
    start = solve(coarse, cache=cache)
    forms = lambda: sorted(k[-1][1] for k in cache.keys() if k[-1][0] == SYMBOLIC)  # noqa: E731
    assert set(forms()) == {"sx"}  # cold solves: the relaxed structure-finding NLP and the phased one
    in_mx = solve(finer, warm_start=start, warm_mode="plain", cache=cache)
    assert forms().count("mx") == 1  # the new mesh, warm: quick to build
    sx_builds = forms().count("sx")
    in_sx = solve(finer, warm_start=start, warm_mode="plain", cache=cache)
    assert forms().count("mx") == 1 and forms().count("sx") == sx_builds + 1  # solved again: built in SX
    # the same NLP in either type: the same optimum and the same iterates
    assert in_mx.tf_days == pytest.approx(in_sx.tf_days, abs=1e-7) and in_mx.iterations == in_sx.iterations


def test_a_solver_with_other_ipopt_options_shares_the_first_ones_derivatives_and_iterates_as_a_fresh_one():
    from esail_opt.ocp.nlp import DERIVATIVE_FUNCTIONS

    problem = Problem.from_file(PROBLEMS / "earth_mars.toml")
    cache = NlpCache()
    solve(problem, cache=cache)
    capped = solve(problem, max_iter=problem.solver.max_iter - 1, cache=cache)  # other options: a second solver
    shared = [built for built in (cache._built[k] for k in cache.keys()) if len(built.solvers) == 2]
    assert shared, "no structure got a second solver"
    for built in shared:
        first, second = built.solvers.values()
        for name in DERIVATIVE_FUNCTIONS.values():  # the very functions, not a rebuilt copy
            assert hash(second.get_function(name)) == hash(first.get_function(name))
    fresh = solve(problem, max_iter=problem.solver.max_iter - 1, cache=NlpCache())
    assert capped.tf_days == pytest.approx(fresh.tf_days, abs=1e-9) and capped.iterations == fresh.iterations
