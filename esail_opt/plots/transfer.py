"""Figures of a solved transfer: trajectory, controls against their bound, Sun distance."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from esail_opt.plots.style import (
    ARRIVAL_COLOR,
    COAST_COLOR,
    COAST_LABEL,
    COAST_STYLE,
    DEPARTURE_COLOR,
    SUN_COLOR,
    THRUST_LABEL,
    THRUST_STYLE,
    arrow_handle,
    coast_patch,
    endpoint_orbit,
    event_label,
    flight_arrows,
    save_figure,
    shade_coasts,
    unique_legend,
)
from esail_opt.units import DAY_S


def build_trajectory_figure(solution) -> Figure:
    """The transfer in the ecliptic plane with the orbits, the Sun, dates and direction of flight.

    Parameters
    ----------
    solution
        A converged :class:`~esail_opt.ocp.solution.Solution`.

    Returns
    -------
    Figure
        The ecliptic view (x, y in au; 3-D transfers projected on it); a 3-D transfer adds its
        out-of-plane view below, the height z above the ecliptic (au) against time.
    """
    problem = solution.problem
    dated = problem.is_dated
    jd0 = solution.departure_jd
    jd1 = jd0 + solution.tf_days
    spatial = solution.frame != "planar"
    if spatial:
        fig, (ax, side) = plt.subplots(2, 1, figsize=(9.0, 8.4), gridspec_kw=dict(height_ratios=(3.0, 1.0)))
    else:
        fig, ax = plt.subplots(figsize=(9.0, 6.2))
    for role, jd, color, ls in (("departure", jd0, DEPARTURE_COLOR, ":"), ("arrival", jd1, ARRIVAL_COLOR, "-.")):
        label, pts = endpoint_orbit(problem, role, jd)
        if pts is not None:
            ax.plot(pts[0], pts[1], color=color, ls=ls, lw=1.0, alpha=0.8, label=label)
    xy, kinds = [], []
    for p in solution.phases:
        x = solution.cartesian(p.states)
        ax.plot(
            x[0],
            x[1],
            **(COAST_STYLE if p.kind == "coast" else THRUST_STYLE),
            label=COAST_LABEL if p.kind == "coast" else THRUST_LABEL,
        )
        xy.append(x[:2])
        kinds.extend([p.kind] * x.shape[1])
    path = np.hstack(xy)
    target = problem.endpoint("arrival")
    if target.moving:  # where the target is when the spacecraft leaves
        from esail_opt.astro.dynamics import CANONICAL

        pos = target.state_at(solution.departure_offset_days / CANONICAL.time_days)[:3]  # au
        ax.plot(
            pos[0],
            pos[1],
            "s",
            mfc="none",
            mec=ARRIVAL_COLOR,
            mew=1.5,
            ms=8,
            ls="none",
            label=f"{target.label()} at departure",
        )
    flight_arrows(ax, path, kinds)
    ax.plot(0, 0, "o", color=SUN_COLOR, mec="darkorange", ms=12, ls="none", label="Sun")
    ax.plot(
        *path[:, 0],
        "o",
        color=DEPARTURE_COLOR,
        mec="k",
        ms=9,
        ls="none",
        label=event_label("departure", 0.0, jd0 if dated else None),
    )
    ax.plot(
        *path[:, -1],
        "s",
        color=ARRIVAL_COLOR,
        mec="k",
        ms=9,
        ls="none",
        label=event_label("arrival", solution.tf_days, jd1 if dated else None),
    )
    for a, b in solution.coast_arcs_days:  # the switching dates, written at the path
        for t in (a, b):
            i = int(np.argmin(np.abs(np.concatenate([ph.state_times_days for ph in solution.phases]) - t)))
            ax.annotate(
                f"day {t:.0f}",
                (float(path[0, i]), float(path[1, i])),
                xytext=(6, -10),
                textcoords="offset points",
                fontsize=7.5,
                color=COAST_COLOR,
            )
    unique_legend(ax, [arrow_handle()], loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8.5, borderaxespad=0.0)
    ax.set_aspect("equal", adjustable="datalim")
    plane = solution.frame != "planar"
    ax.set_xlabel("x (au, heliocentric ecliptic J2000; the 3-D path projected on the ecliptic)" if plane else "x (au)")
    ax.set_ylabel("y (au)")
    ax.set_title(f"{problem.name}: transfer time $t_f$ = {solution.tf_days:.2f} days")
    ax.grid(alpha=0.3)
    if spatial:
        _out_of_plane_view(side, solution)
    fig.tight_layout()
    return fig


def _out_of_plane_view(ax, solution) -> None:
    """The height above the ecliptic (au) against time, thrust and coast arcs, departure and arrival."""
    for p in solution.phases:
        z = solution.cartesian(p.states)[2]
        ax.plot(
            p.state_times_days,
            z,
            **(COAST_STYLE if p.kind == "coast" else THRUST_STYLE),
            label=COAST_LABEL if p.kind == "coast" else THRUST_LABEL,
        )
    first, last = solution.phases[0], solution.phases[-1]
    ax.plot(0.0, solution.cartesian(first.states)[2, 0], "o", color=DEPARTURE_COLOR, mec="k", ms=7, ls="none")
    ax.plot(
        solution.tf_days, solution.cartesian(last.states)[2, -1], "s", color=ARRIVAL_COLOR, mec="k", ms=7, ls="none"
    )
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("z (au), above\nthe ecliptic")
    ax.set_title("out-of-plane view: height above the ecliptic (J2000)", fontsize=9)
    ax.grid(alpha=0.3)


def control_history(solution, points: int = 800) -> dict:
    """Throttle and attitude angles of a solution over [0, t_f] from the transcription's interpolant.

    The angle is that of the thrust fraction (cone law) or of the sail normal (sail laws) from the
    Sun-spacecraft line, signed: positive toward the direction of flight (the transverse axis T,
    raising the orbit), negative against it (braking, as toward Venus or Mercury). The out-of-plane
    angle is its elevation from the orbital plane, positive toward the orbit normal N (0 in a planar
    problem).

    The plan's control interpolant (the rule the replay flies, ``esail_opt.nav.controls.controls_at``)
    is evaluated on a dense grid, so the curves cover every thrust arc from its start (the Radau
    points of a mesh segment start after its left end). Should no plan be buildable, the control
    points are used, the first held back to the arc's start and the last to its end.

    Returns
    -------
    dict
        ``arcs``: list of (kind, t_days, throttle, angle_deg, out_of_plane_deg); ``points``: (t_days,
        throttle, angle_deg, out_of_plane_deg) at the control points of the thrust arcs; ``source``:
        "interpolant" or "points".
    """
    from esail_opt.physics.laws import law_info

    cone = law_info(solution.law).is_thrust_vector  # w carries the throttle; a sail normal does not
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
        off_sun_line = np.linalg.norm(att[1:], axis=0)
        sign = np.where(att[1] < 0.0, -1.0, 1.0)  # against the direction of flight: negative
        angle = np.where(norm > 1e-6, sign * np.degrees(np.arctan2(off_sun_line, att[0])), np.nan)
        normal = att[2] if n_att == 3 else np.zeros(att.shape[1])
        out_of_plane = np.where(
            norm > 1e-6, np.degrees(np.arcsin(np.clip(normal / np.maximum(norm, 1e-300), -1, 1))), np.nan
        )
        return np.clip(throttle, 0.0, None), angle, out_of_plane

    pts_t, pts_thr, pts_ang, pts_oop = [], [], [], []
    for p in solution.phases:
        if p.kind == "thrust":
            thr, ang, oop = quantities(np.asarray(p.controls, dtype=float), True)
            pts_t.append(p.control_times_days)
            pts_thr.append(thr)
            pts_ang.append(ang)
            pts_oop.append(oop)
    arcs: list[tuple] = []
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
                arcs.append(("coast", t_s / DAY_S, np.zeros(n), np.full(n, np.nan), np.full(n, np.nan)))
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
                arcs.append(
                    (
                        "coast",
                        np.array([p.t_start_days, p.t_end_days]),
                        np.zeros(2),
                        np.full(2, np.nan),
                        np.full(2, np.nan),
                    )
                )
                continue
            t = np.concatenate([[p.t_start_days], pts_t[k], [p.t_end_days]])
            held = [np.concatenate([a[k][:1], a[k], a[k][-1:]]) for a in (pts_thr, pts_ang, pts_oop)]
            arcs.append(("thrust", t, *held))
            k += 1
        source = "points"
    cat = (lambda xs: np.concatenate(xs)) if pts_t else (lambda xs: np.zeros(0))
    return {"arcs": arcs, "points": (cat(pts_t), cat(pts_thr), cat(pts_ang), cat(pts_oop)), "source": source}


def build_controls_figure(solution) -> Figure:
    """Throttle and attitude angle over the whole flight, the cone bound and the coast arcs.

    Parameters
    ----------
    solution
        A converged :class:`~esail_opt.ocp.solution.Solution`.

    Returns
    -------
    Figure
        Panels over 0..t_f: throttle, and the signed angle (cone law: the thrust cone angle from the
        Sun-spacecraft line; sail laws: the sail pitch, the sail normal from that line; positive
        toward the direction of flight, negative braking); a 3-D problem adds the out-of-plane angle.
    """
    from esail_opt.physics.laws import law_info

    hist = control_history(solution)
    cone = law_info(solution.law).is_thrust_vector
    bound = float(solution.problem.sail.max_cone_angle_deg)
    spatial = solution.frame != "planar"
    fig, axes = plt.subplots(3 if spatial else 2, 1, figsize=(9.5, 8.4 if spatial else 6.0), sharex=True)
    curve = (
        "interpolant (as flown)" if hist["source"] == "interpolant" else "control points, first held to the arc start"
    )
    for kind, t, thr, ang, oop in hist["arcs"]:
        if kind == "coast":
            axes[0].plot(t, thr, **COAST_STYLE, label=COAST_LABEL + ": throttle 0")
            continue
        axes[0].plot(t, thr, **THRUST_STYLE, label=f"throttle, {curve}")
        axes[1].plot(t, ang, color="tab:blue", lw=3.0, label=f"angle, {curve}")
        if spatial:
            axes[2].plot(t, oop, color="tab:purple", lw=2.0, label=f"out-of-plane angle, {curve}")
    pt, pthr, pang, poop = hist["points"]
    from esail_opt.ocp.transcription import TRANSCRIPTIONS

    name = TRANSCRIPTIONS[solution.transcription].title
    axes[0].plot(pt, pthr, "o", color="k", ms=2.0, label=f"{name} control points", zorder=3)
    axes[1].plot(pt, pang, "o", color="k", ms=2.0, label=f"{name} control points", zorder=3)
    axes[1].axhline(bound, color="k", ls=(0, (5, 3)), lw=1.0, label=f"cone bound (+-{bound:g} deg)", zorder=4)
    axes[1].axhline(-bound, color="k", ls=(0, (5, 3)), lw=1.0, zorder=4)
    axes[1].axhline(0.0, color="0.5", lw=0.6, zorder=1)
    sign_note = "+ toward the direction of flight, - against it (braking)"
    if cone:
        axes[0].set_ylabel("throttle |w|\n(thrust / available thrust)")
        axes[1].set_ylabel("thrust cone angle\nfrom the Sun line (deg)")
        axes[1].set_title(f"cone angle: thrust vector from the Sun-spacecraft line; {sign_note}", fontsize=9)
    else:
        axes[0].set_ylabel("throttle\n(thrust / available thrust)")
        axes[1].set_ylabel("sail pitch angle\nfrom the Sun line (deg)")
        axes[1].set_title(f"pitch: sail normal from the Sun-spacecraft line; {sign_note}", fontsize=9)
    if spatial:
        axes[2].plot(pt, poop, "o", color="k", ms=2.0, label=f"{name} control points", zorder=3)
        axes[2].axhline(0.0, color="0.5", lw=0.6, zorder=1)
        axes[2].set_ylabel("out-of-plane angle\n(deg)")
        axes[2].set_title("out of the orbital plane: + toward the orbit normal (angular momentum)", fontsize=9)
    axes[0].set_ylim(-0.05, 1.15)
    axes[0].set_title("throttle: 1 = full thrust, 0 = sail off", fontsize=9)
    axes[1].ticklabel_format(useOffset=False)
    top = max(bound * 1.3, 5.0) if cone else 90.0
    finite = pang[np.isfinite(pang)] if pang.size else np.zeros(0)
    if finite.size:
        top = max(top, float(np.abs(finite).max()) * 1.1)
    braking = bool(finite.size and finite.min() < 0.0)
    axes[1].set_ylim(-top if braking else -0.1 * top, top if not braking or finite.max() > 0.0 else 0.1 * top)
    axes[-1].set_xlabel("time from departure (days)")
    axes[1].set_xlim(-0.01 * solution.tf_days, 1.01 * solution.tf_days)
    for ax in axes:
        ax.grid(alpha=0.3)
        shade_coasts(ax, solution.coast_arcs_days)
        unique_legend(
            ax,
            [coast_patch()] if solution.coast_arcs_days else [],
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize=8,
            borderaxespad=0.0,
        )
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
        ax.plot(
            p.state_times_days,
            r,
            **(COAST_STYLE if p.kind == "coast" else THRUST_STYLE),
            label=COAST_LABEL if p.kind == "coast" else THRUST_LABEL,
        )
    for role, color, ls in (("departure", DEPARTURE_COLOR, ":"), ("arrival", ARRIVAL_COLOR, "-.")):
        ep = problem.endpoint(role)
        if ep.radius_au() is not None:
            ax.axhline(ep.radius_au(), color=color, ls=ls, lw=1.0, label=f"{role}: {ep.label()}")
    if problem.path.min_sun_distance_au > 0:
        ax.axhline(
            problem.path.min_sun_distance_au,
            color="k",
            ls="--",
            lw=1.0,
            label=f"minimum Sun distance {problem.path.min_sun_distance_au:g} au",
        )
    shade_coasts(ax, solution.coast_arcs_days)
    ax.set_xlabel("time from departure (days)")
    ax.set_ylabel("Sun distance (au)")
    ax.set_title(f"{problem.name}: distance from the Sun")
    ax.grid(alpha=0.3)
    unique_legend(
        ax,
        [coast_patch()] if solution.coast_arcs_days else [],
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        borderaxespad=0.0,
    )
    fig.tight_layout()
    return fig


def solution_figures(solution, out_dir: Path) -> list[Path]:
    """Write trajectory.png, controls.png and sun_distance.png of a Solution into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        save_figure(build_trajectory_figure(solution), out_dir / "trajectory.png"),
        save_figure(build_controls_figure(solution), out_dir / "controls.png"),
        save_figure(build_sun_distance_figure(solution), out_dir / "sun_distance.png"),
    ]
