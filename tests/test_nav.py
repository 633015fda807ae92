"""Navigation plans: building, files (JSON, CSV, OEM), validation errors, and the validating replay."""

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro import kepler
from esail_opt.errors import PlanError
from esail_opt.nav.io import export_csv, export_oem, load_plan, plan_to_dict, read_csv, read_oem, save_plan
from esail_opt.nav.plan import NavigationPlan, PlanSegment, plan_from_solution
from esail_opt.nav.propagate import replay
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve
from esail_opt.units import MU_SUN_M3_S2

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture(scope="module")
def earth_mars_plan():
    return plan_from_solution(solve(Problem.from_file(PROBLEMS / "earth_mars.toml")))


def test_default_earth_mars_replay_misses_by_less_than_100_km(earth_mars_plan):
    r = replay(earth_mars_plan)
    assert r.miss_position_km < 100.0 and r.miss_velocity_m_s < 0.1
    assert r.tf_days == pytest.approx(earth_mars_plan.tf_days, rel=1e-12)
    assert r.times_s[-1] == earth_mars_plan.t_end_s  # the replay stops exactly at the plan's end


def test_replay_tolerance_refinement_reaches_1_km():
    outcome = solve_verified(Problem.from_file(PROBLEMS / "earth_mars.toml"), 1.0)
    assert outcome.verified and outcome.replay.miss_position_km < 1.0
    assert outcome.rounds[0]["miss_position_km"] > 1.0  # the first mesh did not meet it: refinement did the work
    assert "within 1 km" in outcome.message()


def test_plan_switching_times_are_the_solution_phase_boundaries(earth_mars_plan):
    kinds = [s.kind for s in earth_mars_plan.segments]
    assert kinds == ["thrust", "coast", "thrust"]
    (a, b), = earth_mars_plan.coast_arcs_days
    assert b - a == pytest.approx(88.0, abs=2.0)


def test_two_independent_integrators_agree_on_a_thrusting_replay(earth_mars_plan):
    a = replay(earth_mars_plan, "cvodes")
    b = replay(earth_mars_plan, "dop853")
    assert np.max(np.linalg.norm(a.states[:3] - b.states[:3], axis=0)) < 50.0  # metres, over 587 days


def _coast_plan(state, days):
    t_end = days * 86400.0
    return NavigationPlan(
        problem="coast", epoch_jd=2451545.0, planar=False, sail={"law": "cone", "characteristic_acceleration_m_s2": 1e-4},
        control_layout=("w_R", "w_T", "w_N"), segments=(PlanSegment("coast", 0.0, t_end),),
        departure_state=tuple(state), target={"kind": "distance", "radius_m": 1.0},
        nominal_times_s=(0.0,), nominal_states=tuple((v,) for v in state),
    )


@pytest.mark.parametrize("integrator, tol_m", [("cvodes", 1.0), ("dop853", 1.0)])
def test_coast_replay_matches_analytic_kepler_to_a_metre_over_100_days(integrator, tol_m):
    r0 = np.array([1.2e11, 0.3e11, 0.05e11])
    v0 = np.array([-5e3, 31e3, 1.5e3])  # an eccentric, inclined heliocentric orbit
    plan = _coast_plan(np.concatenate([r0, v0]), 100.0)
    rep = replay(plan, integrator)
    r, v = kepler.propagate(r0, v0, 100 * 86400.0, MU_SUN_M3_S2)
    assert np.linalg.norm(rep.states[:3, -1] - r) < tol_m
    assert np.linalg.norm(rep.states[3:, -1] - v) < 1e-6


def test_replay_never_extrapolates_beyond_the_plan(earth_mars_plan):
    with pytest.raises(PlanError, match="beyond the plan's end"):
        replay(earth_mars_plan, until_s=earth_mars_plan.t_end_s + 3600.0)
    part = replay(earth_mars_plan, until_s=earth_mars_plan.t_end_s / 3.0)
    assert part.times_s[-1] == pytest.approx(earth_mars_plan.t_end_s / 3.0)


def test_json_round_trip_is_exact(earth_mars_plan, tmp_path):
    path = save_plan(earth_mars_plan, tmp_path / "plan.json")
    assert load_plan(path) == earth_mars_plan


def test_csv_round_trip(earth_mars_plan, tmp_path):
    t, x = read_csv(export_csv(earth_mars_plan, tmp_path / "plan.csv"))
    t0, x0 = earth_mars_plan.nominal()
    np.testing.assert_array_equal(t, t0)
    np.testing.assert_array_equal(x, x0)
    header = (tmp_path / "plan.csv").read_text().splitlines()[0]
    assert "x_m" in header and "vx_m_s" in header and "time_days" in header


def test_oem_round_trip_through_the_oem_library(earth_mars_plan, tmp_path):
    t, x = read_oem(export_oem(earth_mars_plan, tmp_path / "plan.oem"), earth_mars_plan.epoch_jd)
    t0, x0 = earth_mars_plan.nominal()
    # segment boundaries open the next OEM segment too: compare at unique epochs
    keep = np.concatenate([[True], np.diff(t) > 1e-3])
    t, x = t[keep], x[:, keep]
    assert t.shape == t0.shape
    assert np.max(np.abs(t - t0)) < 1e-3  # the OEM epochs carry milliseconds
    assert np.max(np.abs(x[:3] - x0[:3])) < 1.0  # metres (15 significant digits in km)
    assert np.max(np.abs(x[3:] - x0[3:])) < 1e-6
    text = (tmp_path / "plan.oem").read_text()
    assert "CCSDS_OEM_VERS = 2.0" in text and "CENTER_NAME = SUN" in text


def _bad(plan_dict, tmp_path, name="bad.json"):
    p = tmp_path / name
    p.write_text(json.dumps(plan_dict))
    return p


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.pop("departure_state"), r"required field 'departure_state' is missing"),
        (lambda d: d.update(schema_version=0), r"field 'schema_version' = 0; this esail_opt reads schema 1"),
        (lambda d: d["sail"].update(law="photon_sail"), r"field 'sail\.law' = 'photon_sail' is invalid"),
        (lambda d: d["segments"][1].update(t_end_s=d["segments"][1]["t_start_s"] - 1.0), r"field 'segments\[1\]\.t_end_s'.*times must increase"),
        (lambda d: d["segments"][0]["controls"][0].__setitem__(3, None), r"segments\[0\]\.controls"),
        (lambda d: d.update(bogus=1), r"unknown field\(s\) \['bogus'\]"),
    ],
)
def test_malformed_plans_raise_plan_error_naming_the_field(earth_mars_plan, tmp_path, mutate, message):
    d = json.loads(json.dumps(plan_to_dict(earth_mars_plan)))
    mutate(d)
    with pytest.raises(PlanError, match=message):
        load_plan(_bad(d, tmp_path))


def test_nan_in_a_plan_file_is_refused(earth_mars_plan, tmp_path):
    text = json.dumps(plan_to_dict(earth_mars_plan)).replace(str(earth_mars_plan.departure_state[0]), "NaN", 1)
    p = tmp_path / "nan.json"
    p.write_text(text)
    with pytest.raises(PlanError, match="NaN"):
        load_plan(p)


def test_plan_needs_a_converged_solution(earth_mars_plan):
    class Failed:
        status = "Maximum_Iterations_Exceeded"

    with pytest.raises(PlanError, match="needs a converged solution"):
        plan_from_solution(Failed())
    with pytest.raises(PlanError, match="field 'segments\\[0\\]\\.kind'"):
        replace(earth_mars_plan, segments=(replace(earth_mars_plan.segments[0], kind="drift"),) + earth_mars_plan.segments[1:])


def test_interrupted_export_keeps_the_previous_plan(earth_mars_plan, tmp_path, monkeypatch):
    path = save_plan(earth_mars_plan, tmp_path / "plan.json")
    good = path.read_bytes()

    def crash(fd):
        raise OSError("disk pulled out")

    monkeypatch.setattr(os, "fsync", crash)
    with pytest.raises(OSError):
        save_plan(replace(earth_mars_plan, problem="other"), path)
    assert path.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["plan.json"]  # no temporary file left behind


@pytest.mark.parametrize("name, max_miss_km", [
    ("earth_mars_1mm", 100.0), ("earth_venus", 100.0), ("earth_mars_flat", 100.0),
    ("earth_mars_3d", 100.0), ("asteroid_rendezvous", 100.0),
])
def test_every_shipped_problem_plan_replays(name, max_miss_km, tmp_path):
    plan = plan_from_solution(solve(Problem.from_file(PROBLEMS / f"{name}.toml")))
    loaded = load_plan(save_plan(plan, tmp_path / "plan.json"))
    r = replay(loaded)
    assert r.miss_position_km < max_miss_km, r.summary()
    assert r.replay_seconds < 5.0


@pytest.mark.slow
def test_outbound_plan_reaches_100_au_within_days_of_the_planned_date():
    plan = plan_from_solution(solve(Problem.from_file(PROBLEMS / "outbound_100au.toml")))
    r = replay(plan)
    assert abs(r.arrival_time_error_days) < 5.0, r.summary()  # over about 21 years


def test_cli_solve_replay_export_and_main_job(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "esail_opt.cli", *args], capture_output=True, text=True, timeout=600)

    res = run("run", "earth_mars", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert "replay_miss_km" in res.stdout and (tmp_path / "replay.png").exists()
    res = run("replay", str(tmp_path / "plan.json"), "--json")
    out = json.loads(res.stdout)
    assert out["miss_position_km"] < 100.0 and out["miss_velocity_m_s"] < 0.1
    assert out["tf_days"] == pytest.approx(587.0, abs=1.0)
    for fmt in ("csv", "oem"):
        res = run("export", str(tmp_path / "plan.json"), "--format", fmt)
        assert res.returncode == 0 and Path(res.stdout.strip()).exists()
    (tmp_path / "broken.json").write_text("{\"schema_version\": 1}")
    res = run("replay", str(tmp_path / "broken.json"))
    assert res.returncode == 2 and "required field" in res.stderr and "Traceback" not in res.stderr
