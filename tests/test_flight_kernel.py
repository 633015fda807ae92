"""The compiled whole-ensemble flight (nav.flight_kernel): the numbers of the per-step path, its cache, its fallback."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.nav import flight, flight_kernel
from esail_opt.nav.flight import fly_ensemble, reference_flight
from esail_opt.nav.io import save_plan
from esail_opt.nav.plan import plan_from_solution
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.ocp.problem import Problem
from esail_opt.ocp.solve import solve
from esail_opt.wind.omni import embedded_omni

ROOT = Path(__file__).resolve().parents[1]
needs_cc = pytest.mark.skipif(flight_kernel.compiler() is None, reason="no C compiler (or ESAIL_OPT_NO_COMPILE set)")


@pytest.fixture(scope="module")
def plan():
    return plan_from_solution(solve(Problem.from_file(ROOT / "problems" / "earth_mars.toml")))


@pytest.fixture(scope="module")
def sail(plan):
    return SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, 0.4)


@pytest.fixture(scope="module")
def wind(plan):
    rec = embedded_omni(gaps="stack")
    n_hours = int(np.ceil(plan.t_end_s / 3600.0 - 1e-9))
    starts = np.random.default_rng(7).integers(0, len(rec) - n_hours, 6)
    return (
        np.stack([rec.density_m3[s : s + n_hours] for s in starts], axis=1),
        np.stack([rec.speed_m_s[s : s + n_hours] for s in starts], axis=1),
    )


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(flight_kernel.CACHE_ENV, str(tmp_path / "cache"))
    monkeypatch.setattr(flight_kernel, "_loaded", {})


def per_step_flight(plan, sail, density, speed, mode, reference):
    """The flight before the kernel: nav.flight._integrate_per_step on the same inputs."""
    t = flight.flight_grid(plan)
    n_hours = int(np.ceil(plan.t_end_s / 3600.0 - 1e-9))
    u0, _ = flight.controls_at(plan, t[:-1])
    um, on = flight.controls_at(plan, 0.5 * (t[:-1] + t[1:]))
    u1, _ = flight.controls_at(plan, t[1:])
    row = np.minimum((t[:-1] // 3600.0).astype(int), n_hours - 1)
    hourly = np.isclose(np.mod(t[1:], 3600.0), 0.0, atol=1e-6)
    ref = np.zeros(t.size) if reference is None else reference
    n = density.shape[1]
    z0 = np.vstack(
        [
            np.repeat(
                np.concatenate(
                    [
                        np.asarray(plan.departure_state[:3]) / CANONICAL.length_m,
                        np.asarray(plan.departure_state[3:]) / CANONICAL.speed_m_s,
                        [0.0],
                    ]
                )[:, None],
                n,
                axis=1,
            ),
            np.full((1, n), sail.nominal_voltage_v),
        ]
    )
    per_step = (
        u0,
        um,
        u1,
        on.astype(float)[None],
        (np.diff(t) / CANONICAL.time_s)[None],
        hourly.astype(float)[None],
        ref[1:][None],
    )
    traj = flight._integrate_per_step(
        flight._step_function(plan, sail, mode == "active"), z0, per_step, density[row], speed[row]
    )
    x = traj[:, :7].copy()
    x[:, :3] *= CANONICAL.length_m
    x[:, 3:] *= CANONICAL.speed_m_s
    return x, traj[:, 7].copy()


def assert_same_flight(states, volts, ref_states, ref_volts):
    scale = np.abs(ref_states).max(
        axis=0, keepdims=True
    )  # per component and spacecraft: rounding, relative to the size
    assert np.all(np.abs(states - ref_states) <= 1e-9 * scale + 1e-300)
    np.testing.assert_array_equal(volts, ref_volts)


@needs_cc
@pytest.mark.parametrize("mode", ["passive", "active"])
def test_compiled_flight_is_the_per_step_flight(plan, sail, wind, mode):
    density, speed = wind
    reference = reference_flight(plan, sail).states[:, 6, 0]
    new = fly_ensemble(plan, sail, density, speed, mode, reference if mode == "active" else None)
    assert flight_kernel._loaded, "the compiled kernel was not used"
    old_x, old_v = per_step_flight(plan, sail, density, speed, mode, reference if mode == "active" else None)
    assert_same_flight(new.states, new.voltage_v, old_x, old_v)
    if mode == "active":
        assert np.ptp(new.voltage_v) > 0  # the rule did act
    else:
        assert np.all(new.voltage_v == sail.nominal_voltage_v)


@needs_cc
def test_interpreted_fallback_gives_the_same_numbers(plan, sail, wind, monkeypatch):
    density, speed = wind[0][:, :3], wind[1][:, :3]
    reference = reference_flight(plan, sail).states[:, 6, 0]
    compiled = fly_ensemble(plan, sail, density, speed, "active", reference)
    monkeypatch.setenv(flight_kernel.NO_COMPILE_ENV, "1")
    monkeypatch.setattr(flight_kernel, "_loaded", {})
    assert flight_kernel.compiler() is None
    interpreted_ref = reference_flight(plan, sail).states[:, 6, 0]
    interpreted = fly_ensemble(plan, sail, density, speed, "active", interpreted_ref)
    assert not flight_kernel._loaded
    np.testing.assert_allclose(interpreted_ref, reference, rtol=1e-9, atol=1e-9)
    assert_same_flight(compiled.states, compiled.voltage_v, interpreted.states, interpreted.voltage_v)


@needs_cc
def test_kernel_is_cached_on_disk_and_shared_by_concurrent_processes(plan, sail, tmp_path):
    plan_file = save_plan(plan, tmp_path / "plan.json")
    cache = tmp_path / "shared_cache"
    script = textwrap.dedent(f"""
        import numpy as np
        from esail_opt.nav.io import load_plan
        from esail_opt.nav.flight import fly_ensemble, reference_flight
        from esail_opt.nav.sail_in_wind import SailInWind
        plan = load_plan({str(plan_file)!r})
        sail = SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, 0.4)
        ref = reference_flight(plan, sail).states[:, 6, 0]
        n = int(np.ceil(plan.t_end_s / 3600 - 1e-9))
        f = fly_ensemble(plan, sail, np.full((n, 2), 6e6), np.full((n, 2), 450e3), "active", ref)
        print(repr(float(f.states[-1, 0, 1])))
    """)
    env = {**os.environ, flight_kernel.CACHE_ENV: str(cache), "PYTHONPATH": str(ROOT)}
    env.pop(flight_kernel.NO_COMPILE_ENV, None)
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        for _ in range(2)
    ]  # both start with an empty cache
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1] for o in outs]
    assert outs[0][0] == outs[1][0]
    libs = sorted((cache / "flight_kernels").iterdir())
    assert len(libs) == 2 and all(
        p.name.startswith("flight_") and p.suffix == ".so" for p in libs
    )  # passive, active; no temp files left
    stamps = {p: p.stat().st_mtime_ns for p in libs}
    again = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and again.stdout == outs[0][0]
    assert {
        p: p.stat().st_mtime_ns for p in sorted((cache / "flight_kernels").iterdir())
    } == stamps  # loaded, not rebuilt


def test_cache_location_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv(flight_kernel.CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert flight_kernel.cache_dir() == tmp_path / "xdg" / "esail_opt" / "flight_kernels"
    monkeypatch.setenv(flight_kernel.CACHE_ENV, str(tmp_path / "mine"))
    assert flight_kernel.cache_dir() == tmp_path / "mine" / "flight_kernels"
    monkeypatch.setenv(flight_kernel.NO_COMPILE_ENV, "1")
    assert flight_kernel.compiler() is None
