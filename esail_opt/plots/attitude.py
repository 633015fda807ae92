"""Figures of the spinning sail: attitude history (Bassetto et al. 2019, Figs. 4-5), heliostationary control."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from esail_opt.units import YEAR_S


def attitude_figures(hist, out: Path) -> list[Path]:
    """Bassetto Figs. 4-5: pitch, k_x, k_y and the thrust components against time."""
    out.mkdir(parents=True, exist_ok=True)
    fig4, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axes[0].plot(hist.time_s, hist.pitch_deg)
    axes[0].set_ylabel("pitch alpha_n (deg)")
    axes[1].plot(hist.time_s, hist.spin_axis_inertial[0])
    axes[1].set_ylabel("k_x")
    axes[2].plot(hist.time_s, hist.spin_axis_inertial[1])
    axes[2].set_ylabel("k_y")
    axes[2].set_xlabel("time (s)")
    fig4.suptitle("Attitude of the spinning E-sail (Bassetto et al. 2019, Fig. 4)")
    fig5, axes5 = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for ax, row, name in zip(axes5, hist.thrust_inertial_n, ("F_x", "F_y", "F_z")):
        ax.plot(hist.time_s, row)
        ax.set_ylabel(f"{name} (N)")
    axes5[2].set_xlabel("time (s)")
    fig5.suptitle("Thrust in the inertial frame (Bassetto et al. 2019, Fig. 5)")
    paths = [out / "attitude_fig4.png", out / "attitude_fig5.png"]
    for fig, path in zip((fig4, fig5), paths):
        for ax in fig.axes:
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return paths


def heliostationary_figure(hist, out: Path) -> Path:
    """Radial error and tether voltage against time under voltage control (Bassetto et al. 2019)."""
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    years = hist.time_s / YEAR_S
    axes[0].plot(years, hist.nu)
    axes[0].set_ylabel("radial error nu")
    axes[1].plot(years, hist.voltage_v / 1e3)
    axes[1].set_ylabel("tether voltage (kV)")
    axes[1].set_xlabel("time (years)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Heliostationary E-sail under voltage control (Bassetto et al. 2019)")
    fig.tight_layout()
    path = out / "heliostationary.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
