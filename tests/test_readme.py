"""The README works as written: every line of its command-line block runs, in order, after the set-up."""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

import esail_opt

ROOT = Path(__file__).resolve().parents[1]


def readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## The command line") :]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    return [line.strip() for line in block.splitlines() if line.strip().startswith("esail-opt ")]


def test_the_readme_shows_the_commands_of_every_area():
    names = {shlex.split(c, comments=True)[1] for c in readme_commands()}
    assert {
        "problems",
        "solve",
        "replay",
        "export",
        "run",
        "summary",
        "wind",
        "navigate",
        "attitude",
        "heliostationary",
    } <= names


@pytest.mark.slow
def test_every_readme_command_runs_as_shown(tmp_path):
    script = Path(sys.executable).with_name("esail-opt")
    env = {k: v for k, v in os.environ.items() if k != "ESAIL_OMNI_DIR"}
    for command in readme_commands():
        args = shlex.split(command, comments=True)[1:]
        res = subprocess.run([str(script), *args], capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
        assert res.returncode == 0, f"{command}\n{res.stderr[-2000:]}"
        assert "Traceback" not in res.stderr and "Warning" not in res.stderr, f"{command}\n{res.stderr[-2000:]}"


DOCUMENTS = [
    "README.md",
    *sorted(
        str(p.relative_to(ROOT))
        for pattern in ("docs/*.md", "docs/guide/*.md", "docs/reference/api.md")
        for p in ROOT.glob(pattern)
    ),
]
REPO_PATH = re.compile(r"`((?:esail_opt|tests|docs|benchmarks|problems|notebooks|scripts)/[A-Za-z0-9_./-]+)`")


@pytest.mark.parametrize("document", DOCUMENTS)
def test_every_repository_path_a_document_names_exists(document):
    text = (ROOT / document).read_text(encoding="utf-8")
    named = sorted(set(REPO_PATH.findall(text)))
    missing = [p for p in named if not any(ROOT.glob(p.rstrip("/")))]
    assert not missing, f"{document} names {missing}, which are not in the repository"


def test_nothing_shipped_cites_files_outside_the_repository():
    # the papers' readings are in docs/readings.md; a user's clone has no ../shared
    texts = [
        p
        for pattern in ("esail_opt/**/*.py", "tests/*.py", "notebooks/*.ipynb", "docs/*.md", "README.md")
        for p in ROOT.glob(pattern)
    ]
    citing = [
        str(p.relative_to(ROOT))
        for p in texts
        if "REFERENCE.md" in p.read_text(encoding="utf-8") and p.name != "test_readme.py"
    ]
    assert texts and not citing


DOTTED = re.compile(r"`(esail_opt(?:\.[A-Za-z_][A-Za-z0-9_]*)+)")


def _resolves(dotted: str) -> bool:
    """A module of the package, or a name defined in one (``esail_opt.nav.verify.solve_verified``)."""
    parts = dotted.split(".")
    if len(parts) == 2 and parts[1] in esail_opt._API:  # the API names the package root loads lazily
        return True
    for k in range(len(parts), 0, -1):
        module = ROOT.joinpath(*parts[:k])
        if module.with_suffix(".py").is_file() or (module / "__init__.py").is_file():
            if k == len(parts):
                return True
            source = (
                module.with_suffix(".py") if module.with_suffix(".py").is_file() else module / "__init__.py"
            ).read_text()
            return (
                re.search(rf"^(?:def|class) {parts[k]}\b|^{parts[k]}\b\s*[:=]|import .*\b{parts[k]}\b", source, re.M)
                is not None
            )
    return False


@pytest.mark.parametrize("document", DOCUMENTS)
def test_every_module_a_document_names_exists(document):
    text = (ROOT / document).read_text(encoding="utf-8")
    named = sorted(set(DOTTED.findall(text)))
    missing = [d for d in named if not _resolves(d)]
    assert not missing, f"{document} names {missing}, which esail_opt does not define"
