"""Figures written to files: physics maps, solutions, replays, ensembles.

Every figure has a ``build_*`` function that returns the matplotlib Figure (for notebooks and
tests) and a file-writing function (the names the CLI calls) that saves and closes it. The same
styles are used everywhere: thrust arcs red and solid, coast arcs grey and dashed, coast intervals
shaded light grey with a "coast arc" legend patch, departure blue, arrival orange, times in days
from departure, distances in au (heliocentric) or km (deviations), speeds in m/s.

The backend is left to matplotlib (Agg on a machine without a screen; the CLI selects Agg itself),
so that importing this module in a notebook keeps inline figures working.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from esail_opt.physics.baseline import BASELINE_VOLTAGES_V, DESIGN_ACCELERATION_M_S2, DESIGN_WIND, baseline_design
from esail_opt.physics import coned_sail as cs
from esail_opt.units import AU_M, DAY_S

THRUST_COLOR = "tab:red"
COAST_COLOR = "tab:gray"
COAST_SHADE = "0.9"
DEPARTURE_COLOR = "tab:blue"
ARRIVAL_COLOR = "tab:orange"
SUN_COLOR = "gold"
THRUST_STYLE = dict(color=THRUST_COLOR, ls="-", lw=1.8)
COAST_STYLE = dict(color=COAST_COLOR, ls="--", lw=1.5)
DPI = 120
THRUST_LABEL = "thrust arc (sail on)"
COAST_LABEL = "coast arc (sail off)"


# --- shared helpers ------------------------------------------------------------------------------

def _save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _coast_patch() -> Patch:
    """The legend patch that explains the shaded coast intervals."""
    return Patch(facecolor=COAST_SHADE, edgecolor="0.7", label="coast arc")


def _shade_coasts(ax, arcs_days) -> None:
    for a, b in arcs_days:
        ax.axvspan(a, b, color=COAST_SHADE, zorder=0)


def _unique_legend(ax, extra: list | None = None, **kwargs):
    """A legend with one entry per label (the first handle of each), plus ``extra`` handles."""
    handles, labels = ax.get_legend_handles_labels()
    seen: dict = {}
    for h, lab in zip(handles, labels):
        if not lab.startswith("_"):
            seen.setdefault(lab, h)
    for h in extra or []:
        seen.setdefault(h.get_label(), h)
    return ax.legend(list(seen.values()), list(seen.keys()), **kwargs)


def _planet_for_radius(radius_au: float) -> str | None:
    """The planet whose mean semi-major axis is within 1 % of ``radius_au`` (None if none is)."""
    from esail_opt.astro.ephemeris import PLANETS, planet_mean_elements, J2000_JD

    for name in PLANETS:
        a_au = planet_mean_elements(name, J2000_JD)[0] / AU_M
        if abs(a_au - radius_au) < 0.01 * a_au:
            return name.capitalize()
    return None


def _endpoint_orbit(problem, spec, jd: float) -> tuple[str, np.ndarray | None]:
    """Label and ecliptic (x, y) points (au) of the orbit an endpoint lies on (None: no orbit)."""
    ring = np.linspace(0.0, 2.0 * np.pi, 361)
    if spec.kind in ("circular", "distance"):
        planet = _planet_for_radius(spec.radius_au)
        r = spec.radius_au
        if spec.kind == "distance":
            label = f"Sun distance {r:g} au"
        else:
            label = f"{planet} orbit ({r:g} au)" if planet else f"circular orbit ({r:g} au)"
        return label, np.vstack([r * np.cos(ring), r * np.sin(ring)])
    if spec.kind in ("body", "elements"):
        from esail_opt.ocp.boundary import endpoint_elements, epoch_jd

        el = endpoint_elements(spec, jd if spec.kind == "body" else epoch_jd(problem))
        days = el.period_s / DAY_S
        pts = np.column_stack([el.state(jd + d)[0][:2] for d in np.linspace(0.0, days, 361)]) / AU_M
        name = spec.body.capitalize() if spec.body else "target body"
        return f"{name} orbit (a = {el.semi_major_axis_m / AU_M:.3f} au)", pts
    return "", None


def _has_dates(problem) -> bool:
    """Whether the problem's times refer to calendar dates (planets, small bodies, a given date)."""
    return any(s.kind in ("body", "elements") or s.date for s in (problem.departure, problem.arrival))


def _event_label(what: str, day: float, jd: float | None) -> str:
    from esail_opt.astro.ephemeris import iso_from_jd

    return f"{what}: day {day:.1f}" + (f", {iso_from_jd(jd)[:10]}" if jd is not None else "")


def _flight_arrows(ax, xy: np.ndarray, kinds: list[str], count: int = 7) -> None:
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
        ax.annotate("", xy=xy[:, j], xytext=xy[:, i],
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=0, mutation_scale=16, shrinkA=0, shrinkB=0))


def _arrow_handle() -> Line2D:
    return Line2D([], [], ls="none", marker=r"$\rightarrow$", ms=14, color="k", label="direction of flight")


# --- physics figures -----------------------------------------------------------------------------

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
        axes[0].plot(density / 1e6, 1e3 * d.acceleration_m_s2(density, w.speed_m_s, w.electron_temperature_ev), label=label)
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
    axes[2].legend(handles, labels, fontsize=8, title="max tether voltage (payload fraction)", title_fontsize=8,
                   loc="upper left", bbox_to_anchor=(0.0, 0.9))
    fig.suptitle("E-sail acceleration in the solar wind, one wind parameter varied at a time (Toivanen & Janhunen 2009, Fig. 4)")
    fig.text(0.5, 0.015,
             rf"Each sail is sized for {DESIGN_ACCELERATION_M_S2 * 1e3:g} mm/s$^2$ in the design wind (dashed lines). "
             r"$\eta$ = payload fraction $m_{pay}/m$ of T&J 2009 Eq. (2): the payload that the tether and power-unit "
             r"mass for $V_0$ leave.", ha="center", fontsize=8.5)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return fig


def acceleration_profiles(path: Path) -> Path:
    """Write :func:`build_acceleration_profiles` to ``path`` and return it."""
    return _save(build_acceleration_profiles(), path)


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
    fig.text(0.5, 0.015,
             r"$k = 2\xi v\,/\,((m_{mt} + 2 m_{ru})\,\omega^2)$: coning parameter of T&J 2017 Eq. (22), the ratio of the "
             r"E-sail force to the centrifugal force ($\xi v$: thrust per unit tether length, $m_{mt}$: main tether mass, "
             "\n"
             r"$m_{ru}$: remote unit mass, $\omega$: spin rate). $N$ tethers of length $L$, solar wind speed $v$; "
             r"root coning tangent $u_s = -k\cos\alpha$.", ha="center", fontsize=8.5)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


def thrust_vectoring(path: Path) -> Path:
    """Write :func:`build_thrust_vectoring` to ``path`` and return it."""
    return _save(build_thrust_vectoring(), path)


def physics_figures(out_dir: Path) -> list[Path]:
    """Write the physics-layer figures into ``out_dir`` and return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        acceleration_profiles(out_dir / "acceleration_profiles.png"),
        thrust_vectoring(out_dir / "thrust_vectoring.png"),
    ]


# --- solution figures ----------------------------------------------------------------------------

def build_trajectory_figure(solution) -> Figure:
    """The transfer in the ecliptic plane with the orbits, the Sun, dates and direction of flight.

    Parameters
    ----------
    solution
        A converged :class:`~esail_opt.ocp.solution.Solution`.

    Returns
    -------
    Figure
        One axes (x, y in au); 3-D transfers are shown projected on the ecliptic.
    """
    problem = solution.problem
    dated = _has_dates(problem)
    jd0 = solution.departure_jd
    jd1 = jd0 + solution.tf_days
    fig, ax = plt.subplots(figsize=(9.0, 6.2))
    for spec, jd, color, ls in ((problem.departure, jd0, DEPARTURE_COLOR, ":"), (problem.arrival, jd1, ARRIVAL_COLOR, "-.")):
        label, pts = _endpoint_orbit(problem, spec, jd)
        if pts is not None:
            ax.plot(pts[0], pts[1], color=color, ls=ls, lw=1.0, alpha=0.8, label=label)
    xy, kinds = [], []
    for p in solution.phases:
        x = solution.cartesian(p.states)
        ax.plot(x[0], x[1], **(COAST_STYLE if p.kind == "coast" else THRUST_STYLE),
                label=COAST_LABEL if p.kind == "coast" else THRUST_LABEL)
        xy.append(x[:2])
        kinds.extend([p.kind] * x.shape[1])
    path = np.hstack(xy)
    if problem.arrival.kind == "body":  # where the target planet is when the spacecraft leaves
        from esail_opt.astro.ephemeris import planet_state

        pos = np.asarray(planet_state(problem.arrival.body, jd0)[0]) / AU_M
        ax.plot(pos[0], pos[1], "s", mfc="none", mec=ARRIVAL_COLOR, mew=1.5, ms=8, ls="none",
                label=f"{problem.arrival.body.capitalize()} at departure")
    _flight_arrows(ax, path, kinds)
    ax.plot(0, 0, "o", color=SUN_COLOR, mec="darkorange", ms=12, ls="none", label="Sun")
    ax.plot(*path[:, 0], "o", color=DEPARTURE_COLOR, mec="k", ms=9, ls="none",
            label=_event_label("departure", 0.0, jd0 if dated else None))
    ax.plot(*path[:, -1], "s", color=ARRIVAL_COLOR, mec="k", ms=9, ls="none",
            label=_event_label("arrival", solution.tf_days, jd1 if dated else None))
    for a, b in solution.coast_arcs_days:  # the switching dates, written at the path
        for t in (a, b):
            i = int(np.argmin(np.abs(np.concatenate([ph.state_times_days for ph in solution.phases]) - t)))
            ax.annotate(f"day {t:.0f}", path[:, i], xytext=(6, -10), textcoords="offset points", fontsize=7.5, color=COAST_COLOR)
    _unique_legend(ax, [_arrow_handle()], loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8.5, borderaxespad=0.0)
    ax.set_aspect("equal", adjustable="datalim")
    plane = solution.frame != "planar"
    ax.set_xlabel("x (au, heliocentric ecliptic J2000; the 3-D path projected on the ecliptic)" if plane else "x (au)")
    ax.set_ylabel("y (au)")
    ax.set_title(f"{problem.name}: transfer time $t_f$ = {solution.tf_days:.2f} days")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _control_history(solution, points: int = 800) -> dict:
    """Throttle and attitude angle of a solution over [0, t_f] from the transcription's interpolant.

    The plan's control interpolant (the rule the replay flies, ``esail_opt.nav.controls.controls_at``)
    is evaluated on a dense grid, so the curves cover every thrust arc from its start (the Radau
    points of a mesh segment start after its left end). Should no plan be buildable, the control
    points are used, the first held back to the arc's start and the last to its end.

    Returns
    -------
    dict
        ``arcs``: list of (kind, t_days, throttle, angle_deg); ``points``: (t_days, throttle,
        angle_deg) at the control points of the thrust arcs; ``source``: "interpolant" or "points".
    """
    cone = solution.law == "cone"
    n_att = 2 if solution.frame == "planar" else 3

    def quantities(u: np.ndarray, has_throttle: bool):
        att = u[:n_att]
        norm = np.linalg.norm(att, axis=0)
        if cone:
            throttle = norm
        elif has_throttle and u.shape[0] > n_att:
            throttle = u[n_att]
        else:
            throttle = np.ones(u.shape[1])
        angle = np.degrees(np.arctan2(np.linalg.norm(att[1:], axis=0), att[0]))
        angle = np.where(norm > 1e-6, angle, np.nan)
        return np.clip(throttle, 0.0, None), angle

    pts_t, pts_thr, pts_ang = [], [], []
    for p in solution.phases:
        if p.kind == "thrust":
            thr, ang = quantities(np.asarray(p.controls, dtype=float), True)
            pts_t.append(p.control_times_days)
            pts_thr.append(thr)
            pts_ang.append(ang)
    arcs = []
    try:
        from esail_opt.nav.controls import controls_at
        from esail_opt.nav.plan import plan_from_solution

        plan = plan_from_solution(solution)
        has_throttle = "throttle" in plan.control_layout
        span = max(plan.t_end_s, 1.0)
        for seg in plan.segments:
            n = max(2, int(points * seg.duration_s / span))
            t_s = np.linspace(seg.t_start_s, seg.t_end_s, n)
            if seg.kind == "coast":
                arcs.append(("coast", t_s / DAY_S, np.zeros(n), np.full(n, np.nan)))
                continue
            # just inside the arc, so that a neighbouring coast does not take the end points
            t_in = np.clip(t_s, seg.t_start_s + 1e-6 * seg.duration_s, seg.t_end_s - 1e-6 * seg.duration_s)
            u, _ = controls_at(plan, t_in)
            arcs.append(("thrust", t_s / DAY_S, *quantities(u, has_throttle)))
        source = "interpolant"
    except Exception:  # noqa: BLE001 - any failure to build a plan falls back to the raw points
        k = 0
        for p in solution.phases:
            if p.kind == "coast":
                arcs.append(("coast", np.array([p.t_start_days, p.t_end_days]), np.zeros(2), np.full(2, np.nan)))
                continue
            t = np.concatenate([[p.t_start_days], pts_t[k], [p.t_end_days]])
            thr = np.concatenate([pts_thr[k][:1], pts_thr[k], pts_thr[k][-1:]])
            ang = np.concatenate([pts_ang[k][:1], pts_ang[k], pts_ang[k][-1:]])
            arcs.append(("thrust", t, thr, ang))
            k += 1
        source = "points"
    cat = (lambda xs: np.concatenate(xs)) if pts_t else (lambda xs: np.zeros(0))
    return {"arcs": arcs, "points": (cat(pts_t), cat(pts_thr), cat(pts_ang)), "source": source}


def build_controls_figure(solution) -> Figure:
    """Throttle and attitude angle over the whole flight, the cone bound and the coast arcs.

    Parameters
    ----------
    solution
        A converged :class:`~esail_opt.ocp.solution.Solution`.

    Returns
    -------
    Figure
        Two panels over 0..t_f: throttle, and the angle (cone law: the thrust cone angle from the
        Sun-spacecraft line; sail laws: the sail pitch, the sail normal from that line).
    """
    hist = _control_history(solution)
    cone = solution.law == "cone"
    bound = float(solution.problem.sail.max_cone_angle_deg)
    fig, axes = plt.subplots(2, 1, figsize=(9.5, 6.0), sharex=True)
    curve = "interpolant (as flown)" if hist["source"] == "interpolant" else "control points, first held to the arc start"
    for kind, t, thr, ang in hist["arcs"]:
        if kind == "coast":
            axes[0].plot(t, thr, **COAST_STYLE, label=COAST_LABEL + ": throttle 0")
            continue
        axes[0].plot(t, thr, **THRUST_STYLE, label=f"throttle, {curve}")
        axes[1].plot(t, ang, color="tab:blue", lw=3.0, label=f"angle, {curve}")
    pt, pthr, pang = hist["points"]
    name = "Radau" if solution.transcription == "radau" else "Hermite-Simpson"
    axes[0].plot(pt, pthr, "o", color="k", ms=2.0, label=f"{name} control points", zorder=3)
    axes[1].plot(pt, pang, "o", color="k", ms=2.0, label=f"{name} control points", zorder=3)
    axes[1].axhline(bound, color="k", ls=(0, (5, 3)), lw=1.0, label=f"cone bound ({bound:g} deg)", zorder=4)
    if cone:
        axes[0].set_ylabel("throttle |w|\n(thrust / available thrust)")
        axes[1].set_ylabel("thrust cone angle\nfrom the Sun line (deg)")
        axes[1].set_title("cone angle: angle between the thrust vector and the Sun-spacecraft line", fontsize=9)
    else:
        axes[0].set_ylabel("throttle\n(thrust / available thrust)")
        axes[1].set_ylabel("sail pitch angle (deg)")
        axes[1].set_title("pitch: angle between the sail normal and the Sun-spacecraft line", fontsize=9)
    axes[0].set_ylim(-0.05, 1.15)
    axes[0].set_title("throttle: 1 = full thrust, 0 = sail off", fontsize=9)
    axes[1].ticklabel_format(useOffset=False)
    top = max(bound * 1.3, 5.0) if cone else 90.0
    finite = pang[np.isfinite(pang)] if pang.size else np.zeros(0)
    if finite.size:
        top = max(top, float(finite.max()) * 1.1)
    axes[1].set_ylim(0.0, top)
    axes[1].set_xlabel("time from departure (days)")
    axes[1].set_xlim(-0.01 * solution.tf_days, 1.01 * solution.tf_days)
    for ax in axes:
        ax.grid(alpha=0.3)
        _shade_coasts(ax, solution.coast_arcs_days)
        _unique_legend(ax, [_coast_patch()] if solution.coast_arcs_days else [], loc="upper left",
                       bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    fig.suptitle(f"{solution.problem.name}: controls ({solution.law} law), 0 to $t_f$ = {solution.tf_days:.1f} days")
    fig.tight_layout()
    return fig


def build_sun_distance_figure(solution) -> Figure:
    """Sun distance against time, thrust and coast arcs styled as in the trajectory figure.

    Parameters
    ----------
    solution
        A converged :class:`~esail_opt.ocp.solution.Solution`.

    Returns
    -------
    Figure
        One axes: Sun distance (au) against days from departure.
    """
    problem = solution.problem
    fig, ax = plt.subplots(figsize=(9.5, 3.6))
    for p in solution.phases:
        r = np.linalg.norm(solution.cartesian(p.states)[0:3], axis=0)
        ax.plot(p.state_times_days, r, **(COAST_STYLE if p.kind == "coast" else THRUST_STYLE),
                label=COAST_LABEL if p.kind == "coast" else THRUST_LABEL)
    for spec, color, ls, what in ((problem.departure, DEPARTURE_COLOR, ":", "departure"), (problem.arrival, ARRIVAL_COLOR, "-.", "arrival")):
        if spec.kind in ("circular", "distance"):
            planet = _planet_for_radius(spec.radius_au)
            ax.axhline(spec.radius_au, color=color, ls=ls, lw=1.0,
                       label=f"{what}: {planet + ' orbit ' if planet else ''}{spec.radius_au:g} au")
    if problem.path.min_sun_distance_au > 0:
        ax.axhline(problem.path.min_sun_distance_au, color="k", ls="--", lw=1.0,
                   label=f"minimum Sun distance {problem.path.min_sun_distance_au:g} au")
    _shade_coasts(ax, solution.coast_arcs_days)
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("Sun distance (au)")
    ax.set_title(f"{problem.name}: distance from the Sun")
    ax.grid(alpha=0.3)
    _unique_legend(ax, [_coast_patch()] if solution.coast_arcs_days else [], loc="upper left",
                   bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    fig.tight_layout()
    return fig


def solution_figures(solution, out_dir: Path) -> list[Path]:
    """Write trajectory.png, controls.png and sun_distance.png of a Solution into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        _save(build_trajectory_figure(solution), out_dir / "trajectory.png"),
        _save(build_controls_figure(solution), out_dir / "controls.png"),
        _save(build_sun_distance_figure(solution), out_dir / "sun_distance.png"),
    ]


# --- replay --------------------------------------------------------------------------------------

def _target_text(target: dict) -> str:
    kind = target.get("kind")
    if kind == "circular":
        return (f"target: circular orbit {target['radius_m'] / AU_M:.3f} au, phase free:\n"
                "  miss = radius error and velocity error\n  against the circular velocity")
    if kind == "distance":
        return f"target: Sun distance {target['radius_m'] / AU_M:g} au\n  (miss = radius error only)"
    if kind == "planet":
        return f"target: {target['name'].capitalize()}'s ephemeris state at t_f"
    if kind == "elements":
        return f"target: {target.get('name', 'small body')}'s state at t_f"
    return "target: the fixed arrival state"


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
    ax.plot(ns[0, 0] / AU_M, ns[1, 0] / AU_M, "o", color=DEPARTURE_COLOR, mec="k", ms=8, ls="none", label="departure (day 0)")
    ax.plot(result.states[0, -1] / AU_M, result.states[1, -1] / AU_M, "s", color=ARRIVAL_COLOR, mec="k", ms=8, ls="none",
            label=f"arrival (day {result.tf_days:.1f})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (au)")
    ax.set_ylabel("y (au)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3)
    ax.set_title(f"{plan.problem}: replay of the plan", fontsize=10)

    ax = axes[1]
    t, dist = replay_deviation(plan, result)
    keep = dist > 0  # the common start is exactly zero
    ax.semilogy(t[keep], dist[keep], "o-", ms=3, color="tab:blue",
                label="deviation along the way:\n|replayed position - plan node position|")
    miss = max(result.miss_position_km, 1e-6)
    ax.semilogy([result.tf_days], [miss], "*", ms=15, color=ARRIVAL_COLOR, mec="k", ls="none",
                label=f"arrival miss at $t_f$: |replayed final state - target|\n= {result.miss_position_km:.1f} km")
    _shade_coasts(ax, plan.coast_arcs_days)
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("distance (km)")
    ax.set_title("deviation from the plan's nodes vs arrival miss", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    text = (f"arrival miss (replayed final state - target state):\n"
            f"  position {result.miss_position_km:.1f} km, velocity {result.miss_velocity_m_s:.3f} m/s\n"
            f"largest deviation from the plan's nodes: {result.max_deviation_km:.1f} km\n"
            f"{_target_text(plan.target)}")
    ax.text(0.98, 0.03, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=7.5, family="monospace",
            bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.6", alpha=0.9))
    _unique_legend(ax, [_coast_patch()] if plan.coast_arcs_days else [], loc="upper left", fontsize=7.5)
    lo = min(float(dist[keep].min()) if keep.any() else miss, miss)
    hi = max(float(dist.max()) if dist.size else miss, miss)
    ax.set_ylim(lo / 30.0, hi * 100.0)
    fig.suptitle(f"Replay of {plan.problem} with an integrator independent of the collocation")
    fig.tight_layout()
    return fig


def replay_figure(plan, result, path: Path) -> Path:
    """Write :func:`build_replay_figure` to ``path`` and return it."""
    return _save(build_replay_figure(plan, result), path)


# --- ensembles -----------------------------------------------------------------------------------

CLASS_LINES = ((1.0, "-", "A | B"), (0.1, "--", "B | C"), (0.01, "-.", "C | D"), (0.001, (0, (3, 1, 1, 1, 1, 1)), "D | E"))
CLASS_RANGES = {"A": "ratio >= 1", "B": "0.1 - 1", "C": "0.01 - 0.1", "D": "0.001 - 0.01", "E": "< 0.001",
                "F": "speed < 1 m/s"}


def build_ensemble_figure(result) -> Figure:
    """Closest approaches in the (distance, relative speed) plane with T&J 2009 Table 2's classes.

    Parameters
    ----------
    result
        An :class:`~esail_opt.nav.montecarlo.EnsembleResult`.

    Returns
    -------
    Figure
        Log-log axes (Mars radii, m/s) with the lines v = f v_esc(d) for f = 1, 0.1, 0.01, 0.001,
        the 1 m/s line, the Mars surface, the class letters A-F and their counts.
    """
    from esail_opt.nav.arrival import MARS_GM_M3_S2, MARS_RADIUS_M

    r_km = MARS_RADIUS_M / 1e3
    d = np.array(result.members["distance_km"]) / r_km
    v = np.array(result.members["relative_speed_m_s"])
    fig, ax = plt.subplots(figsize=(10, 5.6))
    x = np.logspace(-0.5, 5, 100)

    def v_esc(xx):
        return np.sqrt(2 * MARS_GM_M3_S2 / (np.asarray(xx) * MARS_RADIUS_M))

    y_low, y_high = 3e-3, 3e4
    ax.axhspan(y_low, 1.0, facecolor="tab:green", alpha=0.07, zorder=0)
    for frac, style, between in CLASS_LINES:
        name = "v = v_esc" if frac == 1 else f"v = {frac:g} v_esc"
        ax.loglog(x, frac * v_esc(x), ls=style, color="k", lw=0.9, label=f"{name}  ({between})")
    ax.axhline(1.0, color="tab:green", lw=1.2, label="v = 1 m/s  (F below)")
    ax.axvline(1.0, color="k", lw=2.0, label=f"Mars surface (1 Mars radius = {r_km:.0f} km)")
    ax.loglog(d, np.maximum(v, y_low * 1.5), "d", color=THRUST_COLOR, mec="k", mew=0.4, ms=5, ls="none",
              label=f"spacecraft ({result.mode} navigation, V0 = {result.max_voltage_kv:g} kV)")
    # class letters in the middle of their bands, far right (clear of the usual cloud of points)
    xl = 10 ** 3.3
    box = dict(boxstyle="circle,pad=0.25", facecolor="white", edgecolor="0.4")
    for letter, frac in zip("ABCDE", (10 ** 0.5, 10 ** -0.5, 10 ** -1.5, 10 ** -2.5, 10 ** -3.5)):
        ax.text(xl, frac * v_esc(xl), letter, ha="center", va="center", fontsize=11, fontweight="bold", bbox=box)
    ax.text(10 ** -0.25, 0.3, "F", ha="center", va="center", fontsize=11, fontweight="bold", color="tab:green",
            bbox=dict(box, edgecolor="tab:green"))
    ax.set_xlim(10 ** -0.5, 1e5)
    ax.set_ylim(y_low, y_high)
    ax.set_xlabel("distance to Mars at closest approach (Mars radii)")
    ax.set_ylabel("speed relative to Mars (m/s)")
    ax.set_title(f"Closest approach to Mars, {result.runs} spacecraft (cf. Toivanen & Janhunen 2009, Fig. 11)", fontsize=10.5)
    ax.grid(alpha=0.25, which="both")
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    counts = result.classes
    rows = "\n".join(f"  {c}  {CLASS_RANGES[c]:<14} {counts.get(c, 0):>4}" for c in "ABCDEF")
    text = ("classes (T&J 2009 Table 2)\n"
            "by v / v_esc at closest approach:\n"
            f"{rows}\n"
            "(F counts across A-E)")
    ax.text(1.02, 0.0, text, transform=ax.transAxes, ha="left", va="bottom", fontsize=8, family="monospace",
            bbox=dict(boxstyle="round", facecolor="white", edgecolor="0.6"))
    fig.tight_layout()
    return fig


def ensemble_figure(result, path: Path) -> Path:
    """Write :func:`build_ensemble_figure` to ``path`` and return it."""
    return _save(build_ensemble_figure(result), path)
