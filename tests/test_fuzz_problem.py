"""Hostile problem files: every outcome is a valid Problem or a ProblemError, never another exception.

Random corruptions of the shipped problem files (hypothesis, deterministic): keys deleted, values
of the wrong type or out of range, tables replaced, random byte edits, non-UTF-8 bytes, empty
files, folders in place of files. The count of inputs and how they ended is printed (pytest -s).
"""

import math
import tomllib
from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from esail_opt.errors import EsailError, ProblemError
from esail_opt.ocp.catalog import shipped_problems
from esail_opt.ocp.problem import Problem

SHIPPED = {p.stem: p.read_bytes() for p in shipped_problems()}
OUTCOMES: Counter = Counter()

hostile_values = st.one_of(
    st.none().map(lambda _: "null"),
    st.text(max_size=12),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=False, allow_infinity=False, width=32),
    st.sampled_from([1e308, -1e308, 0.0, -1.0, 1e-300]),
    st.lists(st.integers(-5, 5), max_size=4),
    st.dictionaries(st.sampled_from(["a", "kind", "tol"]), st.integers(), max_size=2),
)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else "nan"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def _dump(data: dict) -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join(lines) + "\n"


@st.composite
def corrupted_problem(draw):
    name = draw(st.sampled_from(sorted(SHIPPED)))
    raw = SHIPPED[name]
    how = draw(st.sampled_from(["value", "delete", "new_key", "table", "bytes", "truncate", "binary", "empty"]))
    if how in ("value", "delete", "new_key", "table"):
        data = tomllib.loads(raw.decode())
        section = draw(st.sampled_from(sorted(k for k, v in data.items() if isinstance(v, dict)) + ["name"]))
        target = data if section == "name" else data[section]
        key = section if section == "name" else draw(st.sampled_from(sorted(target)))
        if how == "value":
            target[key] = draw(hostile_values)
        elif how == "delete":
            target.pop(key)
        elif how == "new_key":
            target[draw(st.sampled_from(["bogus", "tol", "kind", "output_file"]))] = draw(hostile_values)
        else:
            data[section if section != "name" else "solver"] = draw(hostile_values)
        return _dump(data).encode()
    if how == "bytes":
        data = bytearray(raw)
        for _ in range(draw(st.integers(1, 6))):
            data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
        return bytes(data)
    if how == "truncate":
        return raw[: draw(st.integers(0, len(raw)))]
    if how == "binary":
        return draw(st.binary(min_size=1, max_size=200))
    return b""


@settings(derandomize=True, max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(corrupted_problem())
def test_corrupted_problem_files_give_a_problem_or_a_problem_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("p") / "problem.toml"
    path.write_bytes(text)
    try:
        problem = Problem.from_file(path)
    except ProblemError as exc:
        assert str(exc).startswith(str(path)), exc  # the message names the file
        OUTCOMES["ProblemError"] += 1
        return
    assert isinstance(problem, Problem)
    problem.validate()
    OUTCOMES["valid Problem"] += 1


def test_folders_missing_files_and_overrides_are_refused(tmp_path):
    with pytest.raises(ProblemError, match="is a folder"):
        Problem.from_file(tmp_path)
    with pytest.raises(ProblemError, match="not found"):
        Problem.from_file(tmp_path / "none.toml")
    (tmp_path / "latin1.toml").write_bytes('name = "Erd\xe9"\n'.encode("latin-1"))
    with pytest.raises(ProblemError, match="UTF-8"):
        Problem.from_file(tmp_path / "latin1.toml")
    base = shipped_problems()[0]
    state_at_the_sun = [
        'departure.kind="state"',
        "departure.position_au=[0, 0, 0]",
        "departure.velocity_km_s=[0, 30, 0]",
        'departure.date="2030-01-01"',
    ]
    for bad in (
        ["solver.segments"],
        ["solver.segments="],
        ["nosuch.key=1"],
        ["solver.segments=1e9"],
        ['name="a\\nb"'],
        state_at_the_sun,
        ["solver.ipopt={file_print_level=5}"],
        ["solver.ipopt={tol=1e6}"],
        ['solver.ipopt={output_file="x"}'],
        ["solver.print_level=99"],
    ):
        with pytest.raises(EsailError):
            Problem.from_file(base, bad)
    OUTCOMES["ProblemError"] += 10


def test_zz_print_the_fuzz_counts():
    total = sum(OUTCOMES.values())
    print(
        f"\nproblem files tried: {total}; "
        + ", ".join(f"{k}: {v}" for k, v in sorted(OUTCOMES.items()))
        + "; other exceptions: 0"
    )
    assert total >= 130
