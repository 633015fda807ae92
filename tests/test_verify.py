"""Verified solves: solved means the plan replays within tolerance; IPOPT options are checked."""

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from esail_opt.errors import ProblemError, SolveError
from esail_opt.nav import verify
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.ipopt_options import validate_ipopt_options
from esail_opt.ocp.problem import Problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
COARSE_VENUS = [
    "solver.segments=10",
    'solver.transcription="hermite_simpson"',
    "sail.characteristic_acceleration_mm_s2=0.369",
    "sail.max_cone_angle_deg=15.63",
    "arrival.radius_au=0.723",
]
SINGLE = ['solver.search="single"']  # the primary solve and its own fallbacks only (the search: tests/test_search.py)


def test_a_coarse_mesh_is_refined_until_its_plan_replays_within_tolerance():
    # reported `solved` with a 144,376 km replay miss before solves were verified
    outcome = solve_verified(Problem.from_file(PROBLEMS / "earth_mars.toml", COARSE_VENUS + SINGLE))
    assert outcome.verified
    assert outcome.replay.miss_position_km <= 100.0 and outcome.replay.miss_velocity_m_s <= 0.1
    s = outcome.summary()
    assert s["verified"] is True and s["status"] == "solved"
    assert s["replay_miss_position_km"] == outcome.replay.miss_position_km
    # the 10-segment structure is a worse local optimum (598.6 d); a cold start on the final mesh is
    # tried too and the better one kept: the optimum a fine mesh finds from the start
    fine = solve_verified(Problem.from_file(PROBLEMS / "earth_mars.toml", COARSE_VENUS[1:] + ["solver.segments=80"]))
    assert outcome.solution.tf_days == pytest.approx(fine.solution.tf_days, abs=0.05)
    # the first mesh missed by more than 100 tolerances (144,376 km), so both starts were tried and verified
    assert {st["start"].split(" ")[0] for st in s["starts"]} == {"refined", "cold"}
    assert all(st["verified"] for st in s["starts"])


def test_a_warm_refinement_round_stops_at_its_iteration_cap_and_the_plan_is_left_unverified(monkeypatch):
    # the first mesh misses by 144,376 km; its warm re-solve on the finer mesh needs 510 iterations, so a cap of
    # 20 stops it there (not at solver.max_iter), and the round records why instead of claiming the coarse plan
    from esail_opt.ocp.solve import solve

    monkeypatch.setattr(verify, "REFINEMENT_MAX_ITER", 20)
    problem = Problem.from_file(PROBLEMS / "earth_mars.toml", COARSE_VENUS + SINGLE)
    tolerance = verify.ReplayTolerance.of(problem, None, None)
    outcome = verify._refined(problem, tolerance, solve(problem))
    assert not outcome.verified and outcome.replay.miss_position_km > 100.0
    assert len(outcome.rounds) == 1
    assert "Maximum_Iterations_Exceeded, 20 iterations" in outcome.rounds[0]["refinement_error"]


def test_a_miss_that_falls_at_second_order_sizes_the_next_mesh_from_that_order():
    # a miss m = C N^-2 (a control kink inside a segment): from two rounds the next mesh meets the tolerance at once,
    # where the transcription's order 5 would have asked for too few segments (and more rounds, each a new NLP)
    tolerance = verify.ReplayTolerance(100.0, 0.1, 5.0)
    miss_km = lambda n: 3.6e6 / n**2  # noqa: E731 (4000 km at 30 segments; the flat-sail Mars flyby missed by 6025)

    def replayed(n):
        return SimpleNamespace(arrival_time_error_days=None, miss_position_km=miss_km(n), miss_velocity_m_s=0.0)

    coarse, fine = 30, 78
    rate = verify.observed_order((coarse, miss_km(coarse) / 100.0), (fine, miss_km(fine) / 100.0))
    assert rate == pytest.approx(2.0, rel=1e-9)
    assert miss_km(verify.next_segments(fine, tolerance, replayed(fine), 5.0, rate)) <= 100.0
    assert miss_km(verify.next_segments(fine, tolerance, replayed(fine), 5.0)) > 100.0  # the transcription's order
    # a faster fall than the transcription's order is not trusted beyond it, and no fall gives no rate
    assert verify.next_segments(fine, tolerance, replayed(fine), 5.0, 9.0) == verify.next_segments(
        fine, tolerance, replayed(fine), 5.0
    )
    assert verify.observed_order((30, 5.0), (78, 6.0)) is None and verify.observed_order((78, 5.0), (78, 1.0)) is None


def test_a_solution_that_cannot_be_verified_is_an_error_or_marked_unverified(monkeypatch):
    monkeypatch.setattr(verify, "MAX_ROUNDS", 1)  # the bound on rounds, made small so that the test is quick
    problem = Problem.from_file(PROBLEMS / "earth_mars.toml")
    with pytest.raises(SolveError, match="not verified: replayed miss 17.*NOT within 0.001 km"):
        solve_verified(problem, tolerance_km=1e-3)
    outcome = solve_verified(problem, tolerance_km=1e-3, require=False)
    assert outcome.verified is False and outcome.summary()["status"] == "unverified"


@pytest.mark.slow
def test_continuation_is_checked_against_a_direct_solve():
    outcome = solve_verified(
        Problem.from_file(PROBLEMS / "earth_mars_flat.toml", ["solver.continuation_steps=2"] + SINGLE)
    )
    starts = {s["start"]: s for s in outcome.starts}
    assert set(starts) == {"continuation", "direct"} and outcome.verified
    assert outcome.solution.tf_days == min(s["tf_days"] for s in starts.values() if s["verified"])
    assert outcome.solution.tf_days == pytest.approx(741.59, abs=0.05)  # the flat-sail optimum (tests/test_solve.py)


@pytest.mark.parametrize(
    "options, message",
    [
        ({"tol": 1e6}, r"solver.ipopt.tol = 1000000.0 is out of range"),
        ({"output_file": "x.txt"}, r"output_file writes files or prints"),
        ({"print_options_documentation": "yes"}, r"writes files or prints"),
        ({"max_iter": "many"}, r"max_iter = 'many' must be an integer"),
        ({"linear_solver": "magic"}, r"choose one of: mumps"),
        ({"hessian_approximation": 3}, r"not allowed"),
        ({"derivative_test": "first-order"}, r"is not among the options"),
    ],
)
def test_ipopt_options_outside_the_allow_list_are_refused(options, message):
    with pytest.raises(ProblemError, match=message):
        validate_ipopt_options(options, "p.toml")
    with pytest.raises(ProblemError, match=message):
        Problem.from_file(
            PROBLEMS / "earth_mars.toml",
            [f"solver.ipopt={{{', '.join(f'{k} = {json.dumps(v)}' for k, v in options.items())}}}"],
        )


def test_ipopt_options_in_range_pass_checked():
    assert validate_ipopt_options({"tol": 1e-9, "max_iter": 500, "mu_strategy": "monotone"}, "p") == {
        "tol": 1e-9,
        "max_iter": 500,
        "mu_strategy": "monotone",
    }


def test_ipopt_printing_never_breaks_json_output():
    res = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--json", "--set", "solver.print_level=5"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["verified"] is True
    assert "Ipopt" in res.stderr  # the printing went to standard error


def test_a_warm_start_folder_with_a_key_missing_is_a_clear_error(tmp_path):
    from esail_opt.errors import EsailError
    from esail_opt.ocp.solution import Solution
    from esail_opt.ocp.solve import solve

    solve(Problem.from_file(PROBLEMS / "earth_mars.toml", ["solver.segments=12"])).save(tmp_path)
    meta = json.loads((tmp_path / "solution.json").read_text())
    for key in ("phases", "summary", "epoch_jd"):
        broken = dict(meta)
        broken.pop(key)
        (tmp_path / "solution.json").write_text(json.dumps(broken))
        with pytest.raises(EsailError, match=f"lacks '{key}'"):
            Solution.load(tmp_path)


@pytest.mark.slow  # 16-29 s: a refinement round that leaves its basin, solved three ways
def test_a_pitch_flip_inside_a_segment_is_not_the_optimum_kept():
    # a flat sail to 2 au with a 15 deg pitch limit: refined from 20 segments, the solve used to land on an optimum
    # (1614.7 d) whose pitch flips from one bound to the other inside a thrust arc, where refinement converges at
    # first order only (78,590 km at 400 segments: a SolveError, later mended by local refinement). A refinement
    # round that leaves its basin (here the first, +50 d) is solved again from a small barrier and cold, and the
    # better optimum (1563.6 d, no flip) verifies on a uniform mesh
    problem = Problem.from_file(
        PROBLEMS / "earth_mars_flat.toml",
        [
            "arrival.radius_au=2.0",
            "sail.characteristic_acceleration_mm_s2=1.0",
            "sail.max_cone_angle_deg=15",
            'solver.transcription="hermite_simpson"',
            "solver.segments=20",
        ]
        + SINGLE,
    )
    outcome = solve_verified(problem)
    assert outcome.verified
    assert outcome.replay.miss_position_km <= 100.0 and outcome.replay.miss_velocity_m_s <= 0.1
    assert outcome.solution.tf_days == pytest.approx(1563.57, abs=0.1)
    assert outcome.rounds[0]["basin_lost_days"] > 10.0
    flipped = [st for st in outcome.starts if st["tf_days"] > 1600.0]
    assert flipped and not any(st["verified"] for st in flipped)  # the pitch-flip optimum does not replay
