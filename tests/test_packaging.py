"""esail_opt installed like any package: a wheel in a fresh environment lists and solves the shipped problems."""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CLEAN_ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "ESAIL_OMNI_DIR")}


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory):
    """A fresh virtual environment with esail_opt installed from a freshly built wheel.

    The dependencies (casadi, numpy, ...) are taken from this interpreter's site-packages through a
    path file, so that nothing is downloaded; esail_opt itself comes from the wheel only.
    """
    tmp = tmp_path_factory.mktemp("wheel")
    source = tmp / "source"  # a copy, so that no build/ folder of an earlier build leaks into the wheel
    shutil.copytree(
        ROOT,
        source,
        symlinks=True,
        ignore=shutil.ignore_patterns(".git", ".venv", "build", "out", "*.egg-info", "__pycache__", ".pytest_cache"),
    )
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp / "dist"), str(source)],
        capture_output=True,
        text=True,
        timeout=600,
        env=CLEAN_ENV,
    )
    if build.returncode != 0 and "Could not find a version" in build.stderr + build.stdout:
        pytest.skip(f"the build backend (setuptools) cannot be fetched here: {build.stderr[-300:]}")
    assert build.returncode == 0, build.stderr
    (wheel,) = (tmp / "dist").glob("esail_opt-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
        env=CLEAN_ENV,
    ).stdout.strip()
    Path(site, "_test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    install = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q", str(wheel)],
        capture_output=True,
        text=True,
        timeout=300,
        env=CLEAN_ENV,
    )
    assert install.returncode == 0, install.stderr
    return venv, tmp


def _run(venv: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(venv / "bin" / "esail-opt"), *args], capture_output=True, text=True, cwd=cwd, env=CLEAN_ENV, timeout=600
    )


def test_wheel_carries_every_shipped_problem(wheel_env):
    venv, tmp = wheel_env
    where = subprocess.run(
        [str(venv / "bin" / "python"), "-c", "import esail_opt; print(esail_opt.__file__)"],
        capture_output=True,
        text=True,
        cwd=tmp,
        check=True,
        env=CLEAN_ENV,
    ).stdout
    assert str(venv) in where  # the wheel's copy, not the clone's
    res = _run(venv, tmp, "problems")
    assert res.returncode == 0, res.stderr
    listed = sorted(line.split()[0] for line in res.stdout.splitlines())
    assert listed == sorted(p.stem for p in (ROOT / "problems").glob("*.toml"))


def test_wheel_solves_a_shipped_problem_by_name(wheel_env):
    venv, tmp = wheel_env
    (tmp / "earth_mars").mkdir(exist_ok=True)  # a folder of that name must not shadow the shipped problem
    res = _run(venv, tmp, "solve", "earth_mars", "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["status"] == "solved"
    assert s["tf_days"] == pytest.approx(587.24, abs=0.1)  # Mengali et al. (2008) via T&J 2009 Sec. 1: 587 days
    assert s["coast_days"][0] == pytest.approx(88.5, abs=0.5)


def test_wheel_flies_the_embedded_solar_wind(wheel_env):
    venv, tmp = wheel_env
    res = _run(venv, tmp, "wind", "stats", "--wind", "omni", "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["hours"] == 173_631 and s["speed_mean_km_s"] == pytest.approx(434.8, abs=0.5)  # docs/readings.md
