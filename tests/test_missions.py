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
    "name": "earth_mars_flyby", "frame": "3d",
    "departure": {"kind": "body", "body": "earth", "date": "2030-06-01"},
    "arrival": {"kind": "flyby", "body": "mars"},
    "sail": {"law": "flat", "characteristic_acceleration_mm_s2": 1.0, "radial_exponent": 1.0, "max_cone_angle_deg": 60.0},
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


def test_a_launcher_c3_is_used_up_to_its_limit_and_shortens_the_flight(free_flyby):
    launched = solve_verified(_problem(departure__c3_km2_s2=9.0))
    s = launched.summary()
    assert launched.verified
    ipopt_slack = launched.solution.problem.solver.tol * (CANONICAL.speed_m_s / 1e3) ** 2  # 1e-8 canonical, in km^2/s^2
    assert s["departure_c3_km2_s2"] <= 9.0 + ipopt_slack and s["departure_v_inf_km_s"] == pytest.approx(3.0, abs=0.01)
    _, v_earth = planet_state("earth", launched.plan.epoch_jd)  # the plan starts at the launch
    assert np.linalg.norm(np.asarray(launched.plan.departure_state)[3:] - v_earth) / 1e3 == pytest.approx(3.0, abs=0.01)
    assert launched.solution.tf_days < free_flyby.solution.tf_days - 30.0


def test_sizing_earth_mars_for_its_own_time_gives_back_its_sail():
    """The issue's check: a_c = 0.5 mm/s^2 flies earth_mars in 587.2432 d, so sizing for that time, from a
    first try of twice the sail, gives back 0.5 mm/s^2 (to 0.5 %)."""
    problem = Problem.from_file("problems/earth_mars.toml", ['objective.kind="minimum_acceleration"',
                                                             "objective.tf_days=587.2432",
                                                             "sail.characteristic_acceleration_mm_s2=1.0"])
    sized = solve_verified(problem)
    s = sized.summary()
    assert sized.verified
    assert s["characteristic_acceleration_mm_s2"] == pytest.approx(0.5, rel=0.005)
    assert s["tf_days"] == pytest.approx(587.2432, rel=1e-4)
    assert len(s["sizing_steps"]) >= 2 and s["sizing_steps"][0]["characteristic_acceleration_mm_s2"] == 1.0


def test_a_shorter_time_needs_a_larger_sail():
    base = ['objective.kind="minimum_acceleration"']
    sized = [solve_verified(Problem.from_file("problems/earth_mars.toml", base + [f"objective.tf_days={t}"])).summary()
             for t in (500.0, 700.0)]
    a500, a700 = (s["characteristic_acceleration_mm_s2"] for s in sized)
    assert a500 > 0.5 > a700


@pytest.mark.parametrize("changes, words", [
    ({"objective__kind": "maximum_v_inf", "objective__tf_days": 400.0, "arrival__kind": "body"},
     "needs an arrival with a v_inf"),
    ({"objective__kind": "maximum_v_inf"}, "needs a fixed time"),
    ({"objective__kind": "minimum_acceleration"}, "objective.tf_days is required"),
    ({"objective__kind": "minimum_acceleration", "objective__tf_days": 9000.0}, "exceeds solver.max_tf_days"),
    ({"departure__c3_km2_s2": -1.0}, "departure.c3_km2_s2"),
    ({"arrival__max_v_inf_km_s": 0.0}, "arrival.max_v_inf_km_s"),
])
def test_mission_keys_out_of_place_are_refused_by_name(changes, words):
    with pytest.raises(ProblemError, match=words.replace(".", r"\.")):
        _problem(**changes)


def test_sizing_refuses_a_physical_design():
    with pytest.raises(ProblemError, match="minimum_acceleration"):
        Problem.from_dict({**MARS_FLYBY, "sail": {"law": "flat", "max_voltage_kv": 20.0, "payload_fraction": 0.2},
                           "objective": {"kind": "minimum_acceleration", "tf_days": 400.0}}, "x")
