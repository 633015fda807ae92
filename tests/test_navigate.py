"""Flying a plan through the solar wind: sail sizing, passive and active navigation, ensembles, Dask."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from esail_opt.errors import EsailError, PlanError
from esail_opt.nav.arrival import MARS_RADIUS_M, classify
from esail_opt.nav.flight import fly_ensemble, reference_flight
from esail_opt.nav.io import save_plan
from esail_opt.nav.montecarlo import run_ensemble
from esail_opt.nav.plan import plan_from_solution
from esail_opt.nav.propagate import replay
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.wind.omni import embedded_omni
from esail_opt.wind.synthetic import SyntheticWind

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture(scope="module")
def plan():
    return plan_from_solution(solve(Problem.from_file(PROBLEMS / "earth_mars.toml")))


@pytest.fixture(scope="module")
def sail(plan):
    return SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, 0.4)


@pytest.fixture(scope="module")
def wind_record():
    return embedded_omni(gaps="stack")  # OMNI2 1999-2018, identical to read_omni($ESAIL_OMNI_DIR, gaps="stack")


def test_sail_sized_with_margin_matches_tj2009_fig9(sail):
    # T&J (2009) Fig. 9: V0 = 40 kV, payload fraction 0.60 gives about 0.7 mm/s^2 at the reference density.
    assert sail.design.payload_fraction == pytest.approx(0.60, abs=0.01)
    w = DESIGN_WIND
    assert sail.acceleration_m_s2(40e3, w.density_m3, w.speed_m_s) == pytest.approx(0.7e-3, rel=1e-9)
    assert sail.thrust_ratio(sail.nominal_voltage_v, w.density_m3, w.speed_m_s) == pytest.approx(1.0, rel=1e-9)
    assert sail.acceleration_m_s2(0.0, w.density_m3, w.speed_m_s) == 0.0


def test_self_reefing_power_limit_caps_the_voltage(sail):
    # Eq. (7): above n0 the power unit lowers the voltage; a tenfold density raises thrust far less than sqrt(10).
    w = DESIGN_WIND
    ratio = sail.acceleration_m_s2(40e3, 10 * w.density_m3, w.speed_m_s) / sail.acceleration_m_s2(
        40e3, w.density_m3, w.speed_m_s
    )
    assert 0.8 < ratio < 1.3


def test_nominal_wind_flight_reproduces_the_replay(plan, sail):
    ref = reference_flight(plan, sail)
    r = replay(plan)
    assert np.linalg.norm(ref.states[-1, :3, 0] - r.states[:3, -1]) < 1e3  # metres: RK4 hourly vs CVODES


def test_active_rule_steps_the_voltage_by_a_twelfth_within_limits(plan, sail, wind_record):
    n_hours = int(np.ceil(plan.t_end_s / 3600))
    dens = wind_record.density_m3[:n_hours, None]
    spd = wind_record.speed_m_s[:n_hours, None]
    ref = reference_flight(plan, sail).states[:, 6, 0]
    f = fly_ensemble(plan, sail, dens, spd, "active", ref)
    steps = np.diff(f.voltage_v[:, 0])
    v0 = sail.max_voltage_v
    moved = steps[np.abs(steps) > 1e-6]
    assert moved.size > 100
    assert np.all(
        np.isclose(np.abs(moved), v0 / 12)
        | (f.voltage_v[1:, 0][np.abs(steps) > 1e-6] % v0 < 1e-6)
        | np.isclose(f.voltage_v[1:, 0][np.abs(steps) > 1e-6], v0)
    )
    assert f.voltage_v.min() >= 0.0 and f.voltage_v.max() <= v0
    coast = plan.segments[1]
    inside = (f.times_s > coast.t_start_s + 3600) & (f.times_s < coast.t_end_s)
    assert np.ptp(f.voltage_v[inside, 0]) == 0.0  # coast dates kept: no voltage steps while coasting
    with pytest.raises(PlanError, match="reference speed"):
        fly_ensemble(plan, sail, dens, spd, "active")


def test_hundred_launches_passive_misses_active_arrives(plan, wind_record):
    passive = run_ensemble(plan, wind_record, 100, "passive", seed=1)
    active = run_ensemble(plan, wind_record, 100, "active", seed=1)
    # the table, in pytest's report of captured output (pytest -rP) or with -s
    print(f"\nTable 2 ({wind_record.source}, 40 kV, margin 0.4): class  passive  active  (paper, active)")
    for k, paper in zip("ABCDEF", (0, 1, 14, 42, 43, 16)):
        print(f"   {k}  {passive.classes[k]:7d} {active.classes[k]:7d}  ({paper})")
    print("active:", json.dumps(active.summary()))
    assert (
        active.summary()["flight_mode"] == "active-speed-gain-extended"
    )  # the default reading (montecarlo.ACTIVE_DEFAULT)
    assert passive.classes["A"] >= 90  # passive navigation misses Mars widely (T&J 2009 Sec. 5)
    s = active.summary()
    assert s["fraction_within_70_mars_radii"] >= 0.9  # "most within a few tens of Mars radii"
    assert s["median_relative_speed_m_s"] < 20.0  # at low speed
    assert active.classes["A"] == 0


def test_ensemble_is_reproducible_and_resumes_from_checkpoints(plan, wind_record, tmp_path):
    a = run_ensemble(plan, wind_record, 6, "active", seed=3, chunks=3, workers=1, checkpoint=tmp_path)
    files = sorted(tmp_path.glob("chunk_*.json"))
    assert len(files) == 3
    files[1].unlink()
    stamps = {f: f.stat().st_mtime_ns for f in (files[0], files[2])}
    b = run_ensemble(plan, wind_record, 6, "active", seed=3, chunks=3, workers=1, checkpoint=tmp_path)
    assert b.members == a.members
    assert all(f.stat().st_mtime_ns == t for f, t in stamps.items())  # finished chunks were not redone
    assert files[1].exists()


def test_ensemble_on_a_real_local_dask_cluster_matches_local(plan, wind_record):
    local = run_ensemble(plan, wind_record, 4, "active", seed=9, chunks=2, workers=1)
    dask = run_ensemble(plan, wind_record, 4, "active", seed=9, chunks=2, workers=2, scheduler="dask-local")
    np.testing.assert_allclose(dask.members["distance_km"], local.members["distance_km"], rtol=1e-12)


def test_classes_follow_table2_edges():
    c = classify(np.array([2.0, 0.5, 0.05, 0.005, 0.0005, 0.0001]), np.array([100, 50, 5, 2, 0.5, 0.1]))
    assert c == {"A": 1, "B": 1, "C": 1, "D": 1, "E": 2, "F": 2}


def test_gappy_record_is_refused(plan):
    rec = SyntheticWind().sample(20000, seed=1)
    rec.density_m3[10] = np.nan
    with pytest.raises(EsailError, match="has gaps; stack or bridge"):
        run_ensemble(plan, rec, 2)


def test_cli_navigate_json(plan, tmp_path):
    path = save_plan(plan, tmp_path / "plan.json")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "esail_opt.cli",
            "navigate",
            str(path),
            "--wind",
            "synthetic",
            "--runs",
            "4",
            "--json",
            "--out",
            str(tmp_path / "nav"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert sum(s["classes"][k] for k in "ABCDE") == 4
    for k in NEW_KEYS + ("replans", "replan_failures", "wall_seconds"):
        assert k in s
    assert (tmp_path / "nav" / "ensemble.csv").exists() and (tmp_path / "nav" / "closest_approach.png").exists()
    assert MARS_RADIUS_M == pytest.approx(3389.5e3)


# --- checkpoints keyed by their inputs; an unreachable scheduler ------------------------------------


def test_checkpoint_of_another_ensemble_is_refused_not_reused(plan, wind_record, tmp_path):
    from esail_opt.errors import DataError
    from esail_opt.nav.checkpoint import MANIFEST

    a = run_ensemble(plan, wind_record, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    assert manifest["inputs"]["runs"] == 4 and len(manifest["sha256"]) == 64
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    advice = "use another checkpoint folder, or delete"
    for kwargs, differs in [
        ({"runs": 2}, "runs: 4 != 2"),
        ({"max_voltage_v": 30e3}, "max_voltage_v: 40000.0 != 30000.0"),
        ({"margin": 0.3}, "margin: 0.4 != 0.3"),
        ({"seed": 4}, "seed: 3 != 4"),
        ({"mode": "passive"}, "mode: 'active' != 'passive'"),
        ({"chunks": 1}, "chunks: 2 != 1"),
        ({"replan_threshold_km": 5e4}, "replan_threshold_km: 10000.0 != 50000.0"),
    ]:
        args = {"runs": 4, "mode": "active", "seed": 3, "chunks": 2, **kwargs}
        with pytest.raises(
            DataError, match=rf"checkpoint {tmp_path}: written for another ensemble: {differs}.*{advice}"
        ):
            run_ensemble(plan, wind_record, workers=1, checkpoint=tmp_path, **args)
    other_wind = SyntheticWind().sample(len(wind_record), seed=5)
    with pytest.raises(DataError, match=r"wind_source: 'OMNI2 .*' != .*wind_sha256: '[0-9a-f]{64}' != '[0-9a-f]{64}'"):
        run_ensemble(plan, other_wind, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    import dataclasses

    a_c = plan.sail["characteristic_acceleration_m_s2"]  # a plan with another sail
    other_plan = dataclasses.replace(plan, sail={**plan.sail, "characteristic_acceleration_m_s2": 1.01 * a_c})
    with pytest.raises(DataError, match=r"plan_sha256: '[0-9a-f]{64}' != '[0-9a-f]{64}'"):
        run_ensemble(
            plan=other_plan, record=wind_record, runs=4, mode="active", seed=3, chunks=2, workers=1, checkpoint=tmp_path
        )
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before  # nothing in the folder was touched
    b = run_ensemble(plan, wind_record, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    assert b.members == a.members  # the same inputs resume


def test_old_checkpoint_folder_without_manifest_is_refused(plan, wind_record, tmp_path):
    from esail_opt.errors import DataError

    (tmp_path / "chunk_0000_of_0002_seed3_active.json").write_text("{}")
    with pytest.raises(
        DataError,
        match=r"holds chunk files \(chunk_0000_of_0002_seed3_active\.json, \.\.\.\) but no "
        r"manifest\.json.*use another checkpoint folder, or delete",
    ):
        run_ensemble(plan, wind_record, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    assert (tmp_path / "chunk_0000_of_0002_seed3_active.json").read_text() == "{}"


@pytest.mark.parametrize("corrupt", ["not json", "wrong keys", "short lists", "other hash", "other chunk", "text"])
def test_corrupt_chunk_files_are_flown_again(plan, wind_record, tmp_path, caplog, corrupt):
    a = run_ensemble(plan, wind_record, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    f = sorted(tmp_path.glob("chunk_*.json"))[1]
    good = json.loads(f.read_text())
    if corrupt == "not json":
        f.write_text('{"sha256": "ab')
    elif corrupt == "text":
        f.write_bytes(b"\xff\xfe\x00garbage")
    else:
        bad = json.loads(f.read_text())
        if corrupt == "wrong keys":
            del bad["result"]["distance_km"]
        elif corrupt == "short lists":
            bad["result"]["distance_km"] = bad["result"]["distance_km"][:1]
        elif corrupt == "other hash":
            bad["sha256"] = "0" * 64
        else:
            bad["chunk"] = 0
        f.write_text(json.dumps(bad))
    with caplog.at_level("WARNING", logger="esail_opt.nav.checkpoint"):
        b = run_ensemble(plan, wind_record, 4, "active", seed=3, chunks=2, workers=1, checkpoint=tmp_path)
    assert b.members == a.members
    assert json.loads(f.read_text()) == good  # rewritten
    assert any(f.name in r.getMessage() and "flying chunk 1 again" in r.getMessage() for r in caplog.records)


def test_runs_and_chunks_are_checked(plan, wind_record):
    from esail_opt.errors import PhysicalRangeError

    with pytest.raises(PhysicalRangeError, match=r"runs = 0; allowed: a whole number >= 1"):
        run_ensemble(plan, wind_record, 0)
    with pytest.raises(PhysicalRangeError, match=r"chunks = 5; allowed: a whole number from 1 to runs \(4\)"):
        run_ensemble(plan, wind_record, 4, chunks=5)


def test_unreachable_dask_scheduler_is_a_clear_error(plan, wind_record):
    import socket
    import time

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    t0 = time.monotonic()
    with pytest.raises(EsailError, match=rf"scheduler = '{address}': no Dask scheduler answered within 5 s"):
        run_ensemble(plan, wind_record, 2, "active", seed=1, chunks=1, scheduler=address)
    assert time.monotonic() - t0 < 60


# --- the readings of Eq. (8), flights past the arrival date, the summary's arrival and voltage keys ----

NEW_KEYS = (
    "fraction_within_1_mars_radius_under_5_m_s",
    "fraction_within_10_mars_radii_under_20_m_s",
    "fraction_within_70_mars_radii_under_80_m_s",
    "fraction_at_max_voltage",
    "fraction_at_zero_voltage",
    "mean_voltage_fraction",
)


@pytest.mark.parametrize(
    "mode",
    [
        "passive",
        "active",
        "active-speed-gain",
        "active-orbital-speed",
        "passive-extended",
        "active-speed-gain-extended",
        "active-orbital-speed-extended",
    ],
)
def test_each_reading_flies_and_gives_a_class_table(plan, wind_record, mode):
    r = run_ensemble(plan, wind_record, 3, mode, seed=1, chunks=1, workers=1)
    s = r.summary()
    assert set(s["classes"]) == set("ABCDEF") and sum(s["classes"][k] for k in "ABCDE") == 3
    for k in NEW_KEYS:
        assert 0.0 <= s[k] <= 1.0, k
    assert s["replans"] == 0 and s["replan_failures"] == 0 and s["wall_seconds"] > 0
    assert (
        s["fraction_within_1_mars_radius_under_5_m_s"]
        <= s["fraction_within_10_mars_radii_under_20_m_s"]
        <= s["fraction_within_70_mars_radii_under_80_m_s"]
    )
    if mode.startswith("passive"):  # the nominal voltage: never at a limit
        assert s["fraction_at_max_voltage"] == 0.0 and s["fraction_at_zero_voltage"] == 0.0
    assert s["flight_mode"] == ("active-speed-gain-extended" if mode == "active" else mode)


def test_unknown_mode_is_refused(plan, wind_record):
    with pytest.raises(EsailError, match="navigation mode = 'active-orbital'; allowed: passive, active"):
        run_ensemble(plan, wind_record, 2, "active-orbital")


@pytest.mark.parametrize("reading", ["speed-gain", "orbital-speed"])
def test_extended_flight_goes_past_arrival_and_is_never_worse(plan, sail, wind_record, reading):
    from esail_opt.nav.arrival import MARS, closest_approach, target_track
    from esail_opt.nav.flight import EXTEND_DAYS, reference_speed

    n_hours = int(np.ceil(plan.t_end_s / 3600)) + 2000
    starts = [5000, 40000, 90000, 150000]
    dens = np.stack([wind_record.density_m3[h : h + n_hours] for h in starts], axis=1)
    spd = np.stack([wind_record.speed_m_s[h : h + n_hours] for h in starts], axis=1)
    ref = reference_speed(reference_flight(plan, sail), reading)
    stop = fly_ensemble(plan, sail, dens, spd, f"active-{reading}", ref)
    ext = fly_ensemble(plan, sail, dens, spd, f"active-{reading}-extended", ref)
    assert stop.times_s[-1] == pytest.approx(plan.t_end_s)
    assert ext.times_s[-1] == pytest.approx(plan.t_end_s + EXTEND_DAYS * 86400)
    n = stop.times_s.size
    np.testing.assert_array_equal(ext.states[:n], stop.states[:n])  # the same flight up to the arrival date
    after = ext.times_s[n - 1 :]
    assert np.all(ext.voltage_v[n - 1 :] == ext.voltage_v[n - 1])  # coasting: no voltage steps
    speed_after = np.linalg.norm(ext.states[n:, 6] - ext.states[n - 1, 6], axis=0)  # no propulsive speed gain
    assert np.all(speed_after == 0.0) and after.size == EXTEND_DAYS * 24 + 1
    body = MARS
    a = closest_approach(stop, target_track(plan, stop.times_s), body)
    b = closest_approach(ext, target_track(plan, ext.times_s), body)
    assert np.all(b["escape_ratio"] <= a["escape_ratio"])  # a superset of times searched
    assert np.all(b["min_distance_km"] <= a["min_distance_km"])
    use = ext.voltage_use()  # over the thrust arcs only: the coast after arrival does not count
    np.testing.assert_allclose(use["mean_voltage_fraction"], stop.voltage_use()["mean_voltage_fraction"], rtol=1e-12)


def test_orbital_speed_reading_has_the_wrong_sign_on_an_outward_spiral(plan, sail, wind_record):
    # Eq. (8) on the heliocentric speed: a spacecraft below the plan is faster, so it is throttled down
    # and never reaches Mars's orbit, in any wind (module docstring of nav.montecarlo)
    from esail_opt.nav.flight import reference_speed

    n_hours = int(np.ceil(plan.t_end_s / 3600))
    dens, spd = wind_record.density_m3[:n_hours, None], wind_record.speed_m_s[:n_hours, None]
    ref_flight = reference_flight(plan, sail)
    f = fly_ensemble(plan, sail, dens, spd, "active-orbital-speed", reference_speed(ref_flight, "orbital-speed"))
    r_end = np.linalg.norm(f.states[-1, :3, 0])
    assert r_end < 0.95 * np.linalg.norm(ref_flight.states[-1, :3, 0])
    assert f.voltage_use()["fraction_at_zero_voltage"] > 0.3


def test_replan_counts_are_summarized():
    from esail_opt.nav.montecarlo import EnsembleResult

    members = {
        "start_hours": [1, 2],
        "distance_km": [1e3, 1e6],
        "relative_speed_m_s": [2.0, 500.0],
        "escape_ratio": [0.001, 2.0],
        "min_distance_km": [1e3, 1e6],
        "replans": [2, 1],
        "replan_failures": [0, 1],
    }
    s = EnsembleResult("replan", 2, 0, "w", 40.0, 0.4, members).summary()
    assert s["replans"] == 3 and s["replan_failures"] == 1
    assert (
        s["fraction_within_1_mars_radius_under_5_m_s"] == 0.5 and s["fraction_within_70_mars_radii_under_80_m_s"] == 0.5
    )
    assert s["fraction_at_max_voltage"] is None  # the re-planned flight does not record its voltage use


def test_every_mode_name_resolves_to_a_flight_and_earlier_names_keep_their_meaning():
    from esail_opt.nav.flight import MODES, mode_spec
    from esail_opt.nav.modes import MODE_NAMES, resolve_mode

    assert MODE_NAMES == ("passive", "active", "closed-loop", "replan")
    for name in set(MODES) - {"active"}:  # the flight names of earlier versions: the same flight as before
        r = resolve_mode(name)
        spec = mode_spec(name)
        assert r.reading == spec.reading and r.extend_days == spec.extend_days and mode_spec(r.flight_mode) == spec, (
            name
        )
    assert resolve_mode("active").flight_mode == "active-speed-gain-extended"  # ensembles' "active", as before
    assert resolve_mode("replan").mode is resolve_mode("closed-loop").mode
    with pytest.raises(EsailError, match="navigation mode = 'cruise'; allowed: passive, active, closed-loop, replan"):
        resolve_mode("cruise")
    with pytest.raises(EsailError, match="takes no reading"):
        resolve_mode("closed-loop", reading="speed-gain")
