"""Shared styles and helpers of the figures: colours, labels, legends, coast shading, flight arrows.

Thrust arcs red and solid, coast arcs grey and dashed, coast intervals shaded light grey with a
"coast arc" legend patch, departure blue, arrival orange; times in days from departure, distances
in au (heliocentric) or km (deviations), speeds in m/s.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from esail_opt.io_atomic import write_bytes_atomic
from esail_opt.units import AU_M, DAY_S

THRUST_COLOR = "tab:red"
COAST_COLOR = "tab:gray"
COAST_SHADE = "0.9"
DEPARTURE_COLOR = "tab:blue"
ARRIVAL_COLOR = "tab:orange"
SUN_COLOR = "gold"
THRUST_STYLE: dict[str, Any] = dict(color=THRUST_COLOR, ls="-", lw=1.8)
COAST_STYLE: dict[str, Any] = dict(color=COAST_COLOR, ls="--", lw=1.5)
DPI = 120
THRUST_LABEL = "thrust arc (sail on)"
COAST_LABEL = "coast arc (sail off)"


def save_figure(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` atomically and close it.

    The figure is rendered in memory (in the format of the file's suffix, PNG without one), written
    to a uniquely named temporary file beside ``path`` and renamed over it
    (:func:`esail_opt.io_atomic.write_bytes_atomic`: mode 0666 less the umask), so an interrupted or
    concurrent save never leaves a half-written figure where a good one was.
    """
    path = Path(path)
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=path.suffix[1:].lower() or "png", dpi=DPI)
    finally:
        plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())


def coast_patch() -> Patch:
    """The legend patch that explains the shaded coast intervals."""
    return Patch(facecolor=COAST_SHADE, edgecolor="0.7", label="coast arc")


def shade_coasts(ax, arcs_days) -> None:
    for a, b in arcs_days:
        ax.axvspan(a, b, color=COAST_SHADE, zorder=0)


def unique_legend(ax, extra: list | None = None, **kwargs):
    """A legend with one entry per label (the first handle of each), plus ``extra`` handles."""
    handles, labels = ax.get_legend_handles_labels()
    seen: dict = {}
    for h, lab in zip(handles, labels):
        if not lab.startswith("_"):
            seen.setdefault(lab, h)
    for h in extra or []:
        seen.setdefault(h.get_label(), h)
    return ax.legend(list(seen.values()), list(seen.keys()), **kwargs)


def endpoint_orbit(problem, role: str, jd: float) -> tuple[str, np.ndarray | None]:
    """Label and ecliptic (x, y) points (au) of the orbit an endpoint lies on (None: no orbit).

    The endpoint says where it lies (:mod:`esail_opt.ocp.endpoints`): at a Sun distance (a circle), or
    on an orbit at ``jd`` (its elements), or neither.
    """
    ep = problem.endpoint(role)
    ring = np.linspace(0.0, 2.0 * np.pi, 361)
    r = ep.radius_au()
    if r is not None:
        return ep.label(), np.vstack([r * np.cos(ring), r * np.sin(ring)])
    el = ep.elements_at(jd)
    if el is not None:
        days = el.period_s / DAY_S
        pts = np.column_stack([el.state(jd + d)[0][:2] for d in np.linspace(0.0, days, 361)]) / AU_M
        return f"{ep.label()} orbit (a = {el.semi_major_axis_m / AU_M:.3f} au)", pts
    return "", None


def event_label(what: str, day: float, jd: float | None) -> str:
    from esail_opt.astro.ephemeris import iso_from_jd

    return f"{what}: day {day:.1f}" + (f", {iso_from_jd(jd)[:10]}" if jd is not None else "")


def flight_arrows(ax, xy: np.ndarray, kinds: list[str], count: int = 7) -> None:
    """Arrows along a path ``xy`` (2, n) in the direction of flight; ``kinds`` per point."""
    seg = np.linalg.norm(np.diff(xy, axis=1), axis=0)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return
    for f in (np.arange(count) + 0.5) / count:
        i = int(np.clip(np.searchsorted(s, f * s[-1]) - 1, 0, xy.shape[1] - 2))
        j = i + 1
        while j < xy.shape[1] - 1 and np.linalg.norm(xy[:, j] - xy[:, i]) < 1e-9:
            j += 1
        color = COAST_COLOR if kinds[i] == "coast" else THRUST_COLOR
        ax.annotate(
            "",
            xy=xy[:, j],
            xytext=xy[:, i],
            arrowprops=dict(arrowstyle="-|>", color=color, lw=0, mutation_scale=16, shrinkA=0, shrinkB=0),
        )


def arrow_handle() -> Line2D:
    return Line2D([], [], ls="none", marker=r"$\rightarrow$", ms=14, color="k", label="direction of flight")
