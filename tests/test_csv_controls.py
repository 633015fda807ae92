"""The CSV export carries the control history beside the states: throttle, cone and clock angles."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from esail_opt.nav.io import CSV_COLUMNS, export_csv, read_csv
from esail_opt.nav.plan import plan_from_solution
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def _rows(name: str, tmp_path: Path):
    problem = Problem.from_file(PROBLEMS / f"{name}.toml")
    plan = plan_from_solution(solve(problem))
    path = export_csv(plan, tmp_path / f"{name}.csv")
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    t, _ = read_csv(path)  # the reader still takes the file
    assert t.size == len(rows)
    return problem, rows


def _column(rows, key, kind):
    return np.array([float(r[key]) if r[key] else math.nan for r in rows if r["segment"].endswith(kind)])


@pytest.mark.parametrize("name, clock_deg", [("earth_mars", 0.0), ("earth_venus", 180.0)])
def test_cone_law_rows_carry_the_throttle_cone_and_clock(name, clock_deg, tmp_path):
    problem, rows = _rows(name, tmp_path)
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    bound = problem.sail.max_cone_angle_deg
    throttle, cone, clock = (_column(rows, k, "thrust") for k in ("throttle", "cone_angle_deg", "clock_angle_deg"))
    assert np.all((throttle >= 0.0) & (throttle <= 1.0)) and np.median(throttle) > 0.99
    assert np.all(cone <= bound + 0.5) and np.median(cone) == pytest.approx(bound, abs=0.5)  # on the cone bound
    assert np.median(np.abs(clock)) == pytest.approx(clock_deg, abs=1.0)  # prograde outward, braking inward
    coast = [r for r in rows if r["segment"].endswith("coast")]
    assert coast and all(r["throttle"] == "0.0" and r["cone_angle_deg"] == "" for r in coast)


def test_a_flat_sail_plan_exports_finite_pitch_and_throttle(tmp_path):
    problem, rows = _rows("earth_mars_flat", tmp_path)
    throttle, cone = _column(rows, "throttle", "thrust"), _column(rows, "cone_angle_deg", "thrust")
    assert np.isfinite(throttle).all() and np.all((throttle >= 0.0) & (throttle <= 1.0))
    on = throttle > 0.0
    assert on.any() and np.isfinite(cone[on]).all() and np.all(cone[on] <= problem.sail.max_cone_angle_deg + 0.5)


def test_a_3d_plan_points_out_of_the_plane_through_its_clock_angle(tmp_path):
    _, rows = _rows("earth_mars_3d", tmp_path)
    clock = _column(rows, "clock_angle_deg", "thrust")
    assert np.isfinite(clock).all() and 0.0 < np.max(np.abs(clock)) < 90.0  # mostly prograde, some N component
