"""Missions beyond rendezvous: a flyby and its arrival v_inf, a launcher's C3, sizing a sail for a fixed time,
the largest v_inf at a fixed time. Each is solved by IPOPT and verified by replaying its plan."""

from __future__ import annotations

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.ephemeris import planet_state
from esail_opt.errors import ProblemError
from esail_opt.nav.io import load_plan, save_plan
from esail_opt.nav.propagate import replay
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.problem import Problem

MARS_FLYBY = {
    "name": "earth_mars_flyby",
    "frame": "3d",
    "departure": {"kind": "body", "body": "earth", "date": "2030-06-01"},
    "arrival": {"kind": "flyby", "body": "mars"},
    "sail": {
        "law": "flat",
        "characteristic_acceleration_mm_s2": 1.0,
        "radial_exponent": 1.0,
        "max_cone_angle_deg": 60.0,
    },
    "solver": {"transcription": "radau", "segments": 30, "search": "single"},
}


def _problem(**changes) -> Problem:
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in MARS_FLYBY.items()}
    for key, value in changes.items():
        section, name = key.split("__")
        data.setdefault(section, {})[name] = value
    return Problem.from_dict(data, "mars_flyby")


@pytest.fixture(scope="module")
def free_flyby():
    return solve_verified(_problem())


def _v_inf_km_s(plan_or_state, jd: float, state: np.ndarray) -> float:
    r, v = planet_state("mars", jd)
    return float(np.linalg.norm(state[3:] - v)) / 1e3


def test_a_flyby_meets_the_planet_and_reports_its_arrival_v_inf(free_flyby, tmp_path):
    s = free_flyby.summary()
    assert free_flyby.verified and s["replay_miss_position_km"] <= 100.0
    plan = load_plan(save_plan(free_flyby.plan, tmp_path / "plan.json"))
    flown = replay(plan)
    jd = plan.epoch_jd + flown.times_s[-1] / 86400.0
    r_mars, _ = planet_state("mars", jd)
    assert np.linalg.norm(flown.states[:3, -1] - r_mars) / 1e3 <= 100.0  # at Mars, measured here
    replayed_v_inf = _v_inf_km_s(plan, jd, flown.states[:, -1])
    assert s["replay_arrival_v_inf_km_s"] == pytest.approx(replayed_v_inf, abs=1e-6)
    assert s["arrival_v_inf_km_s"] == pytest.approx(replayed_v_inf, abs=0.01)  # the optimizer's and the replay's
    assert 3.0 < s["arrival_v_inf_km_s"] < 30.0  # no rendezvous: a Hohmann-like arrival is ~2.6 km/s, this flies by


def test_ensembles_refuse_a_flyby_plan_by_name(free_flyby, tmp_path):
    import subprocess
    import sys

    plan = save_plan(free_flyby.plan, tmp_path / "plan.json")
    run = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "navigate", str(plan), "--runs", "2"], capture_output=True, text=True
    )
    assert run.returncode != 0 and "plan target kind 'flyby'" in run.stderr and "not built yet" in run.stderr


@pytest.mark.slow
def test_a_flyby_is_faster_than_the_rendezvous_with_the_same_sail(free_flyby):
    rendezvous = solve_verified(_problem(arrival__kind="body"))
    assert free_flyby.solution.tf_days < rendezvous.solution.tf_days - 30.0


def test_a_bound_on_v_inf_holds_and_costs_time(free_flyby):
    free_v_inf = free_flyby.summary()["arrival_v_inf_km_s"]
    bound = round(free_v_inf - 3.0, 1)
    bounded = solve_verified(_problem(arrival__max_v_inf_km_s=bound))
    s = bounded.summary()
    assert bounded.verified and s["replay_arrival_v_inf_km_s"] <= bound + 1e-4  # 0.1 m/s replay tolerance
    assert bounded.solution.tf_days > free_flyby.solution.tf_days


def test_the_largest_v_inf_at_a_fixed_time_beats_the_minimum_time_flyby(free_flyby):
    tf = round(free_flyby.solution.tf_days + 30.0, 1)
    fastest = solve_verified(_problem(objective__kind="maximum_v_inf", objective__tf_days=tf, solver__search="quick"))
    s = fastest.summary()
    assert fastest.verified and s["tf_days"] == pytest.approx(tf, abs=1e-6)
    assert s["replay_arrival_v_inf_km_s"] > free_flyby.summary()["arrival_v_inf_km_s"] + 0.3
    assert "fixes the flight time" in s["optimality"]["reason"]


CONE_SAIL = {"sail__law": "cone", "sail__max_cone_angle_deg": 35.0}


def test_a_launcher_c3_is_used_up_to_its_limit_and_shortens_the_flight():
    """The C3 belongs to the departure, whatever the law: flown with the cone model, whose refinement is quick (the
    flat sail's pitch flip made this test's refinement take 40-55 s of the default suite; about 5 s here)."""
    free = solve_verified(_problem(**CONE_SAIL))
    launched = solve_verified(_problem(departure__c3_km2_s2=9.0, **CONE_SAIL))
    s = launched.summary()
    assert launched.verified
    ipopt_slack = launched.solution.problem.solver.tol * (CANONICAL.speed_m_s / 1e3) ** 2  # 1e-8 canonical, in km^2/s^2
    assert s["departure_c3_km2_s2"] <= 9.0 + ipopt_slack and s["departure_v_inf_km_s"] == pytest.approx(3.0, abs=0.01)
    _, v_earth = planet_state("earth", launched.plan.epoch_jd)  # the plan starts at the launch
    assert np.linalg.norm(np.asarray(launched.plan.departure_state)[3:] - v_earth) / 1e3 == pytest.approx(3.0, abs=0.01)
    assert free.verified and launched.solution.tf_days < free.solution.tf_days - 30.0


def test_sizing_earth_mars_for_its_own_time_gives_back_its_sail():
    """The issue's check: a_c = 0.5 mm/s^2 flies earth_mars in 587.2432 d, so sizing for that time, from a
    first try of twice the sail, gives back 0.5 mm/s^2 (to 0.5 %)."""
    problem = Problem.from_file(
        "problems/earth_mars.toml",
        [
            'objective.kind="minimum_acceleration"',
            "objective.tf_days=587.2432",
            "sail.characteristic_acceleration_mm_s2=1.0",
        ],
    )
    sized = solve_verified(problem)
    s = sized.summary()
    assert sized.verified
    assert s["characteristic_acceleration_mm_s2"] == pytest.approx(0.5, rel=0.005)
    assert s["tf_days"] == pytest.approx(587.2432, rel=1e-4)
    assert len(s["sizing_steps"]) >= 2 and s["sizing_steps"][0]["characteristic_acceleration_mm_s2"] == 1.0


def test_a_shorter_time_needs_a_larger_sail():
    base = ['objective.kind="minimum_acceleration"']
    sized = [
        solve_verified(Problem.from_file("problems/earth_mars.toml", base + [f"objective.tf_days={t}"])).summary()
        for t in (500.0, 700.0)
    ]
    a500, a700 = (s["characteristic_acceleration_mm_s2"] for s in sized)
    assert a500 > 0.5 > a700


@pytest.mark.parametrize(
    "changes, words",
    [
        (
            {"objective__kind": "maximum_v_inf", "objective__tf_days": 400.0, "arrival__kind": "body"},
            "needs an arrival with a v_inf",
        ),
        ({"objective__kind": "maximum_v_inf"}, "needs a fixed time"),
        ({"objective__kind": "minimum_acceleration"}, "objective.tf_days is required"),
        ({"objective__kind": "minimum_acceleration", "objective__tf_days": 9000.0}, "exceeds solver.max_tf_days"),
        ({"departure__c3_km2_s2": -1.0}, "departure.c3_km2_s2"),
        ({"arrival__max_v_inf_km_s": 0.0}, "arrival.max_v_inf_km_s"),
    ],
)
def test_mission_keys_out_of_place_are_refused_by_name(changes, words):
    with pytest.raises(ProblemError, match=words.replace(".", r"\.")):
        _problem(**changes)


def test_sizing_refuses_a_physical_design():
    with pytest.raises(ProblemError, match="minimum_acceleration"):
        Problem.from_dict(
            {
                **MARS_FLYBY,
                "sail": {"law": "flat", "max_voltage_kv": 20.0, "payload_fraction": 0.2},
                "objective": {"kind": "minimum_acceleration", "tf_days": 400.0},
            },
            "x",
        )


# --- small bodies by name ----------------------------------------------------------------------------


def test_the_catalogue_names_its_sources_and_derives_comet_elements():
    from esail_opt.astro.small_bodies import catalogue, find_small_body

    bodies = catalogue()
    assert len(bodies) >= 20 and {"apophis", "bennu", "ceres", "67p", "halley", "encke"} <= set(bodies)
    for entry in bodies.values():
        assert entry.source and entry.solution
        el = entry.elements()
        assert 0.0 <= el.eccentricity < 1.0 and el.semi_major_axis_m > 0.0
    encke = find_small_body("2P")  # given by q and the time of perihelion in JPL's comet table
    q_au = encke.semi_major_axis_m * (1.0 - encke.eccentricity) / 1.495978707e11
    assert q_au == pytest.approx(0.33594951, rel=1e-9)
    r, _ = encke.elements().state(2457822.53668)  # its perihelion passage: the Sun distance is q
    assert np.linalg.norm(r) / 1.495978707e11 == pytest.approx(q_au, rel=1e-6)
    assert find_small_body("99942") is bodies["apophis"] and find_small_body("67P") is bodies["67p"]


def test_an_asteroid_by_name_is_a_verified_3d_rendezvous_and_its_plan_carries_the_elements(tmp_path):
    from esail_opt.astro.small_bodies import find_small_body

    fixed_date = [
        'solver.search="single"',
        "departure.window_days=0.0",
        "solver.multistart=1",
        # at this fixed date the Radau primary ends infeasible after some 600 iterations (about 6 s) before the
        # other transcription verifies; Hermite-Simpson, the transcription that verifies, directly
        'solver.transcription="hermite_simpson"',
    ]  # the suite's quick case
    outcome = solve_verified(Problem.from_file("problems/apophis_rendezvous.toml", fixed_date))
    assert outcome.verified
    target = outcome.plan.target
    assert target["kind"] == "elements" and target["name"] == "apophis"
    plan = load_plan(save_plan(outcome.plan, tmp_path / "plan.json"))
    flown = replay(plan)
    jd = plan.epoch_jd + flown.times_s[-1] / 86400.0
    r, v = find_small_body("apophis").elements().state(jd)  # the catalogue's Apophis, measured here
    assert np.linalg.norm(flown.states[:3, -1] - r) / 1e3 <= 100.0
    assert np.linalg.norm(flown.states[3:, -1] - v) <= 0.1


def test_a_small_body_flyby_carries_its_elements_in_the_plan():
    outcome = solve_verified(_problem(arrival__body="bennu"))
    assert outcome.verified and outcome.plan.target["kind"] == "flyby"
    assert outcome.plan.target["semi_major_axis_m"] > 0 and "replay_arrival_v_inf_km_s" in outcome.summary()


def test_a_rendezvous_beyond_the_coordinates_is_refused_by_name_and_a_flyby_is_not():
    with pytest.raises(
        ProblemError, match=r"rendezvous with halley \(e = 0\.968, i = 162\.2 deg\).*arrival\.kind = 'flyby'"
    ):
        _problem(arrival__kind="body", arrival__body="halley")
    assert _problem(arrival__body="halley").arrival.get("body") == "halley"  # a flyby's end state is free
    assert _problem(arrival__kind="body", arrival__body="halley", solver__coordinates="cartesian")


def test_a_cartesian_3d_problem_gets_a_planar_template_in_polar_coordinates():
    """The 3-D guess solves a planar template with the problem's solver settings; a planar problem has polar
    coordinates only, so the template of a ``solver.coordinates = "cartesian"`` problem (the way the refusal
    above points to) must not inherit them."""
    from esail_opt.ocp.guess import planar_template_problem

    problem = _problem(arrival__kind="body", arrival__body="halley", solver__coordinates="cartesian")
    template = planar_template_problem(problem, 1.0, 17.8)
    assert template.frame == "planar" and template.solver.coordinates == "auto"
    assert template.solver.transcription == problem.solver.transcription


def test_an_unknown_body_is_refused_naming_the_catalogue():
    with pytest.raises(ProblemError, match=r"arrival\.body = 'apophys'.*apophis"):
        _problem(arrival__body="apophys")


def test_the_bodies_command_lists_planets_and_small_bodies():
    import json
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "bodies", "--json"], capture_output=True, text=True, check=True
    ).stdout
    rows = {r["name"]: r for r in json.loads(out)}
    assert {"uranus", "neptune", "apophis", "halley"} <= set(rows)
    assert (
        rows["apophis"]["semi_major_axis_au"] == pytest.approx(0.9224, abs=1e-4)
        and "JPL" in rows["apophis"]["solution"]
    )


# --- escape and the Sun-distance speed floor ---------------------------------------------------------


def test_escape_reaches_its_asymptotic_speed_in_the_replay():
    outcome = solve_verified(Problem.from_file("problems/escape_10kms.toml", ['solver.search="single"']))
    s = outcome.summary()
    assert outcome.verified and s["asymptotic_speed_km_s"] >= 10.0 - 1e-6
    final = outcome.replay.states[:, -1]  # v^2 - 2 mu / r of the replayed end, computed here
    from esail_opt.units import MU_SUN_M3_S2

    v_inf = np.sqrt(final[3:] @ final[3:] - 2.0 * MU_SUN_M3_S2 / np.linalg.norm(final[:3])) / 1e3
    assert v_inf == pytest.approx(s["replay_asymptotic_speed_km_s"], abs=1e-9) and v_inf >= 10.0 - 1e-4


def test_a_speed_floor_at_a_sun_distance_holds_and_costs_time():
    base = Problem.from_dict(
        {
            "name": "to_5au",
            "frame": "planar",
            "departure": {"kind": "circular", "radius_au": 1.0},
            "arrival": {"kind": "distance", "radius_au": 5.0},
            "sail": {
                "law": "flat",
                "characteristic_acceleration_mm_s2": 1.0,
                "radial_exponent": 1.0,
                "max_cone_angle_deg": 60.0,
            },
            "coasting": {"allowed": False},
            "solver": {"segments": 40, "search": "single", "max_tf_days": 20000.0},
        },
        "to_5au",
    )
    free = solve_verified(base).summary()
    floor = round(free["arrival_speed_km_s"] + 3.0, 1)
    fast = solve_verified(base.with_overrides([f"arrival.min_speed_km_s={floor}"])).summary()
    assert fast["verified"] and fast["replay_arrival_speed_km_s"] >= floor - 1e-4
    assert fast["tf_days"] > free["tf_days"]


# --- the sail's cut-off ----------------------------------------------------------------------------


def test_a_cutoff_distance_is_an_exact_switch_to_a_ballistic_arc(free_flyby, tmp_path):
    outcome = solve_verified(_problem(sail__cutoff_sun_distance_au=1.2))
    s = outcome.summary()
    assert outcome.verified
    assert s["sail_cutoff_sun_distance_au"] == pytest.approx(1.2, abs=1e-7)
    assert s["phases"][-1] == "coast" and s["coast_arcs_days"][-1][0] == pytest.approx(s["sail_cutoff_day"], abs=1e-9)
    plan = load_plan(save_plan(outcome.plan, tmp_path / "plan.json"))
    assert plan.segments[-1].kind == "coast"
    flown = replay(plan)
    t_cut = s["sail_cutoff_day"] * 86400.0
    before = flown.dense_states[:3, flown.dense_times_s <= t_cut + 1.0]  # the powered flight stays inside 1.2 au
    assert np.linalg.norm(before, axis=0).max() / 1.495978707e11 <= 1.2 + 1e-6
    assert outcome.solution.tf_days >= free_flyby.solution.tf_days - 1e-3  # a constraint cannot make it faster


@pytest.mark.slow
def test_a_cutoff_date_is_the_switch():
    outcome = solve_verified(_problem(**{"sail__cutoff_date": "2031-01-01"}))
    s = outcome.summary()
    assert outcome.verified and s["sail_cutoff_date"] == "2031-01-01"
    assert s["sail_cutoff_day"] == pytest.approx(214.0, abs=1e-6)  # 2030-06-01 to 2031-01-01


def test_a_cutoff_date_needs_a_dated_problem_and_one_cutoff():
    with pytest.raises(ProblemError, match=r"sail\.cutoff_date.*needs a dated departure"):
        Problem.from_file("problems/earth_mars.toml", ['sail.cutoff_date="2031-01-01"'])
    with pytest.raises(ProblemError, match="give one cut-off, not both"):
        _problem(sail__cutoff_date="2031-01-01", sail__cutoff_sun_distance_au=1.2)


# --- the mission library -----------------------------------------------------------------------------

LIBRARY = {  # shipped problem: the key its summary must report
    "uranus_flyby": "arrival_v_inf_km_s",
    "uranus_flyby_jettison": "sail_cutoff_date",
    "neptune_flyby_jettison": "sail_cutoff_date",
    "apophis_rendezvous": "replay_miss_position_km",
    "comet_67p_rendezvous": "replay_miss_position_km",
    "earth_mars_sizing": "characteristic_acceleration_mm_s2",
    "escape_10kms": "asymptotic_speed_km_s",
}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(LIBRARY))
def test_every_mission_of_the_library_solves_and_verifies_through_the_command_line(name):
    import json
    import subprocess
    import sys

    run = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", name, "--json"], capture_output=True, text=True, timeout=1800
    )
    assert run.returncode == 0, run.stderr[-2000:]
    s = json.loads(run.stdout)
    assert s["verified"] is True and LIBRARY[name] in s
    if name.endswith("_flyby_jettison"):
        assert s["sail_cutoff_sun_distance_au"] == pytest.approx(9.5, abs=1e-6)
    if name == "earth_mars_sizing":
        assert s["tf_days"] == pytest.approx(500.0, rel=1e-4) and s["characteristic_acceleration_mm_s2"] > 0.5


BODY_SAILS = {  # bodies that apophis_rendezvous's 1 mm/s^2 sail does not verify within 5 minutes: the sail each needs
    # Phaethon (q = 0.14 au, e = 0.89): at 2 mm/s^2 a verified 400.3 d rendezvous in about 15 s
    "phaethon": ["sail.characteristic_acceleration_mm_s2=2.0", "solver.max_tf_days=8000"],
    # Hektor (a Jupiter trojan at 5.2 au, i = 18 deg): at 2 mm/s^2 a verified 2296.3 d rendezvous in 7-11 minutes
    # beside another job on 2 cores (its 30-segment mesh misses by far more than the tolerance, so the final mesh of
    # 362 segments is solved cold too; both give 2296.31 d); one descent: the search would add a solve of that size
    "hektor": ["sail.characteristic_acceleration_mm_s2=2.0", "solver.max_tf_days=8000", 'solver.search="single"'],
}


def _catalogue_cases():
    from esail_opt.astro.small_bodies import catalogue

    not_tried = {
        "halley": "refused by name: its retrograde orbit lies outside the equinoctial box (test above)",
        "chiron": "a centaur at 13.7 au: infeasible within 5000 d at 1 mm/s^2; not verified within 10 minutes at 2 "
        "or 3 mm/s^2 with solver.max_tf_days = 15000, nor within 45 minutes at 3 mm/s^2 with one descent",
    }
    for name in (
        "wild2",
        "encke",
        "wirtanen",
    ):  # each verified in 2-3 minutes (the note's sweep): kept out of CI's time
        not_tried[name] = "verified by esail-opt solve apophis_rendezvous --set arrival.body=... (2-3 min): not in CI"
    return [
        pytest.param(name, marks=pytest.mark.skip(reason=not_tried[name])) if name in not_tried else name
        for name in catalogue()
    ]


@pytest.mark.slow
@pytest.mark.parametrize("name", _catalogue_cases())
def test_every_catalogued_body_is_a_verified_rendezvous_by_name(name):
    """apophis_rendezvous's sail and launch year (cone 35 deg, a_c = 1 mm/s^2 ~ 1/r, launch over 2030) with
    arrival.body set to each catalogue name, or the larger sail of BODY_SAILS that the body needs; the plan's
    target is that body's catalogue orbit."""
    from esail_opt.astro.small_bodies import find_small_body

    overrides = [f'arrival.body="{name}"', *BODY_SAILS.get(name, [])]
    outcome = solve_verified(Problem.from_file("problems/apophis_rendezvous.toml", overrides))
    assert outcome.verified and outcome.plan.target["name"] == name
    el = find_small_body(name).elements()
    assert outcome.plan.target["semi_major_axis_m"] == pytest.approx(el.semi_major_axis_m, rel=1e-12)
