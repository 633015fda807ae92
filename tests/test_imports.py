"""Commands import what they use and no more: no scipy, matplotlib or dask on the path of a command that does
not need them (each costs a user tenths of a second before any work)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

HEAVY = ("scipy", "matplotlib", "dask", "distributed")
PROBE = """
import json, sys
from esail_opt.cli import main
try:
    main({args!r})
except SystemExit as exc:
    assert not exc.code, exc.code
heavy = sorted({{m.split(".")[0] for m in sys.modules}} & set({heavy!r}))
print("HEAVY=" + json.dumps(heavy), file=sys.stderr)
"""


def _heavy_imports(args: list[str], cwd) -> list[str]:
    run = subprocess.run(
        [sys.executable, "-c", PROBE.format(args=args, heavy=HEAVY)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    line = next(ln for ln in run.stderr.splitlines() if ln.startswith("HEAVY="))
    return json.loads(line[len("HEAVY=") :])


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("em") / "em"
    subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out / "plan.json"


@pytest.mark.parametrize(
    "command",
    [
        ["solve", "earth_mars", "--json"],
        ["replay", "PLAN", "--json"],
        ["navigate", "PLAN", "--wind", "synthetic", "--mode", "active", "--runs", "5", "--seed", "1", "--json"],
        ["navigate", "PLAN", "--wind", "omni", "--mode", "passive", "--runs", "5", "--seed", "1", "--json"],
        ["bodies"],
        ["problems"],
    ],
)
def test_a_command_imports_no_heavy_module_it_does_not_use(command, plan_file, tmp_path):
    args = [str(plan_file) if a == "PLAN" else a for a in command]
    assert _heavy_imports(args, tmp_path) == []


def test_the_recursion_is_the_filter_it_replaced():
    from scipy.signal import lfilter

    from esail_opt.wind.recursion import recursion

    x = np.random.default_rng(3).standard_normal(20_000)
    for phi in (0.3, 0.95, 0.999):
        assert np.max(np.abs(recursion(x, 0.7, phi) - lfilter([0.7], [1.0, -phi], x))) < 1e-12
    den = np.zeros(649)
    den[0], den[648] = 1.0, -0.45
    assert np.max(np.abs(recursion(x, 0.9, 0.45, lag=648) - lfilter([0.9], den, x))) < 1e-12
    with pytest.raises(ValueError, match="lag = 0"):
        recursion(x, 1.0, 0.5, lag=0)
