"""Figures written to files: physics maps, solutions, replays.

The backend is left to matplotlib (Agg on a machine without a screen; the CLI selects Agg itself),
so that importing this module in a notebook keeps inline figures working.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from esail_opt.baseline import BASELINE_VOLTAGES_V, DESIGN_WIND, baseline_design  # noqa: E402
from esail_opt.physics import coned_sail as cs  # noqa: E402


def acceleration_profiles(path: Path) -> Path:
    """Acceleration versus density, speed and electron temperature for 10-40 kV (T&J 2009, Fig. 4)."""
    w = DESIGN_WIND
    density = np.linspace(0.5e6, 20e6, 300)
    speed = np.linspace(250e3, 850e3, 300)
    temperature = np.linspace(2.0, 30.0, 300)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
    for v0 in BASELINE_VOLTAGES_V:
        d = baseline_design(v0)
        label = f"{v0 / 1e3:.0f} kV (eta = {d.payload_fraction:.3f})"
        axes[0].plot(density / 1e6, 1e3 * d.acceleration_m_s2(density, w.speed_m_s, w.electron_temperature_ev), label=label)
        axes[1].plot(speed / 1e3, 1e3 * d.acceleration_m_s2(w.density_m3, speed, w.electron_temperature_ev))
        axes[2].plot(temperature, 1e3 * d.acceleration_m_s2(w.density_m3, w.speed_m_s, temperature))
    for ax, ref, xl in zip(
        axes, (w.density_m3 / 1e6, w.speed_m_s / 1e3, w.electron_temperature_ev),
        ("density (cm$^{-3}$)", "speed (km/s)", "electron temperature (eV)"),
    ):
        ax.axvline(ref, ls="--", color="0.5")
        ax.set_xlabel(xl)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("acceleration (mm/s$^2$)")
    axes[0].legend(fontsize=7)
    fig.suptitle("E-sail acceleration in the design wind (Toivanen & Janhunen 2009, Fig. 4)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def thrust_vectoring(path: Path) -> Path:
    """Thrust angle and transverse thrust versus sail angle for flat and coned sails (T&J 2017 Eqs. 42-44)."""
    alpha = np.radians(np.linspace(0.0, 85.0, 400))
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for k in (0.0, 0.1, 0.2, 0.3):
        u_s = -k * np.cos(alpha)
        radial, transverse = cs.radial_transverse_thrust(alpha, u_s)
        axes[0].plot(np.degrees(alpha), np.degrees(cs.thrust_angle_rad(alpha, u_s)), label=f"k = {k:.1f}")
        axes[1].plot(np.degrees(alpha), transverse)
    axes[0].set_ylabel("thrust angle psi (deg)")
    axes[1].set_ylabel("transverse thrust / (N xi L v)")
    for ax in axes:
        ax.set_xlabel("sail angle alpha (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Torque-free coned sail (Toivanen & Janhunen 2017)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def physics_figures(out_dir: Path) -> list[Path]:
    """Write the physics-layer figures into ``out_dir`` and return their paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        acceleration_profiles(out_dir / "acceleration_profiles.png"),
        thrust_vectoring(out_dir / "thrust_vectoring.png"),
    ]


def solution_figures(solution, out_dir: Path) -> list[Path]:
    """Trajectory (coast arcs highlighted), controls and Sun distance of a Solution."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / "trajectory.png", out_dir / "controls.png", out_dir / "sun_distance.png"]
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    for p in solution.phases:
        x = solution.cartesian(p.states)
        px, py = x[0], x[1]
        style = dict(color="tab:gray", ls="--", lw=1.5, label="coast") if p.kind == "coast" else dict(color="tab:red", lw=1.8, label="thrust")
        ax.plot(px, py, **style)
    ax.plot(0, 0, "o", color="gold", ms=10)
    ring = np.linspace(0, 2 * np.pi, 200)
    for spec in (solution.problem.departure, solution.problem.arrival):
        if spec.kind == "circular":
            ax.plot(spec.radius_au * np.cos(ring), spec.radius_au * np.sin(ring), color="0.75", lw=0.8)
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(dict(zip(labels, handles)).values(), dict(zip(labels, handles)).keys(), loc="upper right")
    ax.set_aspect("equal")
    ax.set_xlabel("x (au)")
    ax.set_ylabel("y (au)")
    ax.set_title(f"{solution.problem.name}: t_f = {solution.tf_days:.2f} days")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(paths[0], dpi=120)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    n_att = 2 if solution.frame == "planar" else 3
    for p in solution.phases:
        t = p.control_times_days
        if p.kind == "coast":
            axes[0].plot(t, np.zeros_like(t), color="tab:gray")
            continue
        att = p.controls[:n_att]
        norm = np.linalg.norm(att, axis=0)
        if solution.law == "cone":
            throttle = norm
        elif p.controls.shape[0] > n_att:
            throttle = p.controls[n_att]
        else:
            throttle = np.ones_like(t)
        angle = np.degrees(np.arctan2(np.linalg.norm(att[1:], axis=0), att[0]))
        axes[0].plot(t, throttle, color="tab:red")
        axes[1].plot(t, angle, color="tab:blue")
    axes[0].set_ylabel("throttle")
    axes[0].set_ylim(-0.05, 1.05)
    axes[1].set_ylabel("cone / pitch angle (deg)")
    axes[1].ticklabel_format(useOffset=False)
    axes[1].set_ylim(0.0, 90.0 if solution.law != "cone" else max(solution.problem.sail.max_cone_angle_deg * 1.2, 5.0))
    axes[1].set_xlabel("time from departure (days)")
    for ax in axes:
        ax.grid(alpha=0.3)
        for a, b in solution.coast_arcs_days:
            ax.axvspan(a, b, color="0.9")
    fig.tight_layout()
    fig.savefig(paths[1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3))
    t, r = solution.sun_distance_au()
    ax.plot(t, r, color="tab:green")
    for a, b in solution.coast_arcs_days:
        ax.axvspan(a, b, color="0.9")
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("Sun distance (au)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(paths[2], dpi=120)
    plt.close(fig)
    return paths


def replay_figure(plan, result, path: Path) -> Path:
    """The replayed trajectory over the plan's nominal one, and their distance along the way."""
    nt, ns = plan.nominal()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    au = 1.495978707e11
    axes[0].plot(ns[0] / au, ns[1] / au, "o", ms=3, color="tab:blue", label="plan nodes (collocation)")
    xs = result.dense_states if result.dense_states is not None else result.states
    axes[0].plot(xs[0] / au, xs[1] / au, "-", color="tab:red", lw=1, label=f"replay ({result.integrator})")
    axes[0].plot(0, 0, "o", color="gold", ms=9)
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x (au)")
    axes[0].set_ylabel("y (au)")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"{plan.problem}: replayed miss {result.miss_position_km:.1f} km, {result.miss_velocity_m_s:.3f} m/s")
    common = [(t, i) for i, t in enumerate(result.times_s)]
    dist = []
    for t, i in common:
        j = int(np.argmin(np.abs(nt - t)))
        if abs(nt[j] - t) < 1e-6 * max(1.0, t):
            dist.append((t / 86400.0, np.linalg.norm(result.states[:3, i] - ns[:3, j]) / 1e3))
    if dist:
        d = np.array(dist)
        axes[1].semilogy(d[:, 0], np.maximum(d[:, 1], 1e-6), "o-", ms=3)
    for a, b in plan.coast_arcs_days:
        axes[1].axvspan(a, b, color="0.9")
    axes[1].set_xlabel("time from departure (days)")
    axes[1].set_ylabel("replay - plan (km)")
    axes[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def ensemble_figure(result, path: Path) -> Path:
    """Closest approaches in the (distance, relative speed) plane with the escape-speed slopes (T&J 2009 Fig. 11)."""
    from esail_opt.nav.montecarlo import MARS_GM_M3_S2, MARS_RADIUS_M

    d = np.array(result.members["distance_km"])
    v = np.array(result.members["relative_speed_m_s"])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.loglog(d / (MARS_RADIUS_M / 1e3), np.maximum(v, 1e-3), "d", color="tab:red", ms=4, label=f"{result.mode}, V0 = {result.max_voltage_kv:g} kV")
    x = np.logspace(-0.5, 5, 100)
    for frac, style in ((1.0, "-"), (0.1, "--"), (0.01, "-."), (0.001, ":")):
        ax.loglog(x, frac * np.sqrt(2 * MARS_GM_M3_S2 / (x * MARS_RADIUS_M)), style, color="k", lw=0.8)
    ax.axvline(1.0, color="k", lw=1.5)
    ax.set_xlabel("distance to Mars (Mars radii)")
    ax.set_ylabel("relative speed (m/s)")
    ax.set_title(f"closest approach, {result.runs} spacecraft")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
