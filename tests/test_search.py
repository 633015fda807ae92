"""Minimum means minimum: the search beyond one descent, physical monotonicity of sweeps, the evidence in every result."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.problem import Problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
AC = "sail.characteristic_acceleration_mm_s2"
# the case: a flat sail to 1.894 au, which Radau solved to a 1870.94-day local optimum (thrust 166 d, coast
# 1425 d, thrust 279 d) where Hermite-Simpson finds 1169.82 d (four thrust arcs, three coasts)
FLAT_CASE = [
    f"{AC}=2.157",
    "sail.max_cone_angle_deg=18.43",
    "arrival.radius_au=1.894",
    'sail.law="flat"',
    "solver.segments=51",
    'solver.transcription="radau"',
]


@pytest.fixture(scope="module")
def earth_mars():
    return Problem.from_file(PROBLEMS / "earth_mars.toml")


# 17 s and more each (a verified search of several starts): in make test-all; the default suite's search tests are
# the summary's account below and the repair of a point from its neighbour
@pytest.mark.slow
@pytest.mark.parametrize("transcription", ["radau", "hermite_simpson"])
def test_the_quoted_flat_sail_case_gives_the_better_optimum(earth_mars, transcription):
    o = solve_verified(earth_mars.with_overrides(FLAT_CASE + [f'solver.transcription="{transcription}"']))
    # not Radau's 1870.94-day local optimum of one descent: Hermite-Simpson's 1169.82 d, or better
    assert o.verified and o.solution.tf_days < 1169.82 + 0.5
    assert o.search["starts_tried"] >= 2 and o.search["other_transcription_agrees"] is True


def test_a_followed_probe_whose_phased_solve_is_no_better_is_not_verified():
    from esail_opt.nav.search import FOLLOW_FRACTION

    # earth_jupiter: the relaxed solves lie 1.4 % below the phased optimum (2322.1 d, 2323.6 d against 2355.4 d), so
    # the other transcription's probe promises more than its phased solve keeps
    o = solve_verified(Problem.from_file(PROBLEMS / "earth_jupiter.toml"))
    best = o.solution.tf_days
    probe = next(s for s in o.starts if s["start"].startswith("other transcription"))
    assert probe["followed"] and probe["relaxed_tf_days"] < best * (1.0 - FOLLOW_FRACTION)
    # its phased t_f is no better than the primary's verified one, so it is recorded and neither verified nor carried
    assert probe["phased_tf_days"] >= best * (1.0 - FOLLOW_FRACTION)
    assert "tf_days" not in probe and "other_tf_days" not in probe and "verified" not in probe
    assert o.verified and o.kept == "primary" and o.search["other_transcription_agrees"] is True
    # the summary line gives the phased t_f, not the relaxed one 1.4 % below what was kept
    from esail_opt.cli.solve import optimality_line

    assert o.search["other_transcription_phased_tf_days"] == probe["phased_tf_days"]
    assert f"other transcription phased {probe['phased_tf_days']:.2f} d: agrees" in optimality_line(o.summary())


def test_the_summary_says_how_far_the_search_went(earth_mars, tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    s = json.loads(res.stdout)
    o = s["optimality"]
    assert o["search"] == "quick" and o["starts_tried"] == 2 and o["other_transcription_agrees"] is True
    assert o["other_transcription_relaxed_tf_days"] == pytest.approx(s["tf_days"], rel=0.002)
    text = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--search", "single"],
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "optimality       single descent (solver.search = single): no other start tried" in text


@pytest.mark.slow  # 16 s: three verified points of a narrow-cone sweep, a past defect's regression
def test_a_sweep_over_the_acceleration_at_a_narrow_cone_is_monotone(earth_mars):
    from esail_opt.sweep import parse_grid, sweep

    # at a 10 deg cone one descent used to give 697.72 d at 1.41 mm/s^2 but 738.04 d at 2.0 (thrust, a long coast,
    # thrust): the relaxed solve's partial-throttle arc read as a coast. Read as thrust pulses, it is monotone.
    cone10 = earth_mars.with_overrides(["sail.max_cone_angle_deg=10"])
    rows = sweep(cone10, [parse_grid(f"{AC}=1.41,1.75,2.0")], workers=1).rows
    tf = [r["tf_days"] for r in rows]
    assert all(r["verified"] for r in rows) and tf[0] >= tf[1] - 0.05 >= tf[2] - 0.1
    assert tf[2] < 690.0  # the 738.04-day local optimum is gone


def test_a_point_slower_than_one_it_can_emulate_is_repaired_from_it(earth_mars):
    from esail_opt.ocp.model import build_model
    from esail_opt.ocp.phases import detect_arcs
    from esail_opt.ocp.solve import Structure, find_structures, solve
    from esail_opt.sweep import monotone
    from esail_opt.sweep.grid import GridAxis
    from esail_opt.sweep.table import ROW_KEYS, Table, row_of

    cone10 = earth_mars.with_overrides(["sail.max_cone_angle_deg=10", 'solver.search="single"'])
    axes = [GridAxis(AC, (1.41, 2.0))]
    point = lambda i: cone10.with_overrides([axes[0].override(axes[0].values[i])])  # noqa: E731
    weak = solve_verified(point(0))
    # the stronger sail's genuine worse local optimum: its partial-throttle arc read as a coast (thrust-coast-thrust)
    st = find_structures(point(1))[0]
    coasting = Structure(
        detect_arcs(build_model(point(1)), st.relaxed, max_pulses=0), st.relaxed, st.seed, st.transcription
    )
    strong = solve_verified(point(1), warm_start=solve(point(1), structure=coasting))
    assert strong.solution.tf_days > weak.solution.tf_days + 20.0  # 738 d against 697 d: the violation
    rows = [
        {**{k: None for k in ROW_KEYS}, AC: v, "index": i, **row_of(o), "start": "cold"}
        for i, (v, o) in enumerate(zip(axes[0].values, (weak, strong)))
    ]
    table = Table(rows, {}, {0: weak.solution, 1: strong.solution})
    assert monotone.violations(axes, rows) == [(1, 0, pytest.approx(strong.solution.tf_days - weak.solution.tf_days))]
    fixed = monotone.repair(axes, table, point, lambda p, g: solve_verified(p, guess=g, require=False))
    assert fixed == 1 and rows[1]["verified"] and rows[1]["tf_days"] <= rows[0]["tf_days"] + monotone.SLACK_DAYS
    assert (
        rows[1]["start"] == "from point 0 (monotonicity)"
        and "monotonicity: re-solved from point 0" in rows[1]["notes"][0]
    )
    assert monotone.violations(axes, rows) == [] and "1" in table.plans


def test_the_monotone_axes_are_the_ones_a_stronger_sail_can_emulate():
    from esail_opt.sweep.grid import GridAxis
    from esail_opt.sweep.monotone import EMULATES, violations, weaker_neighbours

    axes = [GridAxis(AC, (1.0, 0.5, 2.0)), GridAxis("arrival.radius_au", (1.3, 1.5))]
    assert set(EMULATES) == {AC, "sail.max_cone_angle_deg"}
    # grid point (a_c 2.0, r 1.5) = index 5: its weaker neighbour is (1.0, 1.5), index 1; the radius is no emulation
    assert weaker_neighbours(axes, 5) == [(1, AC)] and weaker_neighbours(axes, 2) == []
    rows = [{"verified": True, "tf_days": t} for t in (600.0, 770.0, 700.0, 760.0, 590.0, 640.0)]
    assert violations(axes, rows) == [(1, 3, pytest.approx(10.0))]  # (1.0, 1.5) is slower than (0.5, 1.5)


def test_a_transfer_is_called_impossible_only_after_the_other_starts_failed_too(earth_mars):
    from esail_opt.errors import SolveError

    weak = earth_mars.with_overrides([f"{AC}=0.02", "solver.max_tf_days=300.0"])  # far too weak for 300 days
    with pytest.raises(SolveError) as err:
        solve_verified(weak)
    message = str(err.value)
    assert "the transfer may be impossible" in message
    assert "also tried, none converging: " in message
    assert "other transcription (hermite_simpson): " in message and "continuation from 2 a_c: " in message


def test_a_thorough_search_tries_every_family_and_keeps_the_quick_optimum(earth_mars):
    quick = solve_verified(earth_mars)
    thorough = solve_verified(earth_mars.with_overrides(['solver.search="thorough"']))
    families = {s["start"].split(":")[0].split(" (")[0] for s in thorough.starts}
    assert {"primary", "other transcription", "pulse counts", "continuation from 2 a_c", "basin hopping"} <= families
    assert thorough.solution.tf_days <= quick.solution.tf_days + 1e-6  # a superset of the starts: never worse
    assert thorough.search["starts_tried"] > quick.search["starts_tried"]


@pytest.mark.slow
def test_a_launch_window_scan_is_causal():
    """Each point of a scan is the best departure within its month. Departing 2030-04-02..05-03 the template's
    587-day flight is phased to Mars from no date (in 2026-12-20's code the point converged from no start and
    the scan fell back on 1540.98 d); the guess that first coasts on Earth's orbit until Mars comes round
    reaches Mars on 2032-08-15, and the month before, free to depart until 2030-04-02, arrives no later."""
    from esail_opt.astro.ephemeris import jd_from_iso
    from esail_opt.sweep import parse_grid, sweep
    from esail_opt.sweep.monotone import SLACK_DAYS

    problem = Problem.from_file(PROBLEMS / "earth_mars_3d.toml")
    result = sweep(problem, [parse_grid("departure.date=2030-03-02,2030-04-02")], workers=1)
    first, later = result.rows
    assert first["verified"] and later["verified"]
    arrival = [result.plans[i]["epoch_jd"] + result.plans[i]["metadata"]["tf_days"] for i in (0, 1)]
    assert arrival[1] == pytest.approx(jd_from_iso("2032-08-15"), abs=2.0)
    assert arrival[0] <= arrival[1] + SLACK_DAYS  # waiting for the later departure arrives no sooner


@pytest.mark.slow
def test_a_launch_window_point_that_arrives_later_than_a_later_departure_waits_for_it():
    """The causality repair: free to depart 2030-01-31..03-02, one descent reaches Mars only on 2034-01-17
    (1447.8 d), while the month after arrives 2032-08-13; re-solved to wait for that departure (its window
    widened to reach it, the later point's trajectory as the start), the earlier point arrives with it."""
    from esail_opt.sweep import parse_grid, sweep
    from esail_opt.sweep.monotone import SLACK_DAYS

    problem = Problem.from_file(PROBLEMS / "earth_mars_3d.toml")
    result = sweep(problem, [parse_grid("departure.date=2030-01-31,2030-03-02")], workers=1)
    first, later = result.rows
    assert first["verified"] and later["verified"]
    arrival = [result.plans[i]["epoch_jd"] + result.plans[i]["metadata"]["tf_days"] for i in (0, 1)]
    assert arrival[0] <= arrival[1] + SLACK_DAYS
    assert first["start"] == "waits for point 1 (causality)"
    assert first["notes"][0].startswith("causality: arrived 2034-")  # what the repair mended, said
    assert first["departure_date"] >= later["departure_date"][:10] >= "2030-03-02"  # it waits for the later departure
