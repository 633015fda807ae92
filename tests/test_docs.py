"""The documentation is true: its Python blocks run, and its reference pages cover the code they are made from."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from esail_opt.ocp import endpoints, objectives
from esail_opt.ocp.problem import problem_keys
from esail_opt.physics import laws
from esail_opt.reference import cli_reference, problem_file_reference

ROOT = Path(__file__).resolve().parents[1]
PAGES_WITH_CODE = ["README.md", "docs/index.md", "docs/getting-started.md"]


def python_blocks(page: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(encoding="utf-8"), re.S)


BLOCKS = [(page, i, code) for page in PAGES_WITH_CODE for i, code in enumerate(python_blocks(page))]


def test_the_pages_hold_the_five_minute_script():
    five = [code for page, _, code in BLOCKS if page == "README.md" and "earth_venus_fast" in code]
    assert len(five) == 1 and all(
        step in five[0]
        for step in ("es.solve(", "es.save_plan(", "es.load_plan(", "es.replay(", "es.export_csv(", "es.write_figures(")
    )


@pytest.mark.parametrize("page, index, code", BLOCKS, ids=[f"{p}-{i}" for p, i, _ in BLOCKS])
def test_every_python_block_runs_as_written(page, index, code, tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("ESAIL_OMNI_DIR", None)
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600
    )
    assert res.returncode == 0, f"{page} block {index}:\n{res.stderr[-3000:]}"
    assert "Warning" not in res.stderr, f"{page} block {index}:\n{res.stderr[-3000:]}"
    if "earth_venus_fast" in code:  # the five-minute script: a verified transfer, its files and figures
        assert "verified: True" in res.stdout
        miss_km = float(re.search(r"replayed arrival miss: ([0-9.]+) km", res.stdout).group(1))
        assert miss_km < 100.0
        folder = tmp_path / "earth_venus_fast"
        assert {
            "problem.toml",
            "plan.json",
            "plan.csv",
            "trajectory.png",
            "controls.png",
            "sun_distance.png",
            "replay.png",
        } <= {p.name for p in folder.iterdir()}


def test_the_problem_file_reference_names_every_key_kind_and_law():
    page = problem_file_reference()
    for section, keys in problem_keys().items():
        for name in keys:
            if name != "kind":
                assert f"| `{name}` |" in page, f"{section}.{name} is not in the reference"
    for role in ("departure", "arrival"):
        for kind in endpoints.kinds_for(role):
            assert f'### {role}: kind = "{kind}"' in page
    for law in laws.LAWS:
        assert f'### sail: law = "{law}"' in page
    for kind in objectives.OBJECTIVES:
        assert f'### objective: kind = "{kind}"' in page


def test_the_cli_reference_names_every_command_and_option():
    import argparse

    from esail_opt.cli import build_parser

    page = cli_reference()
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        assert f"## `esail-opt {name}`" in page
        for action in command._actions:
            for option in action.option_strings:
                if option not in ("-h", "--help"):
                    assert f"`{option}`" in page.split(f"## `esail-opt {name}`")[1].split("\n## ")[0], (name, option)


def test_the_site_has_a_page_for_every_notebook():
    listed = set(re.findall(r"^notebooks/(\w+)$", (ROOT / "docs/notebooks.md").read_text(), re.M))
    assert listed == {p.stem for p in (ROOT / "notebooks").glob("*.ipynb")}
    assert (ROOT / "docs/notebooks").resolve() == (ROOT / "notebooks").resolve()
