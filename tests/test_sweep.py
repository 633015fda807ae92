"""Sweeps: grid axes, continuation along the grid, failed points as rows, checkpoints, Dask, launch windows."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from esail_opt.errors import DataError, ProblemError
from esail_opt.nav import parallel
from esail_opt.nav.verify import solve_verified
from esail_opt.ocp.problem import Problem
from esail_opt.sweep import parse_grid, sweep
from esail_opt.sweep.grid import GridAxis

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
AC = "sail.characteristic_acceleration_mm_s2"


@pytest.fixture(scope="module")
def earth_mars():
    return Problem.from_file(PROBLEMS / "earth_mars.toml")


def test_grid_axes_read_ranges_dates_and_lists():
    assert parse_grid(f"{AC}=0.3:2.0:18").values[:3] == (0.3, 0.4, 0.5)
    dates = parse_grid("departure.date=2030-01-01:2030-01-31:4").values
    assert dates == ("2030-01-01", "2030-01-11", "2030-01-21", "2030-01-31")
    assert parse_grid("sail.max_cone_angle_deg=10,20,35").values == (10, 20, 35)
    assert parse_grid("arrival.radius_au=[0.723, 1.524]").values == (0.723, 1.524)
    for bad, message in (
        ("nokey", "must read KEY="),
        (f"{AC}=1:2:x", "COUNT"),
        (f"{AC}=1:2:0", "out of range"),
        ("solver=1:2:3", "section.key"),
        (f"{AC}=a:b:3", "START and STOP must be finite numbers"),
        (f"{AC}=0.5,nan", "nan is not a finite number"),
        (f'{AC}=[0.5, "x"]', "mix text and numbers"),
    ):
        with pytest.raises(ProblemError, match=message):
            parse_grid(bad)


def test_an_acceleration_sweep_is_continued_verified_and_decreasing(earth_mars):
    result = sweep(earth_mars, [parse_grid(f"{AC}=0.5:1.0:4")], workers=1)
    rows = result.rows
    assert [r[AC] for r in rows] == [0.5, 0.666666666667, 0.833333333333, 1.0]  # grid order, 12 digits
    assert all(r["verified"] and r["replay_miss_position_km"] <= 100.0 for r in rows)
    tf = [r["tf_days"] for r in rows]
    assert all(a > b for a, b in zip(tf, tf[1:]))  # more acceleration, a shorter transfer
    assert tf[0] == pytest.approx(587.24, abs=0.05)  # Mengali et al. (2008): 587 days at 0.5 mm/s^2
    assert [r["start"] for r in rows] == ["warm", "warm", "warm", "cold"]  # continued from the largest a_c down
    cold = solve_verified(earth_mars.with_overrides([f"{AC}={rows[1][AC]!r}"]))
    assert rows[1]["tf_days"] == pytest.approx(cold.solution.tf_days, abs=0.01)  # the same optimum as a cold start


def test_values_that_do_not_fit_the_problem_are_refused_before_any_work(earth_mars):
    with pytest.raises(
        ProblemError,
        match=r"--grid sail\.max_cone_angle_deg: the value 95\.0 does not fit the problem: .*"
        r"sail\.max_cone_angle_deg = 95\.0 is out of range; allowed: \(0\.0, 89\.0\]",
    ):
        sweep(earth_mars, [GridAxis("sail.max_cone_angle_deg", (20.0, 95.0))], workers=1)


def test_failed_points_are_rows_with_their_whole_error(earth_mars):
    result = sweep(earth_mars.with_overrides(["solver.max_tf_days=450.0"]), [GridAxis(AC, (0.02, 5.0))], workers=1)
    bad, good = result.rows
    assert good["verified"] and bad["status"] == "error" and "IPOPT" in bad["error"] and bad["error"].endswith(")")
    assert len(result.to_csv().splitlines()) == 3


def test_a_checkpointed_sweep_resumes_and_refuses_other_inputs(earth_mars, tmp_path):
    axes = [GridAxis(AC, (0.8, 1.0))]
    first = sweep(earth_mars, axes, workers=1, checkpoint=tmp_path, chain_length=1)
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.glob("chunk_*.json")}
    assert len(stamps) == 2
    again = sweep(earth_mars, axes, workers=1, checkpoint=tmp_path, chain_length=1)
    assert [r["tf_days"] for r in again.rows] == [r["tf_days"] for r in first.rows]
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())  # nothing was solved again
    with pytest.raises(DataError, match="written for another"):
        sweep(earth_mars, [GridAxis(AC, (0.8, 1.2))], workers=1, checkpoint=tmp_path, chain_length=1)


def test_a_sweep_on_a_real_local_dask_cluster_gives_the_same_table(earth_mars):
    axes = [GridAxis(AC, (0.6, 0.8, 1.0, 1.2))]
    local = sweep(earth_mars, axes, workers=1, chain_length=2)
    dask = sweep(earth_mars, axes, workers=2, chain_length=2, scheduler="dask-local")
    assert [r["tf_days"] for r in dask.rows] == [r["tf_days"] for r in local.rows]
    assert [r["start"] for r in dask.rows] == [r["start"] for r in local.rows]


def test_cli_sweep_json_and_files(tmp_path):
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "esail_opt.cli",
            "sweep",
            "earth_mars",
            "--grid",
            f"{AC}=0.9,1.1",
            "--json",
            "--out",
            str(tmp_path),
            "--plans",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["summary"]["verified"] == 2 and len(data["rows"]) == 2
    assert (tmp_path / "sweep.csv").exists() and (tmp_path / "sweep.png").stat().st_size > 10_000
    assert sorted(p.name for p in (tmp_path / "plans").iterdir()) == ["plan_0000.json", "plan_0001.json"]


@pytest.mark.slow
def test_a_two_dimensional_map_of_acceleration_and_cone(earth_mars, tmp_path):
    from esail_opt.plots import sweep_figures

    result = sweep(earth_mars, [parse_grid(f"{AC}=0.5:1.5:6"), parse_grid("sail.max_cone_angle_deg=10:35:6")])
    tf = np.array([r["tf_days"] if r["verified"] else np.nan for r in result.rows]).reshape(6, 6)
    assert np.isfinite(tf).sum() >= 34, result.summary()
    # a wider cone lets the sail steer more thrust along the velocity: never slower at a given a_c
    assert np.all(np.diff(tf, axis=1)[np.isfinite(np.diff(tf, axis=1))] < 1.0)
    assert all(p.exists() for p in sweep_figures(result, tmp_path))


@pytest.mark.slow
def test_a_launch_window_scan_finds_the_free_window_optimum(tmp_path):
    from esail_opt.plots import sweep_figures

    problem = Problem.from_file(PROBLEMS / "earth_mars_3d.toml")
    scan = sweep(problem, [parse_grid("departure.date=2030-01-01:2032-03-01:27")])  # 26 months, 27 dates
    assert len(scan.rows) == 27 and all(r["status"] in ("verified", "unverified", "error") for r in scan.rows)
    verified = [r for r in scan.rows if r["verified"]]
    # a few dates far from the window (transfers of 900-1400 days with extra revolutions) may fail: they
    # are rows with their error; measured: 24 of 27 verified
    assert len(verified) >= 22, scan.summary()
    # each point is the best departure within its step of the scan (the steps cover the span)
    assert all(r["departure.date"] <= r["departure_date"] for r in verified)
    free = solve_verified(problem)  # departure free in its 365-day window from 2030-09-01
    in_window = [r for r in verified if "2030-09-01" <= r["departure_date"] <= "2031-09-01"]
    best = min(in_window, key=lambda r: r["tf_days"])
    print(
        f"\nscan best in the window: {best['departure_date']} t_f {best['tf_days']:.2f} d; free-window optimum: "
        f"t_f {free.solution.tf_days:.2f} d"
    )
    assert free.solution.tf_days <= best["tf_days"] + 1e-6  # the free date is at least as good as any scanned one
    assert best["tf_days"] - free.solution.tf_days < 1.0  # and the scan finds it within a day
    paths = sweep_figures(scan, tmp_path)
    assert [p.name for p in paths] == ["sweep.png", "launch_window.png"]


def test_the_progress_counts_points_not_chains(earth_mars, capsys, monkeypatch):
    # two chains of 2 and 1 points: the progress ends at 3 points; pytest's stderr is not a terminal, so it
    # comes as plain lines (every line, with the interval set to 0)
    monkeypatch.setattr(parallel, "PLAIN_PROGRESS_INTERVAL_S", 0.0)
    sweep(earth_mars, [parse_grid(f"{AC}=0.8:1.2:3")], workers=1, chain_length=2, progress=True)
    lines = capsys.readouterr().err.splitlines()
    assert [ln.split(" (")[0] for ln in lines if ln.startswith("esail-opt: sweep points")] == [
        "esail-opt: sweep points 2/3 point",
        "esail-opt: sweep points 3/3 point",
        "esail-opt: sweep points 3/3 point",  # the closing line
    ], lines


@pytest.mark.slow
def test_a_scan_point_whose_wait_is_not_re_solved_flies_the_later_points_plan():
    """Free to depart 2030-10-31..11-30, one descent reaches Mars on 2032-09-09 while departing 2031-01-31..03-02
    arrives 2032-08-31 (measured). When the re-solve that waits for the later departure cannot converge (one
    IPOPT iteration), the earlier point still waits: it flies the later point's verified plan."""
    from esail_opt.nav.io import plan_to_dict
    from esail_opt.sweep.monotone import SLACK_DAYS, repair_window
    from esail_opt.sweep.table import ROW_KEYS, Table, row_of

    base = Problem.from_file(PROBLEMS / "earth_mars_3d.toml")
    axis = parse_grid("departure.date=2030-10-31,2031-01-31")
    points = [base.with_overrides([f'departure.date="{d}"', "departure.window_days=30.0"]) for d in axis.values]
    outcomes = [solve_verified(p) for p in points]
    rows = [
        {**dict.fromkeys(ROW_KEYS), **row_of(o), "index": i, "start": "cold", "notes": None}
        for i, o in enumerate(outcomes)
    ]
    table = Table(
        rows,
        {str(i): plan_to_dict(o.plan) for i, o in enumerate(outcomes)},
        {i: o.solution for i, o in enumerate(outcomes)},
    )
    arrival = [o.solution.departure_jd + o.solution.tf_days for o in outcomes]
    assert arrival[0] > arrival[1] + 5.0  # the violation the repair is for
    later = dict(rows[1])

    def cannot_converge(i):
        return points[i].with_overrides(["solver.max_iter=1", 'solver.search="single"'])

    mended = repair_window(
        axis, table, cannot_converge, lambda problem, guess: solve_verified(problem, guess=guess, require=False)
    )
    first = table.rows[0]
    assert mended == 1 and first["verified"]
    assert first["start"] == "flies point 1's plan (causality)"
    assert (first["departure_date"], first["arrival_date"], first["tf_days"]) == (
        later["departure_date"],
        later["arrival_date"],
        later["tf_days"],
    )
    assert table.plans["0"] == table.plans["1"]
    assert table.solutions[0].departure_jd + table.solutions[0].tf_days <= arrival[1] + SLACK_DAYS
    assert (
        first["notes"][-1].startswith("causality: arrived 2032-09-")
        and "waits and flies its plan" in first["notes"][-1]
    )
