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
    ((a, b),) = earth_mars_plan.coast_arcs_days
    assert b - a == pytest.approx(88.0, abs=2.0)


def test_two_independent_integrators_agree_on_a_thrusting_replay(earth_mars_plan):
    a = replay(earth_mars_plan, "cvodes")
    b = replay(earth_mars_plan, "dop853")
    assert np.max(np.linalg.norm(a.states[:3] - b.states[:3], axis=0)) < 50.0  # metres, over 587 days


def _coast_plan(state, days):
    t_end = days * 86400.0
    return NavigationPlan(
        problem="coast",
        epoch_jd=2451545.0,
        planar=False,
        sail={"law": "cone", "characteristic_acceleration_m_s2": 1e-4},
        control_layout=("w_R", "w_T", "w_N"),
        segments=(PlanSegment("coast", 0.0, t_end),),
        departure_state=tuple(state),
        target={"kind": "distance", "radius_m": 1.0},
        nominal_times_s=(0.0,),
        nominal_states=tuple((v,) for v in state),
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
        (
            lambda d: d["segments"][1].update(t_end_s=d["segments"][1]["t_start_s"] - 1.0),
            r"field 'segments\[1\]\.t_end_s'.*times must increase",
        ),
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
        replace(
            earth_mars_plan,
            segments=(replace(earth_mars_plan.segments[0], kind="drift"),) + earth_mars_plan.segments[1:],
        )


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


# every shipped problem's plan, saved, loaded and replayed: tests/test_solve.py, beside its cold solve


@pytest.mark.slow
def test_outbound_plan_reaches_100_au_within_days_of_the_planned_date():
    # the plan a user gets (solve_verified: a raw collocation optimum on its first mesh may arrive months late)
    problem = Problem.from_file(PROBLEMS / "outbound_100au.toml").with_overrides(['solver.search="single"'])
    outcome = solve_verified(problem)
    r = replay(outcome.plan)
    assert abs(r.arrival_time_error_days) < 5.0, r.summary()  # over about 21 years


def test_cli_solve_replay_export_and_main_job(tmp_path):
    def run(*args):
        return subprocess.run(
            [sys.executable, "-m", "esail_opt.cli", *args], capture_output=True, text=True, timeout=600
        )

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
    (tmp_path / "broken.json").write_text('{"schema_version": 1}')
    res = run("replay", str(tmp_path / "broken.json"))
    assert res.returncode == 2 and "required field" in res.stderr and "Traceback" not in res.stderr


# --- one loader, one validation (the "trust" issue) -----------------------------------------------------


def _plan_dict(plan):
    return json.loads(json.dumps(plan_to_dict(plan)))


def _sail_dict(plan, throttle=1.0):
    """``plan`` (a planar cone plan) as a flat-sail plan with throttle: unit normals along w."""
    d = _plan_dict(plan)
    d["sail"] = {"law": "flat", "characteristic_acceleration_m_s2": 5e-4}
    d["control_layout"] = ["n_R", "n_T", "throttle"]
    for s in d["segments"]:
        if s["kind"] == "thrust":
            u = np.array(s["controls"])
            u = u / np.linalg.norm(u, axis=0)
            s["controls"] = np.vstack([u, np.full((1, u.shape[1]), throttle)]).tolist()
    return d


def _scale_control(d, factor, row=None):
    u = np.array(d["segments"][0]["controls"])
    if row is None:
        u *= factor
    else:
        u[row] *= factor
    d["segments"][0]["controls"] = u.tolist()


def _set_cone_point(d):
    d["segments"][0]["controls"][0][2] = 0.5  # w_R
    d["segments"][0]["controls"][1][2] = 0.8  # w_T: 58 degrees off R, outside the 20-degree cone


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d["segments"][0].update(mesh=None), r"field 'segments\[0\]\.mesh' = None is invalid; a list"),
        (lambda d: d["segments"][0].update(controls=[[None]]), r"segments\[0\]\.controls"),
        (
            lambda d: d["segments"][0].update(mesh=[0.5, 0.6] + d["segments"][0]["mesh"][2:]),
            r"segments\[0\]\.mesh.*summing to 1",
        ),
        (
            lambda d: d["segments"][0]["mesh"].__setitem__(0, -d["segments"][0]["mesh"][0]),
            r"segments\[0\]\.mesh.*positive",
        ),
        (lambda d: d["segments"][0]["controls"].pop(), r"segments\[0\]\.controls.*shape \(2, "),
        (lambda d: d["segments"][0]["controls"][0].pop(), r"segments\[0\]\.controls\[0\].*shape \(2, "),
        (
            lambda d: d["segments"][0]["control_tau"].__setitem__(1, 0.5),
            r"segments\[0\]\.control_tau.*control points of radau",
        ),
        (lambda d: d["segments"][0].update(radau_degree=40), r"segments\[0\]\.radau_degree.*1 to 9"),
        (
            lambda d: d["segments"][1].update(controls=[[1.0]]),
            r"segments\[1\]\.controls.*coast segment carries no controls",
        ),
        (lambda d: _scale_control(d, 1.5), r"segments\[0\]\.controls\[:, \d+\].*\|w\| <= 1"),
        (_set_cone_point, r"segments\[0\]\.controls\[:, 2\].*inside the cone of half-angle max_cone_angle_rad"),
        (lambda d: d.update(target={"kind": "circular"}), r"field 'target\.radius_m' = None .*requires: radius_m"),
        (lambda d: d.update(target={"kind": "circular", "radius_m": -1.0}), r"target\.radius_m.*positive"),
        (
            lambda d: d.update(target={"kind": "circular", "radius_m": 2e11, "name": "x"}),
            r"target\.name.*unknown field",
        ),
        (lambda d: d.update(target={"kind": "planet", "name": "pluto"}), r"target\.name.*allowed: mercury"),
        (
            lambda d: d.update(target={"kind": "planet", "name": "mars", "ephemeris": "de430"}),
            r"target\.ephemeris.*allowed: standish, de421",
        ),
        (lambda d: d.update(target={"kind": "state", "state": [1.0, 2.0]}), r"target\.state.*six finite"),
        (lambda d: d.update(target={"kind": "elements", "semi_major_axis_m": 1e11}), r"target\.eccentricity.*requires"),
        (lambda d: d.update(target=[1, 2]), r"field 'target' = \[1, 2\] is invalid; an object"),
        (lambda d: d.update(departure_state=[0.0] * 6), r"departure_state.*0\.01 au"),
        (lambda d: d.update(departure_state=[1e8, 0, 0, 0, 3e4, 0]), r"departure_state.*0\.01 au"),
        (lambda d: d["departure_state"].__setitem__(0, "NaN"), r"departure_state\[0\]' = 'NaN'"),
        (lambda d: d["departure_state"].__setitem__(4, 1e7), r"departure_state.*MAX_SPEED_M_S"),
        (lambda d: d["segments"][-1].update(t_end_s=1e13), r"segments\[2\]\.t_end_s' = 10000000000000\.0.*MAX_SPAN_S"),
        (
            lambda d: d["segments"][1].update(t_start_s=d["segments"][1]["t_start_s"] + 1.0),
            r"segments\[1\]\.t_start_s.*contiguous",
        ),
        (lambda d: d["segments"].reverse(), r"segments\[0\]\.t_start_s.*starts at t = 0"),
        (lambda d: d["segments"][0].update(t_end_s=-5.0), r"segments\[0\]\.t_end_s.*positive duration"),
        (lambda d: d["sail"].update(bogus=1.0), r"sail\.bogus.*unknown parameter of law 'cone'"),
        (lambda d: d["sail"].update(max_cone_angle_rad="0.3"), r"sail\.max_cone_angle_rad' = '0\.3'.*finite number"),
        (
            lambda d: d["sail"].pop("characteristic_acceleration_m_s2"),
            r"sail\.characteristic_acceleration_m_s2.*requires it",
        ),
        (
            lambda d: d["sail"].update(characteristic_acceleration_m_s2=-1.0),
            r"field 'sail'.*characteristic_acceleration_m_s2",
        ),
        (lambda d: d.update(sail=["cone"]), r"field 'sail' = \['cone'\] is invalid; an object"),
        (lambda d: d.update(control_layout=["w_R", "w_T", "throttle"]), r"control_layout.*\['w_R', 'w_T'\]"),
        (lambda d: d.update(epoch_jd="2451545.0"), r"epoch_jd' = '2451545\.0'.*finite Julian date"),
        (lambda d: d.update(epoch_jd=1e12), r"epoch_jd.*years 1000 to 3000"),
        (lambda d: d.update(planar="yes"), r"field 'planar' = 'yes'.*true or false"),
        (lambda d: d.update(schema_version=True), r"schema_version"),
        (lambda d: d.update(segments={"kind": "coast"}), r"field 'segments' = dict is invalid; a list"),
        (lambda d: d["segments"].__setitem__(0, [1, 2]), r"segments\[0\]' = list is invalid; an object"),
        (lambda d: d["segments"][0].pop("t_end_s"), r"segments\[0\]\.t_end_s' is missing"),
        (lambda d: d["nominal_states"].__setitem__(2, None), r"nominal_states\[2\]"),
        (lambda d: d.update(nominal_times_s=[]), r"nominal_times_s.*1 to 1000000"),
        (lambda d: d.update(metadata=[]), r"field 'metadata' = \[\] is invalid; an object"),
        (lambda d: d.update(problem=["a"]), r"field 'problem'.*a string"),
    ],
)
def test_loader_refuses_what_replay_export_or_flights_would_choke_on(earth_mars_plan, tmp_path, mutate, message):
    d = _plan_dict(earth_mars_plan)
    mutate(d)
    path = _bad(d, tmp_path)
    with pytest.raises(PlanError, match=message) as info:
        load_plan(path)
    assert str(info.value).startswith(str(path))  # the message names the file


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: _scale_control(d, 1.01, row=0), r"segments\[0\]\.controls\[:, \d+\].*sail normal of unit length"),
        (lambda d: _scale_control(d, 1.1, row=2), r"segments\[0\]\.controls\[2, 0\]' = 1\.1.*throttle in \[0, 1\]"),
        (lambda d: _scale_control(d, -0.1, row=2), r"segments\[0\]\.controls\[2, 0\]' = -0\.1.*throttle in \[0, 1\]"),
        (lambda d: d["sail"].update(p_coefficient=0.5), r"field 'sail'.*law 'flat'"),
        (
            lambda d: d.update(control_layout=["w_R", "w_T"]),
            r"control_layout.*\['n_R', 'n_T'\] or \['n_R', 'n_T', 'throttle'\]",
        ),
    ],
)
def test_sail_plan_controls_must_be_admissible(earth_mars_plan, tmp_path, mutate, message):
    d = _sail_dict(earth_mars_plan)
    load_plan(_bad(d, tmp_path, "good.json"))  # the unmutated sail plan loads
    mutate(d)
    with pytest.raises(PlanError, match=message):
        load_plan(_bad(d, tmp_path))


def test_control_tolerance_admits_rounding(earth_mars_plan, tmp_path):
    d = _sail_dict(earth_mars_plan, throttle=1.0 + 1e-9)
    _scale_control(d, 1.0 + 1e-8, row=0)
    assert load_plan(_bad(d, tmp_path)).control_layout == ("n_R", "n_T", "throttle")


def test_control_point_cap(earth_mars_plan, tmp_path, monkeypatch):
    import esail_opt.nav.plan as plan_module

    cap = len(earth_mars_plan.segments[0].control_tau) + 1  # the first segment fits, the second does not
    monkeypatch.setattr(plan_module, "MAX_CONTROL_POINTS", cap)
    with pytest.raises(PlanError, match=rf"segments\[2\]\.controls.*MAX_CONTROL_POINTS = {cap} in a plan"):
        load_plan(_bad(_plan_dict(earth_mars_plan), tmp_path))


def test_sail_defaults_are_written_out():
    plan = _coast_plan([1.5e11, 0, 0, 0, 3e4, 0], 10.0)
    assert plan.sail["radial_exponent"] == pytest.approx(7.0 / 6.0) and "max_cone_angle_rad" in plan.sail


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", r"not a JSON plan"),
        (b"\xff\xfe{}", r"not UTF-8"),
        (b"[" * 100000, r"not a JSON plan"),
        (b"[1, 2]", r"a plan is a JSON object, got list"),
        (b'{"schema_version": 1, "x": 1e400}', r"required field"),
    ],
)
def test_unreadable_plan_files_raise_plan_error(tmp_path, content, message):
    p = tmp_path / "plan.json"
    p.write_bytes(content)
    with pytest.raises(PlanError, match=message):
        load_plan(p)


def test_a_directory_is_not_a_plan(tmp_path):
    with pytest.raises(PlanError, match="is a directory"):
        load_plan(tmp_path)


def test_the_other_files_of_a_solve_are_named_for_what_they_are(tmp_path):
    # a user who passes solution.json, solution.npz or the --out folder to replay is told which file to pass
    folder = tmp_path / "out"
    solution = solve(Problem.from_file(PROBLEMS / "earth_mars.toml"))
    solution.save(folder)
    save_plan(plan_from_solution(solution), folder / "plan.json")
    with pytest.raises(PlanError, match=r"solution.json: a solution file .*not a navigation plan; pass the plan.json"):
        load_plan(folder / "solution.json")
    with pytest.raises(PlanError, match=r"solution.npz: a NumPy archive .*pass the plan.json"):
        load_plan(folder / "solution.npz")
    with pytest.raises(PlanError, match=r"is a directory, not a plan file; the plan of that solve is .*plan.json"):
        load_plan(folder)


def test_replay_stops_with_plan_error_when_cvodes_gives_up(earth_mars_plan, monkeypatch):
    import casadi as ca

    real = ca.integrator

    def few_steps(name, plugin, dae, t0, grid, opts):
        return real(name, plugin, dae, t0, grid, {**opts, "max_num_steps": 3})

    monkeypatch.setattr(ca, "integrator", few_steps)
    with pytest.raises(PlanError, match=r"cvodes replay failed in segments\[0\]"):
        replay(earth_mars_plan)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"integrator": "euler"}, r"integrator = 'euler'"),
        ({"until_s": float("nan")}, r"until_s"),
        ({"until_s": -1.0}, r"until_s"),
        ({"initial_state": [0.0] * 6}, r"initial_state.*0\.01 au"),
        ({"initial_state": [1.0, 2.0]}, r"initial_state"),
    ],
)
def test_replay_validates_its_arguments(earth_mars_plan, kwargs, message):
    with pytest.raises(PlanError, match=message):
        replay(earth_mars_plan, **kwargs)


def test_oem_header_names_are_sanitized(earth_mars_plan, tmp_path):
    plan = replace(earth_mars_plan, problem="mars\nCENTER_NAME = EARTH\x00\x1b" + "x" * 500)
    text = export_oem(plan, tmp_path / "p.oem", object_name="SAIL\r\nREF_FRAME = ICRF").read_text()
    lines = text.splitlines()
    assert not any(ln.startswith(("CENTER_NAME = EARTH", "REF_FRAME = ICRF")) for ln in lines)
    ids = [ln for ln in lines if ln.startswith("OBJECT_ID")]
    assert ids and all(len(ln.split(" = ", 1)[1]) <= 64 and ln.split(" = ", 1)[1].isascii() for ln in ids)
    assert read_oem(tmp_path / "p.oem", plan.epoch_jd)[0].size > 0


def test_exports_refuse_to_overwrite_their_source(earth_mars_plan, tmp_path):
    src = save_plan(earth_mars_plan, tmp_path / "plan.json")
    good = src.read_bytes()
    with pytest.raises(PlanError, match="is the plan file"):
        export_csv(earth_mars_plan, tmp_path / "." / "plan.json", source=src)
    with pytest.raises(PlanError, match="is the plan file"):
        export_oem(earth_mars_plan, src, source=src)
    assert src.read_bytes() == good


def test_concurrent_oem_exports_to_one_target_do_not_race(earth_mars_plan, tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    target = tmp_path / "plan.oem"
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(lambda _: export_oem(earth_mars_plan, target), range(8)))
    assert read_oem(target, earth_mars_plan.epoch_jd)[0].size > 0
    assert [p.name for p in tmp_path.iterdir()] == ["plan.oem"]


def test_failed_oem_export_leaves_no_temporary_file(earth_mars_plan, tmp_path, monkeypatch):
    from oem import OrbitEphemerisMessage

    target = export_oem(earth_mars_plan, tmp_path / "plan.oem")
    good = target.read_bytes()

    def crash(self, *args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(OrbitEphemerisMessage, "save_as", crash)
    with pytest.raises(OSError):
        export_oem(earth_mars_plan, target)
    assert target.read_bytes() == good and [p.name for p in tmp_path.iterdir()] == ["plan.oem"]


def test_save_figure_is_atomic_and_respects_the_umask(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from esail_opt.plots.style import save_figure

    old = os.umask(0o027)
    try:
        path = save_figure(plt.figure(), tmp_path / "fig.png")
    finally:
        os.umask(old)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (path.stat().st_mode & 0o777) == 0o640
    good = path.read_bytes()
    fig = plt.figure()
    fig.savefig = lambda *a, **k: (_ for _ in ()).throw(RuntimeError("renderer crashed"))
    with pytest.raises(RuntimeError):
        save_figure(fig, path)
    assert path.read_bytes() == good and [p.name for p in tmp_path.iterdir()] == ["fig.png"]
