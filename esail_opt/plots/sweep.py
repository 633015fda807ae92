"""Figures of a sweep: t_f against the swept key (1-D), a contour map (2-D), a launch-window map (dates)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from esail_opt.plots.style import save_figure

_LABELS = {
    "sail.characteristic_acceleration_mm_s2": "characteristic acceleration a_c (mm/s$^2$)",
    "sail.max_cone_angle_deg": "cone (or pitch) limit (deg)",
    "arrival.radius_au": "arrival orbit radius (au)",
    "departure.date": "departure date",
}


def _label(key: str) -> str:
    return _LABELS.get(key, key)


def _dates(values) -> np.ndarray:
    return np.array(values, dtype="datetime64[D]")


def build_sweep_figure(result) -> Figure:
    """t_f against the key (1-D; failed points marked), or its contour map over two keys (2-D)."""
    rows = result.rows
    tf = np.array([r["tf_days"] if r["verified"] else np.nan for r in rows], dtype=float)
    if len(result.axes) == 1:
        axis = result.axes[0]
        x = _dates(axis.values) if axis.is_date else np.array(axis.values, dtype=float)
        fig, ax = plt.subplots(figsize=(7.5, 4.2))
        ax.plot(x, tf, "o-", color="tab:red", ms=4, label="verified optimum")
        bad = ~np.isfinite(tf)
        if bad.any():
            y = np.nanmin(tf) if np.isfinite(tf).any() else 0.0
            ax.plot(x[bad], np.full(bad.sum(), y), "x", color="k", ms=7, label="failed point (see the table)")
        ax.set_xlabel(_label(axis.key))
        ax.set_ylabel("minimum transfer time t$_f$ (days)")
        ax.set_title(
            f"{result.problem}: t$_f$ against {axis.key} ({int(np.isfinite(tf).sum())} of {len(rows)} verified)"
        )
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        if axis.is_date:
            fig.autofmt_xdate()
        fig.tight_layout()
        return fig
    a, b = result.axes
    grid = tf.reshape(len(a.values), len(b.values))
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    xb = np.array(b.values, dtype=float)
    ya = np.array(a.values, dtype=float)
    cs = ax.contourf(xb, ya, grid, levels=14, cmap="viridis")
    lines = ax.contour(xb, ya, grid, levels=np.asarray(cs.levels)[::2], colors="k", linewidths=0.6)
    ax.clabel(lines, fmt="%.0f d", fontsize=7)
    bad = ~np.isfinite(grid)
    if bad.any():
        jj, ii = np.meshgrid(xb, ya)
        ax.plot(jj[bad], ii[bad], "x", color="r", ms=6, label="failed point")
        ax.legend(fontsize=8, loc="upper right")
    fig.colorbar(cs, ax=ax, label="minimum transfer time t$_f$ (days)")
    ax.set_xlabel(_label(b.key))
    ax.set_ylabel(_label(a.key))
    ax.set_title(f"{result.problem}: t$_f$ over {a.key} and {b.key}")
    fig.tight_layout()
    return fig


def build_launch_window_figure(result) -> Figure:
    """A launch-window map of a departure-date sweep: arrival date against departure date, coloured by t_f."""
    rows = [r for r in result.rows if r["verified"] and r.get("departure_date")]
    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    if rows:
        dep = _dates([r["departure_date"] for r in rows])
        arr = _dates([r["arrival_date"] for r in rows])
        tf = np.array([r["tf_days"] for r in rows])
        sc = ax.scatter(dep, arr, c=tf, cmap="viridis_r", s=36, edgecolor="k", linewidth=0.4)
        fig.colorbar(sc, ax=ax, label="time of flight t$_f$ (days)")
        best = rows.index(result.summary()["best"])  # the one best the command line prints too
        ax.plot(
            dep[best],
            arr[best],
            "*",
            ms=16,
            color="tab:red",
            markeredgecolor="k",
            label=f"best: depart {rows[best]['departure_date']}, t$_f$ = {tf[best]:.1f} d",
        )
        for days in (300, 500, 700):
            ax.plot(dep, dep + np.timedelta64(days, "D"), ":", color="0.6", lw=0.8)
            ax.annotate(f"{days} d", (dep[-1], dep[-1] + np.timedelta64(days, "D")), fontsize=7, color="0.4")
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlabel("departure date")
    ax.set_ylabel("arrival date (minimum-time rendezvous)")
    ax.set_title(f"{result.problem}: launch window (dotted: constant time of flight)")
    ax.grid(alpha=0.3)
    fig.autofmt_xdate()
    fig.tight_layout()
    return fig


def sweep_figures(result, out_dir: Path) -> list[Path]:
    """Write the sweep's figures: sweep.png, and launch_window.png for a departure-date sweep."""
    out_dir = Path(out_dir)
    paths = [save_figure(build_sweep_figure(result), out_dir / "sweep.png")]
    if len(result.axes) == 1 and result.axes[0].key == "departure.date":
        paths.append(save_figure(build_launch_window_figure(result), out_dir / "launch_window.png"))
    return paths
