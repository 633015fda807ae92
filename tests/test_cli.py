"""The esail-opt command: --help, --version, the physics summary (the main job before the solver)."""

import json
import subprocess
import sys

import esail_opt


def _run(*args):
    return subprocess.run([sys.executable, "-m", "esail_opt.cli", *args], capture_output=True, text=True, timeout=300)


def test_help_and_version():
    h = _run("--help")
    assert h.returncode == 0 and "summary" in h.stdout
    v = _run("--version")
    assert v.returncode == 0 and esail_opt.__version__ in v.stdout


def test_summary_prints_baseline_table_and_writes_figures(tmp_path):
    res = _run("summary", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert "V0_kV" in res.stdout and "0.5000" in res.stdout
    data = json.loads((tmp_path / "summary.json").read_text())
    assert [d["max_voltage_kv"] for d in data["designs"]] == [10, 20, 30, 40]
    assert all(abs(d["acceleration_mm_s2"] - 0.5) < 1e-9 for d in data["designs"])
    assert abs(data["designs"][0]["payload_fraction"] - 0.82) < 0.005  # T&J (2009) Sec. 4
    for f in data["figures"]:
        assert (tmp_path / f.split("/")[-1]).stat().st_size > 10_000


def test_summary_json_on_stdout():
    res = _run("summary", "--json")
    assert res.returncode == 0
    data = json.loads(res.stdout)
    lo, hi = data["spin_window_2km_rph"]
    assert abs(lo - 5.63) < 0.02 and abs(hi - 45.74) < 0.02
