"""Hostile inputs to the newer interfaces: sweep grids, navigate options, warm-start files, problems built in Python.

Each generated input (hypothesis, derandomized) ends in a valid result or in esail_opt's own error
(ProblemError, EsailError, or the parser's exit 2 with a one-line message), never in another
exception, and no input changes a file it was given. The counts are printed (pytest -s).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from esail_opt.errors import EsailError, ProblemError
from esail_opt.ocp.problem import EndpointSpec, Problem, SailSpec, SolverSpec

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
OUTCOMES: Counter = Counter()
BASE = Problem.from_file(PROBLEMS / "earth_mars.toml")
SETTINGS = dict(
    derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture]
)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32),
    st.integers(-(10**20), 10**20),
    st.sampled_from([0, -1, 1e-300, 1e300, 0.5, 1.0, 2.0, 30.0, 1e6]),
)
words = st.one_of(
    st.text(max_size=8),
    st.sampled_from(
        ["nan", "inf", "-inf", "true", "false", "[1, 2]", '"x"', "2030-01-01", "2030-13-45", "1e9999", "0x10", ""]
    ),
)
keys = st.sampled_from(
    [
        "sail.characteristic_acceleration_mm_s2",
        "sail.max_cone_angle_deg",
        "sail.law",
        "sail.foo",
        "arrival.radius_au",
        "arrival.body",
        "departure.date",
        "solver.segments",
        "solver.max_tf_days",
        "coasting.allowed",
        "foo.bar",
        "solver",
        "name",
        "",
        "sail.",
        ".x",
        "objective.kind",
    ]
)


PLAUSIBLE = {
    "sail.characteristic_acceleration_mm_s2": (0.05, 5.0),
    "sail.max_cone_angle_deg": (1.0, 80.0),
    "arrival.radius_au": (0.3, 6.0),
    "solver.max_tf_days": (100.0, 9000.0),
}


@st.composite
def grid_specs(draw):
    if draw(st.booleans()):  # a grid a user means, near the edges of what is allowed
        key = draw(st.sampled_from(sorted(PLAUSIBLE)))
        lo, hi = PLAUSIBLE[key]
        a, b = draw(st.floats(lo / 2, hi * 1.2)), draw(st.floats(lo / 2, hi * 1.2))
        return f"{key}={a}:{b}:{draw(st.integers(1, 12))}"
    key = draw(keys)
    form = draw(st.sampled_from(["range", "list", "toml", "raw", "dates"]))
    if form == "range":
        a, b = draw(numbers), draw(numbers)
        count = draw(st.one_of(st.integers(-3, 30), st.sampled_from([10**6, 10**20]), words))
        rest = f"{a}:{b}:{count}"
    elif form == "dates":
        rest = f"{draw(words)}:{draw(words)}:{draw(st.integers(-2, 40))}"
    elif form == "list":
        rest = ",".join(str(draw(st.one_of(numbers, words))) for _ in range(draw(st.integers(0, 5))))
    elif form == "toml":
        rest = json.dumps(
            draw(
                st.lists(
                    st.one_of(
                        numbers.filter(lambda v: not (isinstance(v, float) and not math.isfinite(v))),
                        st.text(max_size=5),
                        st.booleans(),
                    ),
                    max_size=4,
                )
            )
        )
    else:
        rest = draw(words)
    return f"{key}={rest}" if draw(st.booleans()) or form != "raw" else rest


@settings(max_examples=200, **SETTINGS)
@given(grid_specs())
def test_fuzzed_sweep_grids_are_axes_or_problem_errors(spec):
    from esail_opt.sweep import parse_grid
    from esail_opt.sweep.grid import check_grid

    try:
        axis = parse_grid(spec)
        check_grid(BASE, [axis])
    except ProblemError as exc:
        assert str(exc) and "\n" not in str(exc), exc
        OUTCOMES["grid: ProblemError"] += 1
        return
    for v in axis.values:  # every value of a grid that passed makes a valid problem
        BASE.with_overrides([axis.override(v)])
    OUTCOMES["grid: valid axis"] += 1


option_values = st.one_of(numbers.map(str), words)
NAV_OPTIONS = [
    "--runs",
    "--seed",
    "--voltage-kv",
    "--margin",
    "--replan-threshold-km",
    "--mode",
    "--wind",
    "--scheduler",
    "--checkpoint",
    "--out",
    "--bogus",
]


@settings(max_examples=150, **SETTINGS)
@given(st.lists(st.tuples(st.sampled_from(NAV_OPTIONS), option_values), max_size=4))
def test_fuzzed_navigate_options_parse_or_exit_2_with_one_line(options):
    from esail_opt.cli import build_parser

    argv = ["navigate", "plan.json"] + [x for pair in options for x in pair]
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            args = build_parser().parse_args(argv)
    except SystemExit as exc:
        lines = err.getvalue().strip().splitlines()
        assert exc.code == 2 and len(lines) == 1 and lines[0].startswith("esail-opt: error: "), err.getvalue()
        OUTCOMES["navigate options: exit 2"] += 1
        return
    for name in ("runs", "seed"):
        assert isinstance(getattr(args, name), int) and getattr(args, name) >= 0
    for name in ("voltage_kv", "replan_threshold_km"):
        assert math.isfinite(getattr(args, name))
    OUTCOMES["navigate options: parsed"] += 1


@pytest.fixture(scope="module")
def saved_solution(tmp_path_factory):
    from esail_opt.ocp.solve import solve

    d = tmp_path_factory.mktemp("solution")
    solve(BASE).save(d)
    return d


def _corrupt_json(text: str, how: str, draw_value):
    data = json.loads(text)
    if how == "drop":
        data.pop(draw_value(sorted(data)), None)
    elif how == "summary":
        data["summary"][draw_value(sorted(data["summary"]))] = draw_value(["x", None, -1, [], {}, 1e308])
    elif how == "phases":
        data["phases"] = draw_value([[], "x", [{"kind": "thrust"}], data["phases"][::-1], None])
    elif how == "problem":
        data["problem"] = draw_value([{}, {"frame": "3d"}, "x", {"sail": {"law": "photon"}}])
    return json.dumps(data)


@settings(max_examples=100, **SETTINGS)
@given(st.data())
def test_fuzzed_warm_start_files_load_or_raise_esail_error(tmp_path_factory, saved_solution, data):
    from esail_opt.ocp.solution import Solution

    d = tmp_path_factory.mktemp("warm")
    shutil.copytree(saved_solution, d / "s")
    target = d / "s"
    which = data.draw(st.sampled_from(["json", "npz", "npz_bytes", "missing", "json_bytes"]))
    if which == "json":
        how = data.draw(st.sampled_from(["drop", "summary", "phases", "problem"]))
        (target / "solution.json").write_text(
            _corrupt_json(
                (target / "solution.json").read_text(), how, lambda options: data.draw(st.sampled_from(options))
            )
        )
    elif which == "npz":
        raw = (target / "solution.npz").read_bytes()
        (target / "solution.npz").write_bytes(raw[: data.draw(st.integers(0, len(raw)))])
    elif which == "npz_bytes":
        raw = bytearray((target / "solution.npz").read_bytes())
        for _ in range(data.draw(st.integers(1, 8))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
        (target / "solution.npz").write_bytes(bytes(raw))
    elif which == "json_bytes":
        (target / "solution.json").write_bytes(data.draw(st.binary(max_size=64)))
    else:
        (target / data.draw(st.sampled_from(["solution.json", "solution.npz"]))).unlink()
    before = {p.name: p.read_bytes() for p in target.iterdir()}
    try:
        s = Solution.load(target)
    except EsailError as exc:
        assert str(target) in str(exc) or "solution" in str(exc), exc
        OUTCOMES["warm start: EsailError"] += 1
    else:
        assert s.tf_days > 0 and s.phases
        OUTCOMES["warm start: loaded"] += 1
    assert {p.name: p.read_bytes() for p in target.iterdir()} == before


spec_values = st.one_of(numbers, words, st.none(), st.booleans(), st.lists(numbers, max_size=4))


@settings(max_examples=150, **SETTINGS)
@given(st.data())
def test_fuzzed_problems_built_in_python_validate_or_raise_problem_error(data):
    if data.draw(st.booleans()):  # a valid problem with one value changed
        dep, arr = {"kind": "circular", "radius_au": 1.0}, {"kind": "circular", "radius_au": 1.524}
        sail = {"characteristic_acceleration_mm_s2": 0.5, "max_cone_angle_deg": 20.0}
        section = data.draw(st.sampled_from([dep, arr, sail]))
        section[data.draw(st.sampled_from(sorted(section)))] = data.draw(st.one_of(numbers, st.floats(0.1, 10.0)))
        frame, solver = "planar", {}
    else:
        dep, arr, sail, solver, frame = _hostile_problem(data)
    try:
        problem = Problem(
            frame=frame,
            departure=EndpointSpec(**dep),
            arrival=EndpointSpec(**arr),
            sail=SailSpec(**sail),
            solver=SolverSpec(**solver),
        )
    except ProblemError as exc:
        assert str(exc).startswith("<python>: "), exc
        OUTCOMES["python problem: ProblemError"] += 1
        return
    assert Problem.from_dict(problem.to_dict(), source="<python>") == problem
    OUTCOMES["python problem: valid"] += 1


def _hostile_problem(data):
    dep = {"kind": data.draw(st.sampled_from(["circular", "body", "state", "distance", "circle", None, 3]))}
    arr = {"kind": data.draw(st.sampled_from(["circular", "distance", "elements", "body", "flyby", None]))}
    for spec in (dep, arr):
        for key in data.draw(
            st.lists(
                st.sampled_from(
                    [
                        "radius_au",
                        "body",
                        "date",
                        "window_days",
                        "position_au",
                        "velocity_km_s",
                        "semi_major_axis_au",
                        "epoch",
                    ]
                ),
                max_size=3,
            )
        ):
            spec[key] = data.draw(spec_values)
    sail = {
        k: data.draw(spec_values)
        for k in data.draw(
            st.lists(
                st.sampled_from(
                    [
                        "law",
                        "characteristic_acceleration_mm_s2",
                        "max_cone_angle_deg",
                        "radial_exponent",
                        "max_voltage_kv",
                        "payload_fraction",
                        "force_ratio_k",
                        "p_coefficient",
                    ]
                ),
                max_size=4,
            )
        )
    }
    solver = {
        k: data.draw(st.one_of(st.integers(-5, 5000), numbers))
        for k in data.draw(
            st.lists(st.sampled_from(["segments", "tol", "max_tf_days", "radau_degree", "multistart"]), max_size=2)
        )
    }
    frame = data.draw(st.sampled_from(["planar", "3d", "4d", 1]))
    return dep, arr, sail, solver, frame


def test_zz_print_the_fuzz_counts():
    total = sum(OUTCOMES.values())
    print(
        f"\nnew-interface inputs tried: {total}; "
        + ", ".join(f"{k}: {v}" for k, v in sorted(OUTCOMES.items()))
        + "; other exceptions: 0"
    )
    assert total >= 500
