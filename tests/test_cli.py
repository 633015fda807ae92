"""The esail-opt command: --help, --version, the physics summary (the main job before the solver)."""

import json
import os
import subprocess
import sys

import pytest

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


def _subcommands():
    from esail_opt.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices


def test_every_option_has_help_its_default_and_every_command_examples():
    for name, parser in _subcommands().items():
        assert parser.epilog and parser.epilog.startswith("examples:") and "esail-opt " + name in parser.epilog, name
        text = parser.format_help()
        for action in parser._actions:
            if action.dest == "help":
                continue
            assert action.help, f"{name} {action.option_strings or action.dest}: no help text"
            if action.option_strings and action.default not in (None, False) and action.default != []:
                assert f"(default: {action.default})" in " ".join(text.split()), f"{name} {action.option_strings}"


def test_command_line_starts_without_the_plotting_and_cluster_libraries():
    code = "import sys, esail_opt.cli; print(sorted(m for m in ('matplotlib', 'scipy', 'dask', 'oem') if m in sys.modules))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and res.stdout.strip() == "[]", res.stdout + res.stderr


def test_wind_sample_writes_plain_numbers_with_units_and_0644(tmp_path):
    out = tmp_path / "wind.csv"
    res = _run("wind", "sample", "--wind", "synthetic", "--hours", "48", "--seed", "1", "--out", str(out))
    assert res.returncode == 0, res.stderr
    header, *rows = out.read_text().splitlines()
    assert header == "hours_since_start,density_m3,speed_m_s"
    values = [[float(x) for x in r.split(",")] for r in rows]  # plain numbers, no np.float64(...)
    assert len(values) == 48 and all(1e5 < n < 1e8 and 1e5 < v < 2e6 for _, n, v in values)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_wind_stats_of_a_constant_wind_are_null_with_a_reason_and_no_warnings():
    res = _run("wind", "stats", "--wind", "nominal", "--hours", "2000", "--json")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    s = json.loads(res.stdout, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert s["speed_mean_km_s"] == pytest.approx(421.0)
    assert s["corr_log_speed_log_density"] is None and s["speed_efold_hours"] is None
    assert "constant" in s["undefined"]


def test_solve_prints_coast_days_and_an_output_folder_does_not_shadow_the_problem(tmp_path):
    for _ in range(2):  # the second run finds a folder named earth_mars in the working directory
        res = subprocess.run(
            [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--out", "earth_mars"],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=tmp_path,
        )
        assert res.returncode == 0, res.stderr
    (line,) = [ln for ln in res.stdout.splitlines() if ln.startswith("coast arcs")]
    assert "day 258." in line and "(88." in line and "days)" in line  # Mengali et al. (2008): an 88-day coast
    assert (tmp_path / "earth_mars" / "plan.json").stat().st_mode & 0o777 != 0o600


def test_export_refuses_to_overwrite_its_own_plan(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "esail_opt.cli", "solve", "earth_mars", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    plan = tmp_path / "plan.json"
    before = plan.read_bytes()
    res = _run("export", str(plan), "--format", "csv", "--out", str(plan))
    assert res.returncode == 2 and "the export target is the plan file" in res.stderr and "Traceback" not in res.stderr
    assert plan.read_bytes() == before
