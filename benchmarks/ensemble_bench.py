"""Ensemble flight speed: the compiled whole-flight kernel against the step-by-step path and numpy.

    PYTHONPATH=. python benchmarks/ensemble_bench.py [--repeat 3] [--big 1000,10000]

The earth_mars plan (``problems/earth_mars.toml``) is flown actively by 100 spacecraft from random
start hours of the embedded OMNI2 record (14,096 steps: the hours and the plan's switching times):

* new, first call: the kernel compiled into an empty cache (code generation, gcc, load, flight);
* new, warm: the library already in the disk cache (a fresh process would load it from there);
* old per-step path: ``nav.flight._integrate_per_step`` (the step jit-compiled by CasADi and
  mapped over the spacecraft, called once per step from Python), the path before the kernel;
* numpy: the peer baseline, written in this script only: the same RK4, the same controls and wind
  arrays, the 100 spacecraft vectorized and a Python loop over the steps. It re-implements the
  dynamics (gravity, the cone model's (r0/r)^k law in the RTN frame) and Eq. (8) in numpy and takes
  the thrust ratio from ``SailInWind.thrust_ratio`` on numpy arrays; it is the comparison, not
  package code. Its results are checked against ours (maximum difference printed).

Then 1,000 and 10,000 spacecraft with the kernel (10,000 as 10 calls of 1,000: the full state
history of 10,000 spacecraft at once is 9 GB). Every timing is the best of ``--repeat`` runs,
wall clock, on a machine that may be shared: read the ratios, not only the seconds.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def best(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def inputs(plan, sail, density, speed, reference):
    """The arrays fly_ensemble builds (same controls, grid and wind rows)."""
    from esail_opt.astro.dynamics import CANONICAL
    from esail_opt.nav.controls import controls_at
    from esail_opt.nav.flight import HOUR_S, flight_grid

    t = flight_grid(plan)
    n_hours = int(np.ceil(plan.t_end_s / HOUR_S - 1e-9))
    u0, _ = controls_at(plan, t[:-1])
    um, on = controls_at(plan, 0.5 * (t[:-1] + t[1:]))
    u1, _ = controls_at(plan, t[1:])
    row = np.minimum((t[:-1] // HOUR_S).astype(int), n_hours - 1)
    hourly = np.isclose(np.mod(t[1:], HOUR_S), 0.0, atol=1e-6)
    h = np.diff(t) / CANONICAL.time_s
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
        on.astype(float)[None, :],
        h[None, :],
        hourly.astype(float)[None, :],
        reference[1:][None, :],
    )
    return t, z0, per_step, row, density[:n_hours], speed[:n_hours]


def numpy_flight(plan, sail, z0, per_step, row, density, speed):
    """Peer baseline: RK4 of the cone-model E-sail, spacecraft vectorized, a Python loop over the steps.

    Written for speed as a numpy user would: components as rows of (3, n) arrays, the thrust ratio
    (T&J 2009 Eqs. 2-7, the sail's constants taken from ``sail``) written out without the checks.
    """
    from esail_opt.astro.dynamics import CANONICAL
    from esail_opt.physics.thrust_law import (
        ELEMENTARY_CHARGE_C,
        EV_J,
        PROTON_MASS_KG,
        THRUST_COEFFICIENT,
        VACUUM_PERMITTIVITY_F_M,
    )

    law = plan.sail
    L, A, V = CANONICAL.length_m, CANONICAL.acceleration_m_s2, CANONICAL.speed_m_s
    a_c, k_exp, r0 = law["characteristic_acceleration_m_s2"], law["radial_exponent"], law["reference_distance_m"]
    d = sail.design
    v0, n0, te_j, radius = sail.max_voltage_v, d.reference_density_m3, sail.electron_temperature_ev * EV_J, d.radius_m
    mass = (
        (1.0 - d.payload_fraction)
        / (d.power_mass_per_length_kg_m + d.tether_mass_per_length_kg_m)
        / sail.nominal_acceleration_m_s2
    )
    u0, um, u1, on, hh, hourly, ref = per_step

    def ratio(volts, n, v):  # SailInWind.thrust_ratio written out in numpy
        held = np.minimum(volts, v0 * np.minimum(1.0, (n0 / n) ** (2.0 / 3.0)))
        safe = np.maximum(held, 500.0)
        debye = np.sqrt(VACUUM_PERMITTIVITY_F_M * te_j / (n * ELEMENTARY_CHARGE_C**2))
        num = THRUST_COEFFICIENT * PROTON_MASS_KG * v**2 * np.sqrt(n * VACUUM_PERMITTIVITY_F_M * te_j)
        f = num / (
            ELEMENTARY_CHARGE_C
            * np.sqrt(np.exp(PROTON_MASS_KG * v**2 / (ELEMENTARY_CHARGE_C * safe) * np.log(2.0 * debye / radius)) - 1.0)
        )
        return np.where(held > 0.5, f * mass, 0.0)

    def rhs(pos, vel, u, g):  # gravity (mu = 1) and the cone model a_c g (r0/r)^k w in the RTN frame
        r2 = (pos * pos).sum(0)
        rv = (pos * vel).sum(0)
        rr = np.sqrt(r2)
        hh_ = np.sqrt(r2 * (vel * vel).sum(0) - rv * rv)  # |r x v|
        mag = g * a_c * (r0 / (rr * L)) ** k_exp / A
        ar, at = mag * u[0] / rr, mag * u[1] / (hh_ * rr)  # t_hat = (n_hat x r_hat) = (r^2 v - (r.v) r) / (|h| r)
        acc = (ar - at * rv - 1.0 / (r2 * rr)) * pos + (at * r2) * vel
        if u.shape[0] == 3:
            acc += (mag * u[2] / hh_) * np.cross(pos, vel, axis=0)
        return vel, acc, mag * np.sqrt((u * u).sum(0))

    n_steps = row.size
    states = np.empty((n_steps + 1, 7, z0.shape[1]))
    volts_out = np.empty((n_steps + 1, z0.shape[1]))
    pos, vel, gain, volts = z0[0:3].copy(), z0[3:6].copy(), z0[6].copy(), z0[7].copy()
    states[0, 0:3], states[0, 3:6], states[0, 6], volts_out[0] = pos, vel, gain, volts
    for k in range(n_steps):
        g = on[0, k] * ratio(volts, density[row[k]], speed[row[k]])
        h = hh[0, k]
        a, b, c = u0[:, k : k + 1], um[:, k : k + 1], u1[:, k : k + 1]
        v1, a1, s1 = rhs(pos, vel, a, g)
        v2, a2, s2 = rhs(pos + h / 2 * v1, vel + h / 2 * a1, b, g)
        v3, a3, s3 = rhs(pos + h / 2 * v2, vel + h / 2 * a2, b, g)
        v4, a4, s4 = rhs(pos + h * v3, vel + h * a3, c, g)
        pos = pos + h / 6 * (v1 + 2 * v2 + 2 * v3 + v4)
        vel = vel + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        gain = gain + h / 6 * (s1 + 2 * s2 + 2 * s3 + s4)
        if hourly[0, k] * on[0, k] > 0.5:  # Eq. (8)
            volts = np.clip(volts + np.where(gain * V < ref[0, k], v0 / 12.0, -v0 / 12.0), 0.0, v0)
        states[k + 1, 0:3], states[k + 1, 3:6], states[k + 1, 6], volts_out[k + 1] = pos * L, vel * V, gain * V, volts
    states[0, 0:3] *= L
    states[0, 3:] *= V
    return states, volts_out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument(
        "--big", default="1000,10000", help="spacecraft counts for the kernel alone (comma list; empty: none)"
    )
    p.add_argument("--craft", type=int, default=100)
    args = p.parse_args(argv)

    from esail_opt.astro.dynamics import CANONICAL
    from esail_opt.nav import flight, flight_kernel
    from esail_opt.nav.flight import fly_ensemble, reference_flight
    from esail_opt.nav.plan import plan_from_solution
    from esail_opt.nav.sail_in_wind import SailInWind
    from esail_opt.ocp.problem import Problem
    from esail_opt.ocp.solve import solve
    from esail_opt.wind.omni import embedded_omni

    plan = plan_from_solution(solve(Problem.from_file(ROOT / "problems" / "earth_mars.toml")))
    sail = SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], 40e3, 0.4)
    rec = embedded_omni(gaps="stack")
    n_hours = int(np.ceil(plan.t_end_s / 3600.0 - 1e-9))
    rng = np.random.default_rng(2009)

    def wind(n):
        starts = rng.integers(0, len(rec) - n_hours, n)
        return (
            np.stack([rec.density_m3[s : s + n_hours] for s in starts], axis=1),
            np.stack([rec.speed_m_s[s : s + n_hours] for s in starts], axis=1),
        )

    density, speed = wind(args.craft)
    cache = Path(tempfile.mkdtemp(prefix="esail_bench_cache_"))
    os.environ[flight_kernel.CACHE_ENV] = str(cache)
    rows = []
    try:
        # first call: empty cache, nothing loaded in this process (the reference flight compiles the passive kernel)
        flight_kernel._loaded.clear()
        t0 = time.perf_counter()
        reference = reference_flight(plan, sail).states[:, 6, 0]
        new = fly_ensemble(plan, sail, density, speed, "active", reference)
        t_first = time.perf_counter() - t0
        flight_kernel._loaded.clear()  # warm: from the disk cache, as a new process or worker would
        t_warm, new = best(
            lambda: (flight_kernel._loaded.clear(), fly_ensemble(plan, sail, density, speed, "active", reference))[1],
            args.repeat,
        )
        t_hot, _ = best(lambda: fly_ensemble(plan, sail, density, speed, "active", reference), args.repeat)
        step = flight._step_function(plan, sail, True)
        t_compile, _ = best(
            lambda: flight_kernel._build(
                flight_kernel.kernel_source(step), flight_kernel.compiler(), cache / "bench_probe.so"
            ),
            args.repeat,
        )

        t, z0, per_step, row, dens_h, spd_h = inputs(plan, sail, density, speed, reference)

        def old():
            traj = flight._integrate_per_step(step, z0, per_step, dens_h[row], spd_h[row])
            x = traj[:, :7].copy()
            x[:, :3] *= CANONICAL.length_m
            x[:, 3:] *= CANONICAL.speed_m_s
            return x, traj[:, 7].copy()

        t_old, (old_x, old_v) = best(old, args.repeat)
        t_np, (np_x, np_v) = best(lambda: numpy_flight(plan, sail, z0, per_step, row, dens_h, spd_h), args.repeat)

        n = args.craft
        rows.append((f"{n} active, new kernel, first call (compile {t_compile:.2f} s of it, x2 modes)", t_first))
        rows.append((f"{n} active, new kernel, warm (library from the disk cache)", t_warm))
        rows.append((f"{n} active, new kernel, hot (library loaded in the process)", t_hot))
        rows.append((f"{n} active, old per-step path (CasADi jit step, Python loop)", t_old))
        rows.append((f"{n} active, numpy peer baseline (vectorized, Python loop)", t_np))
        for m in [int(x) for x in args.big.split(",") if x.strip()]:
            parts = [
                wind(min(1000, m - i)) for i in range(0, m, 1000)
            ]  # the wind arrays are built before the clock starts

            def big(parts=parts):
                for d, s in parts:
                    fly_ensemble(plan, sail, d, s, "active", reference)

            tb, _ = best(big, args.repeat if m <= 1000 else 1)
            note = "" if len(parts) == 1 else f", {len(parts)} calls of 1,000"
            rows.append((f"{m} active, new kernel, warm{note}" + ("" if m <= 1000 else " (1 run)"), tb))
    finally:
        shutil.rmtree(cache, ignore_errors=True)

    print(f"ensemble_bench: earth_mars, {t.size - 1} steps, os.cpu_count() = {os.cpu_count()}, best of {args.repeat}")
    print(f"{'case':78s} {'seconds':>9s}")
    for name, sec in rows:
        print(f"{name:78s} {sec:9.3f}")
    print(f"ratio numpy / new (warm): {t_np / t_warm:6.2f}    numpy / new (hot): {t_np / t_hot:6.2f}")
    print(f"ratio old / new (warm):   {t_old / t_warm:6.2f}")
    print(
        f"new vs old per-step: states identical: {np.array_equal(new.states, old_x)}, "
        f"voltages identical: {np.array_equal(new.voltage_v, old_v)}"
    )
    print(
        f"numpy vs new: max |position| difference {np.max(np.abs(np_x[:, :3] - new.states[:, :3])):.3e} m, "
        f"max |velocity| difference {np.max(np.abs(np_x[:, 3:6] - new.states[:, 3:6])):.3e} m/s, "
        f"max |speed gain| difference {np.max(np.abs(np_x[:, 6] - new.states[:, 6])):.3e} m/s, "
        f"voltage histories differ in {int(np.sum(np.any(np_v != new.voltage_v, axis=0)))} of {np_v.shape[1]} spacecraft"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
