"""Figures of flown plans: a replay against its plan, and an ensemble's closest approaches (T&J 2009 Fig. 11)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from esail_opt.plots.style import (
    ARRIVAL_COLOR,
    DEPARTURE_COLOR,
    SUN_COLOR,
    THRUST_COLOR,
    coast_patch,
    save_figure,
    shade_coasts,
    unique_legend,
)
from esail_opt.units import AU_M, DAY_S


def _target_text(target: dict) -> str:
    from esail_opt.nav.target import target_class

    return target_class(target).target_text(target)


def replay_deviation(plan, result) -> tuple[np.ndarray, np.ndarray]:
    """Times (days) and distances (km) of the replay from the plan's nodes at their common times."""
    nt, ns = plan.nominal()
    out = []
    for i, t in enumerate(result.times_s):
        j = int(np.argmin(np.abs(nt - t)))
        if abs(nt[j] - t) < 1e-6 * max(1.0, t):
            out.append((t / DAY_S, np.linalg.norm(result.states[:3, i] - ns[:3, j]) / 1e3))
    d = np.array(out).reshape(-1, 2)
    return d[:, 0], d[:, 1]


def build_replay_figure(plan, result) -> Figure:
    """The replayed trajectory over the plan's nodes, the deviation along the way and the arrival miss.

    Parameters
    ----------
    plan
        The :class:`~esail_opt.nav.plan.NavigationPlan` that was replayed.
    result
        Its :class:`~esail_opt.nav.propagate.ReplayResult`.

    Returns
    -------
    Figure
        Left: the paths (au). Right: the distance of the replay from the plan's collocation nodes
        (km, log scale) and the arrival miss (replayed final state minus the target state) at t_f.
    """
    nt, ns = plan.nominal()
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw=dict(width_ratios=(1, 1.25)))
    ax = axes[0]
    ax.plot(ns[0] / AU_M, ns[1] / AU_M, "o", ms=3, color="tab:blue", label="plan nodes (collocation)")
    xs = result.dense_states if result.dense_states is not None else result.states
    ax.plot(xs[0] / AU_M, xs[1] / AU_M, "-", color=THRUST_COLOR, lw=1, label=f"replay ({result.integrator})")
    ax.plot(0, 0, "o", color=SUN_COLOR, mec="darkorange", ms=10, ls="none", label="Sun")
    ax.plot(
        ns[0, 0] / AU_M,
        ns[1, 0] / AU_M,
        "o",
        color=DEPARTURE_COLOR,
        mec="k",
        ms=8,
        ls="none",
        label="departure (day 0)",
    )
    ax.plot(
        result.states[0, -1] / AU_M,
        result.states[1, -1] / AU_M,
        "s",
        color=ARRIVAL_COLOR,
        mec="k",
        ms=8,
        ls="none",
        label=f"arrival (day {result.tf_days:.1f})",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (au)")
    ax.set_ylabel("y (au)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3)
    ax.set_title(f"{plan.problem}: replay of the plan", fontsize=10)

    ax = axes[1]
    t, dist = replay_deviation(plan, result)
    keep = dist > 0  # the common start is exactly zero
    ax.semilogy(
        t[keep],
        dist[keep],
        "o-",
        ms=3,
        color="tab:blue",
        label="deviation along the way:\n|replayed position - plan node position|",
    )
    miss = max(result.miss_position_km, 1e-6)
    ax.semilogy(
        [result.tf_days],
        [miss],
        "*",
        ms=15,
        color=ARRIVAL_COLOR,
        mec="k",
        ls="none",
        label=f"arrival miss at $t_f$: |replayed final state - target|\n= {result.miss_position_km:.1f} km",
    )
    shade_coasts(ax, plan.coast_arcs_days)
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("distance (km)")
    ax.set_title("deviation from the plan's nodes vs arrival miss", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    text = (
        f"arrival miss (replayed final state - target state):\n"
        f"  position {result.miss_position_km:.1f} km, velocity {result.miss_velocity_m_s:.3f} m/s\n"
        f"largest deviation from the plan's nodes: {result.max_deviation_km:.1f} km\n"
        f"{_target_text(plan.target)}"
    )
    ax.text(
        0.98,
        0.03,
        text,
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=7.5,
        family="monospace",
        bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.6", alpha=0.9),
    )
    unique_legend(ax, [coast_patch()] if plan.coast_arcs_days else [], loc="upper left", fontsize=7.5)
    lo = min(float(dist[keep].min()) if keep.any() else miss, miss)
    hi = max(float(dist.max()) if dist.size else miss, miss)
    ax.set_ylim(lo / 30.0, hi * 100.0)
    fig.suptitle(f"Replay of {plan.problem} with an integrator independent of the collocation")
    fig.tight_layout()
    return fig


def replay_figure(plan, result, path: Path) -> Path:
    """Write :func:`build_replay_figure` to ``path`` and return it."""
    return save_figure(build_replay_figure(plan, result), path)


# --- ensembles -----------------------------------------------------------------------------------

CLASS_LINES = (
    (1.0, "-", "A | B"),
    (0.1, "--", "B | C"),
    (0.01, "-.", "C | D"),
    (0.001, (0, (3, 1, 1, 1, 1, 1)), "D | E"),
)
CLASS_RANGES = {
    "A": "ratio >= 1",
    "B": "0.1 - 1",
    "C": "0.01 - 0.1",
    "D": "0.001 - 0.01",
    "E": "< 0.001",
    "F": "speed < 1 m/s",
}


ENSEMBLE_LAYOUT = {"left": 0.08, "right": 0.71, "bottom": 0.10, "top": 0.93}  # the legend and classes at the right


def build_ensemble_figure(result) -> Figure:
    """Closest approaches in the (distance, relative speed) plane with T&J 2009 Table 2's classes.

    Parameters
    ----------
    result
        An :class:`~esail_opt.nav.montecarlo.EnsembleResult`.

    Returns
    -------
    Figure
        Log-log axes (target radii, m/s) with the lines v = f v_esc(d) for f = 1, 0.1, 0.01, 0.001
        (a target with a mass), the 1 m/s line, the target's surface (or the radius arrivals are
        counted in), the class letters A-F and their counts.
    """
    body = result.target
    name, gm, radius_m = body.name, body.gm_m3_s2, body.radius_m
    r_km = radius_m / 1e3
    d = np.array(result.members["distance_km"]) / r_km
    v = np.array(result.members["relative_speed_m_s"])
    fig, ax = plt.subplots(figsize=(10, 5.6))
    # the paper's span, widened to every spacecraft (closed-loop arrivals lie well inside 1 target radius)
    positive = d[d > 0]
    x_low = min(10**-0.5, 10 ** np.floor(np.log10(positive.min()) - 0.3)) if positive.size else 10**-0.5
    x = np.logspace(np.log10(x_low), 5, 100)

    def v_esc(xx):
        return np.sqrt(2 * gm / (np.asarray(xx) * radius_m))

    slow = v[v > 0]
    y_low, y_high = (min(3e-3, 10 ** np.floor(np.log10(slow.min()) - 0.3)) if slow.size else 3e-3), 3e4
    ax.axhspan(y_low, 1.0, facecolor="tab:green", alpha=0.07, zorder=0)
    for frac, style, between in CLASS_LINES if gm > 0 else ():  # no escape speed without a mass: no class lines
        line = "v = v_esc" if frac == 1 else f"v = {frac:g} v_esc"
        ax.loglog(x, frac * v_esc(x), ls=style, color="k", lw=0.9, label=f"{line}  ({between})")
    ax.axhline(1.0, color="tab:green", lw=1.2, label="v = 1 m/s  (F below)")
    surface = f"{name} surface (1 {name} radius = {r_km:,.0f} km)" if gm > 0 else f"arrival radius ({r_km:,.0f} km)"
    ax.axvline(1.0, color="k", lw=2.0, label=surface)
    ax.loglog(
        d,
        np.maximum(v, y_low * 1.5),
        "d",
        color=THRUST_COLOR,
        mec="k",
        mew=0.4,
        ms=5,
        ls="none",
        label=f"spacecraft ({result.mode} navigation, V0 = {result.max_voltage_kv:g} kV)",
    )
    # class letters in the middle of their bands, far right (clear of the usual cloud of points)
    xl = 10**3.3
    box = dict(boxstyle="circle,pad=0.25", facecolor="white", edgecolor="0.4")
    for letter, frac in zip("ABCDE", (10**0.5, 10**-0.5, 10**-1.5, 10**-2.5, 10**-3.5)) if gm > 0 else ():
        ax.text(xl, frac * v_esc(xl), letter, ha="center", va="center", fontsize=11, fontweight="bold", bbox=box)
    ax.text(
        x_low * 10**0.25,
        0.3,
        "F",
        ha="center",
        va="center",
        fontsize=11,
        fontweight="bold",
        color="tab:green",
        bbox=dict(box, edgecolor="tab:green"),
    )
    ax.set_xlim(x_low, 1e5)
    ax.set_ylim(y_low, y_high)
    unit = f"{name} radii" if gm > 0 else "arrival radii"
    ax.set_xlabel(f"distance to {name} at closest approach ({unit} of {r_km:,.0f} km)")
    ax.set_ylabel(f"speed relative to {name} (m/s)")
    ax.set_title(
        f"Closest approach to {name}, {result.runs} spacecraft (cf. Toivanen & Janhunen 2009, Fig. 11)", fontsize=10.5
    )
    ax.grid(alpha=0.25, which="both")
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    counts = result.classes
    rows = "\n".join(
        f"  {c}  {CLASS_RANGES[c]:<14} {'n/a' if counts.get(c) is None else counts[c]:>4}" for c in "ABCDEF"
    )
    text = f"classes (T&J 2009 Table 2)\nby v / v_esc at closest approach:\n{rows}\n(F counts across A-E)"
    ax.text(
        1.02,
        0.0,
        text,
        transform=ax.transAxes,
        ha="left",
        va="bottom",
        fontsize=8,
        family="monospace",
        bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.6"),
    )
    fig.subplots_adjust(**ENSEMBLE_LAYOUT)  # a fixed layout: tight_layout measured every text, as long as the flights
    return fig


def ensemble_figure(result, path: Path) -> Path:
    """Write :func:`build_ensemble_figure` to ``path`` and return it."""
    return save_figure(build_ensemble_figure(result), path)
