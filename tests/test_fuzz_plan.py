"""Fuzz the one plan loader: whatever a plan file holds, load, replay and export end in a result or
a PlanError (an EsailError), never in another exception, never in a hang, and never touch the input.

Start from a real plan (earth_mars with 12 collocation segments), mutate its JSON object or its
bytes, write it, then ``load_plan``; a plan that loads is replayed (CVODES) and exported (CSV, OEM).
The counts of how the inputs ended are printed (run with ``-s`` to see them).
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import signal
import tempfile
from collections import Counter
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from esail_opt.errors import EsailError  # noqa: E402
from esail_opt.nav.io import export_csv, export_oem, load_plan, plan_to_dict  # noqa: E402
from esail_opt.nav.propagate import replay  # noqa: E402

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
EXAMPLES = 1000
DEADLINE_S = 20  # wall-clock limit of one input (load + replay + exports): a hang fails the test


@functools.lru_cache(maxsize=1)
def _base() -> dict:
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve

    problem = Problem.from_file(PROBLEMS / "earth_mars.toml", ["solver.segments=12"])
    return json.loads(json.dumps(plan_to_dict(plan_from_solution(solve(problem)))))


def _paths(node, prefix=()) -> list[tuple]:
    """Paths to every key and to the first, middle and last items of every list."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list) and node:
        for i in sorted({0, len(node) // 2, len(node) - 1}):
            out += _paths(node[i], prefix + (i,))
    return out


VALUES = {
    "null": None,
    "string": "12.5",
    "negative": -1.0,
    "huge": 1e300,
    "nan_string": "NaN",
    "nested": [[[1.0]]],
    "true": True,
    "zero": 0,
    "empty_dict": {},
    "empty_list": [],
    "tiny": 1e-300,
    "big_int": 10**30,
}
OPS = ("delete", "shorten", "lengthen", "nudge", "negate", "times_1e3", *VALUES)


def _apply(d: dict, path: tuple, op: str) -> None:
    parent = d
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if op == "delete":
        if isinstance(parent, dict):
            del parent[key]
        else:
            del parent[key]
    elif op in ("shorten", "lengthen"):
        target = parent[key]
        if isinstance(target, list) and target:
            if op == "shorten":
                target.pop()
            else:
                target.append(copy.deepcopy(target[-1]))
        else:
            parent[key] = [target] if op == "lengthen" else []
    elif op in ("nudge", "negate", "times_1e3"):  # plausible numbers: plans that may load and fly
        v = parent[key]
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            parent[key] = {"nudge": v * 1.001 + 1e-3, "negate": -v, "times_1e3": v * 1e3}[op]
        else:
            parent[key] = None
    else:
        parent[key] = copy.deepcopy(VALUES[op])


@st.composite
def plan_inputs(draw):
    """(kind, bytes or None): the text of a mutated plan file, or a directory / an empty file."""
    kind = draw(st.sampled_from(["fields", "fields", "fields", "swap", "bytes", "non_utf8", "empty", "directory"]))
    d = copy.deepcopy(_base())
    if kind == "fields":
        for _ in range(draw(st.integers(1, 3))):
            paths = _paths(d)
            if not paths:
                break
            _apply(d, draw(st.sampled_from(paths)), draw(st.sampled_from(OPS)))
        return kind, json.dumps(d).encode()
    if kind == "swap":
        n = len(d["segments"])
        i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        d["segments"][i], d["segments"][j] = d["segments"][j], d["segments"][i]
        return kind, json.dumps(d).encode()
    text = bytearray(json.dumps(d).encode())
    if kind == "bytes":
        for _ in range(draw(st.integers(1, 4))):
            pos = draw(st.integers(0, len(text) - 1))
            text[pos : pos + draw(st.integers(0, 3))] = draw(
                st.binary(min_size=0, max_size=3).filter(lambda b: b.isascii())
            )
        return kind, bytes(text)
    if kind == "non_utf8":
        pos = draw(st.integers(0, len(text)))
        return kind, bytes(text[:pos]) + draw(
            st.sampled_from([b"\xff", b"\xc3\x28", b"\x80\x80", b"\xed\xa0\x80"])
        ) + bytes(text[pos:])
    if kind == "empty":
        return kind, b""
    return kind, None


class _Hang(Exception):
    """Not an EsailError: raised by the alarm when one input runs past DEADLINE_S."""


def _alarm(signum, frame):
    raise _Hang(f"an input ran longer than {DEADLINE_S} s")


def test_fuzzed_plan_files_load_replay_export_or_raise_plan_error():
    outcomes: Counter = Counter()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        original = tmp / "original.json"
        original.write_text(json.dumps(_base()))
        original_hash = hashlib.sha256(original.read_bytes()).hexdigest()
        counter = iter(range(10**9))

        @settings(
            derandomize=True,
            max_examples=EXAMPLES,
            deadline=None,
            database=None,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        )
        @given(plan_inputs())
        def run(case):
            kind, data = case
            n = next(counter)
            work = tmp / f"case{n}"
            work.mkdir()
            path = work / "plan.json"
            if data is None:
                path.mkdir()
            else:
                path.write_bytes(data)
            before = data
            old = signal.signal(signal.SIGALRM, _alarm)
            signal.setitimer(signal.ITIMER_REAL, DEADLINE_S)
            try:
                try:
                    plan = load_plan(path)
                except EsailError:
                    outcomes[f"{kind}: PlanError at load"] += 1
                    return
                try:
                    result = replay(plan)
                    assert result.times_s[-1] == plan.t_end_s
                    export_csv(plan, work / "out" / "plan.csv", source=path)
                    export_oem(plan, work / "out" / "plan.oem", source=path)
                except EsailError:
                    outcomes[f"{kind}: loaded, PlanError at replay/export"] += 1
                    return
                outcomes[f"{kind}: loaded+replayed+exported"] += 1
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
                if before is not None:
                    assert path.read_bytes() == before  # the input is never modified
                leftovers = [p.name for p in (work / "out").glob(".*")] if (work / "out").exists() else []
                assert not leftovers  # no temporary file left behind

        run()
        assert hashlib.sha256(original.read_bytes()).hexdigest() == original_hash
    total = sum(outcomes.values())
    loaded = sum(v for k, v in outcomes.items() if "loaded" in k)
    print(
        f"\nfuzzed plan inputs: {total} tried; {loaded} loaded "
        f"({sum(v for k, v in outcomes.items() if 'replayed' in k)} replayed and exported), "
        f"{total - loaded} PlanError at load"
    )
    for key in sorted(outcomes):
        print(f"  {key}: {outcomes[key]}")
    assert total >= 100
    assert any("replayed" in k for k in outcomes)  # the fuzz reaches the replay, not just the parser
