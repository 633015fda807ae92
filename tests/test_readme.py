"""The README works as written: every line of its command-line block runs, in order, after the set-up."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## The command line"):]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    return [line.strip() for line in block.splitlines() if line.strip().startswith("esail-opt ")]


def test_the_readme_shows_the_commands_of_every_area():
    names = {shlex.split(c, comments=True)[1] for c in readme_commands()}
    assert {"problems", "solve", "replay", "export", "run", "summary", "wind", "navigate", "attitude",
            "heliostationary"} <= names


@pytest.mark.slow
def test_every_readme_command_runs_as_shown(tmp_path):
    script = Path(sys.executable).with_name("esail-opt")
    env = {k: v for k, v in os.environ.items() if k != "ESAIL_OMNI_DIR"}
    for command in readme_commands():
        args = shlex.split(command, comments=True)[1:]
        res = subprocess.run([str(script), *args], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
        assert res.returncode == 0, f"{command}\n{res.stderr[-2000:]}"
        assert "Traceback" not in res.stderr and "Warning" not in res.stderr, f"{command}\n{res.stderr[-2000:]}"
