"""Figures of the physics layer: acceleration in the design wind (T&J 2009 Fig. 4), coned-sail vectoring."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from esail_opt.physics import coned_sail as cs
from esail_opt.physics.baseline import BASELINE_VOLTAGES_V, DESIGN_ACCELERATION_M_S2, DESIGN_WIND, baseline_design
from esail_opt.plots.style import (
    save_figure,
)


def build_acceleration_profiles() -> Figure:
    """Figure of the acceleration versus density, speed and electron temperature (T&J 2009, Fig. 4).

    Returns
    -------
    Figure
        Three panels sharing the acceleration axis; one curve per maximum tether voltage V0, each
        sail sized (payload fraction eta) for the design acceleration in the design wind.
    """
    w = DESIGN_WIND
    density = np.linspace(0.5e6, 20e6, 300)
    speed = np.linspace(250e3, 850e3, 300)
    temperature = np.linspace(2.0, 30.0, 300)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.4), sharey=True)
    for v0 in BASELINE_VOLTAGES_V:
        d = baseline_design(v0)
        label = rf"$V_0$ = {v0 / 1e3:.0f} kV ($\eta$ = {d.payload_fraction:.3f})"
        axes[0].plot(
            density / 1e6, 1e3 * d.acceleration_m_s2(density, w.speed_m_s, w.electron_temperature_ev), label=label
        )
        axes[1].plot(speed / 1e3, 1e3 * d.acceleration_m_s2(w.density_m3, speed, w.electron_temperature_ev))
        axes[2].plot(temperature, 1e3 * d.acceleration_m_s2(w.density_m3, w.speed_m_s, temperature))
    refs = (w.density_m3 / 1e6, w.speed_m_s / 1e3, w.electron_temperature_ev)
    names = (r"solar wind density $n$ (cm$^{-3}$)", r"solar wind speed $v$ (km/s)", r"electron temperature $T_e$ (eV)")
    ref_labels = (f"design {refs[0]:g} cm$^{{-3}}$", f"design {refs[1]:g} km/s", f"design {refs[2]:g} eV")
    for ax, ref, xl, rl in zip(axes, refs, names, ref_labels):
        ax.axvline(ref, ls="--", color="0.5")
        ax.text(ref, 0.97, " " + rl, transform=ax.get_xaxis_transform(), ha="left", va="top", fontsize=8, color="0.35")
        ax.set_xlabel(xl)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"acceleration (mm/s$^2$)")
    handles, labels = axes[0].get_legend_handles_labels()
    axes[2].legend(
        handles,
        labels,
        fontsize=8,
        title="max tether voltage (payload fraction)",
        title_fontsize=8,
        loc="upper left",
        bbox_to_anchor=(0.0, 0.9),
    )
    fig.suptitle(
        "E-sail acceleration in the solar wind, one wind parameter varied at a time (Toivanen & Janhunen 2009, Fig. 4)"
    )
    fig.text(
        0.5,
        0.015,
        rf"Each sail is sized for {DESIGN_ACCELERATION_M_S2 * 1e3:g} mm/s$^2$ in the design wind (dashed lines). "
        r"$\eta$ = payload fraction $m_{pay}/m$ of T&J 2009 Eq. (2): the payload that the tether and power-unit "
        r"mass for $V_0$ leave.",
        ha="center",
        fontsize=8.5,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def acceleration_profiles(path: Path) -> Path:
    """Write :func:`build_acceleration_profiles` to ``path`` and return it."""
    return save_figure(build_acceleration_profiles(), path)


def build_thrust_vectoring(k_values: tuple = (0.0, 0.1, 0.2, 0.3)) -> Figure:
    """Figure of the thrust angle and transverse thrust versus sail angle (T&J 2017 Eqs. 42-44).

    Parameters
    ----------
    k_values
        Coning parameters k of T&J 2017 Eq. (22); k = 0 is the flat sail.

    Returns
    -------
    Figure
        Two panels: thrust angle psi and normalized transverse thrust against the sail angle alpha.
    """
    alpha = np.radians(np.linspace(0.0, 85.0, 400))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for k in k_values:
        u_s = -k * np.cos(alpha)
        _, transverse = cs.radial_transverse_thrust(alpha, u_s)
        label = f"k = {k:.1f}" + (" (flat sail)" if k == 0 else "")
        axes[0].plot(np.degrees(alpha), np.degrees(cs.thrust_angle_rad(alpha, u_s)), label=label)
        axes[1].plot(np.degrees(alpha), transverse, label=label)
    axes[0].set_ylabel(r"thrust angle $\psi$ from the Sun line (deg)")
    axes[1].set_ylabel(r"transverse thrust / ($N \xi L v$)  (dimensionless)")
    for ax in axes:
        ax.set_xlabel(r"sail angle $\alpha$: spin axis from the Sun line (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, title="coning parameter", title_fontsize=8)
    axes[0].set_title("direction of thrust", fontsize=10)
    axes[1].set_title("transverse (orbit-changing) thrust", fontsize=10)
    fig.suptitle("Thrust vectoring of the torque-free coned E-sail (Toivanen & Janhunen 2017)")
    fig.text(
        0.5,
        0.015,
        r"$k = 2\xi v\,/\,((m_{mt} + 2 m_{ru})\,\omega^2)$: coning parameter of T&J 2017 Eq. (22), the ratio of the "
        r"E-sail force to the centrifugal force ($\xi v$: thrust per unit tether length, $m_{mt}$: main tether mass, "
        "\n"
        r"$m_{ru}$: remote unit mass, $\omega$: spin rate). $N$ tethers of length $L$, solar wind speed $v$; "
        r"root coning tangent $u_s = -k\cos\alpha$.",
        ha="center",
        fontsize=8.5,
    )
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def thrust_vectoring(path: Path) -> Path:
    """Write :func:`build_thrust_vectoring` to ``path`` and return it."""
    return save_figure(build_thrust_vectoring(), path)


def physics_figures(out_dir: Path) -> list[Path]:
    """Write the physics-layer figures into ``out_dir`` and return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        acceleration_profiles(out_dir / "acceleration_profiles.png"),
        thrust_vectoring(out_dir / "thrust_vectoring.png"),
    ]
