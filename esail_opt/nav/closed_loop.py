"""Closed-loop flights: onboard navigation, re-solves of the rest of the transfer, a voltage servo, a truth apart.

Many spacecraft fly at once, each with its own wind (hourly arrays), navigation errors, pointing
errors and commands:

* **inner loop** (every step): the power unit sets the tether voltage so that the accelerometer
  measures the commanded thrust (the thrust ratio at V0 in the hour's wind, power-limited by T&J 2009
  Eq. 7, times the sail's thrust error, is what is available); when the wind cannot give it, the
  voltage sits at V0 and the thrust falls short. The attitude is the law's for the commanded thrust
  direction (:mod:`esail_opt.nav.command_map`: the thrust direction of the cone model, the sail
  normal of a flat, shaped or coned sail), turned by the pointing error of
  :class:`~esail_opt.nav.truth.TruthModel` less the trim the accelerometer has calibrated so far;
* **outer loop** (at every guidance boundary, :mod:`esail_opt.nav.guidance`): the onboard estimate
  (:mod:`esail_opt.nav.navigation_model`: fixes with outages near solar conjunction, accelerometer
  bias, scale factor and noise) gives the predicted arrival miss of the current commands; the rest of
  the transfer is re-solved when a cadence has passed, when the predicted miss passes a threshold,
  and at every boundary of the end game, within the thrust the wind is likely to give
  (:class:`GuidanceSettings`), to the earliest candidate arrival date it can still meet (the plan's,
  then later ones up to ``delay_days``: the arrival delay is reported per spacecraft).

The truth is an hourly RK4 of the law the truth flies (the plan's own, or the coned sail of T&J 2017),
flown to the last candidate date (a spacecraft that has arrived coasts with its target). The
commands hold from one guidance boundary to the next, so the hours between two boundaries are flown
in one call (the step, mapped over the spacecraft, accumulated over the block's steps with
``mapaccum``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, cartesian_rhs, rk4_step
from esail_opt.errors import PhysicalRangeError, PlanError
from esail_opt.nav.arrival import arrival_body
from esail_opt.nav.command_map import command_map
from esail_opt.nav.controls import law_from_plan
from esail_opt.nav.flight import EnsembleFlight
from esail_opt.nav.guidance import ACCEPT_RADII, DELAY_STEP_DAYS, Guidance, build_guidance, plan_pitch_rad
from esail_opt.nav.navigation_model import NavigationModel
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.nav.truth import TruthModel, tilt
from esail_opt.ocp.endpoints.base import TargetBody
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.physics.vectoring import ConedSail
from esail_opt.units import AU_M, DAY_S

HOUR_S = 3600.0
DESIGN_WIND_CAP_FRACTION = 0.6  # the far cap without a wind record: this share of the design wind's thrust at V0


@dataclass(frozen=True)
class GuidanceSettings:
    """When the outer loop re-solves, and how much of the sail's thrust it may command.

    The commands are planned within the thrust the wind is likely to give: the commands of the next
    ``near_hours`` within the thrust the sail gives at V0 in the wind of the hour (the power unit
    knows it: T&J 2009 Eq. 7; the solar wind keeps its speed and density for a day or two, e-folding
    times of 57 and 27 hours in OMNI2), the later ones within the thrust at V0 that the record's wind
    gives in all but ``cap_quantile`` of its hours (the far cap: what the mission can count on).
    ``cap_fraction``, when set, replaces the far cap by that fraction of the thrust at V0 in the
    design wind (the closed loop of the previous version: 0.6). A plan commands |w| = 1 on its thrust
    arcs, so the far cap must be at least 1: the sail needs a margin over the wind it flies through.
    Both caps are scaled by the sail's thrust at V0 over the model's, which the accelerometer
    calibrates whenever the servo reaches V0. ``calibrate_pointing``: the attitude is trimmed by the
    pointing bias measured so far (the accelerometer's thrust direction against the command,
    averaged over the thrust time), as a thrust-vector calibration in flight would.
    """

    cadence_days: float = 14.0  # re-solve at least this often
    threshold_km: float = 1e4  # ... and when the predicted arrival miss passes this (position)
    threshold_m_s: float = 2.0  # ... or this (velocity)
    endgame_days: float = 20.0  # re-solve at every boundary in the last days
    cap_fraction: float | None = None  # the far cap as a fraction of the thrust at V0 in the design wind
    cap_quantile: float = 0.2  # ... else the thrust at V0 that all but this share of the record's hours give
    near_hours: float = 24.0  # the commands of these next hours: within the thrust at V0 in the wind of the hour
    delay_days: float = 30.0  # the arrival may come this much later than the plan's, if the wind set the craft back
    delay_step_days: float = DELAY_STEP_DAYS  # ... at one of the dates this far apart
    calibrate_pointing: bool = True  # trim the attitude by the pointing bias the accelerometer has measured so far

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("cadence_days", 1e-3, 1e4),
            ("threshold_km", 0.0, 1e9),
            ("threshold_m_s", 0.0, 1e5),
            ("endgame_days", 0.0, 1e4),
            ("cap_quantile", 0.0, 0.5),
            ("near_hours", 0.0, 1e4),
            ("delay_days", 0.0, 115.0),
            ("delay_step_days", 0.5, 115.0),
        ):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise PhysicalRangeError(f"guidance: {name} = {v!r} is out of range; allowed: [{lo}, {hi}]")
        if not isinstance(self.calibrate_pointing, bool):
            raise PhysicalRangeError(
                f"guidance: calibrate_pointing = {self.calibrate_pointing!r}; allowed: True or False"
            )
        v = self.cap_fraction
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and 1e-3 <= v <= 1.0):
            raise PhysicalRangeError(
                f"guidance: cap_fraction = {v!r} is out of range; allowed: [0.001, 1.0] (or None: "
                "from the record's wind)"
            )

    def far_cap(self, sail: SailInWind, record_available: np.ndarray | None) -> tuple[float, str]:
        """The far cap (a thrust ratio) and how it was found: the design-wind fraction, or the record's quantile."""
        if self.cap_fraction is not None or record_available is None:
            fraction = DESIGN_WIND_CAP_FRACTION if self.cap_fraction is None else self.cap_fraction
            ratio_v0 = float(sail.thrust_ratio(sail.max_voltage_v, DESIGN_WIND.density_m3, DESIGN_WIND.speed_m_s))
            return fraction * ratio_v0, (
                f"cap_fraction {fraction:g} x the thrust ratio {ratio_v0:.3f} at V0 in the design wind"
            )
        cap = float(np.quantile(record_available, self.cap_quantile))
        return cap, f"the thrust ratio at V0 that {1 - self.cap_quantile:.0%} of the record's hours give"


@dataclass
class ClosedLoopFlights:
    """The flights, with what the guidance did per spacecraft."""

    flight: EnsembleFlight
    replans: np.ndarray  # (n,) re-solves adopted
    replan_failures: np.ndarray  # (n,) re-solves that did not reach the acceptance
    use: dict = field(default_factory=dict)  # per spacecraft: voltage and attitude against their limits


def _truth_step(law, sail: SailInWind, thrust_error_fraction: float) -> ca.Function:
    """One RK4 step of one spacecraft with the voltage servo: (z, attitude, throttle, density, speed, h) -> (z_next, saturated).

    The power unit sets the voltage so that the accelerometer measures the commanded thrust (throttle
    of the law at the flown attitude); when the wind at V0 cannot give it (the real sail giving
    (1 + thrust_error_fraction) times the model's thrust), the voltage sits at V0 and the thrust falls short.
    """
    z, attitude = ca.SX.sym("z", 7), ca.SX.sym("attitude", 3)
    wanted, density, speed, h = ca.SX.sym("throttle"), ca.SX.sym("density"), ca.SX.sym("speed"), ca.SX.sym("h")
    available = (1.0 + thrust_error_fraction) * sail.thrust_ratio(sail.max_voltage_v, density, speed)
    flown = ca.fmin(wanted, available)

    def f(y):
        acc = (
            law.acceleration_rtn(attitude, flown, ca.norm_2(y[0:3]) * CANONICAL.length_m) / CANONICAL.acceleration_m_s2
        )
        return ca.vertcat(cartesian_rhs(y[0:6], acc), ca.norm_2(acc))

    z_next = rk4_step(f, z, h)
    saturated = ca.if_else(wanted > 1e-9, ca.if_else(available < wanted, 1.0, 0.0), 0.0)
    return ca.Function("closed_loop_step", [z, attitude, wanted, density, speed, h], [z_next, saturated])


def truth_law(plan: NavigationPlan, truth: TruthModel):
    """The law the truth flies: the plan's own, or the coned sail of T&J 2017 scaled to the plan's a_c when Sun-facing."""
    law = law_from_plan(plan)
    if truth.law == "plan":
        return law
    probe = ConedSail(1.0, truth.coned_force_ratio_k, law.radial_exponent)
    sun_facing = float(
        np.linalg.norm(np.asarray(probe.acceleration_rtn(np.array([1.0, 0.0, 0.0]), 1.0, AU_M), dtype=float))
    )
    return ConedSail(law.characteristic_acceleration_m_s2 / sun_facing, truth.coned_force_ratio_k, law.radial_exponent)


def _station_track(plan: NavigationPlan, times_s: np.ndarray) -> np.ndarray:
    """The ground station's heliocentric positions (3, n): the plan's departure state on its Kepler orbit."""
    from esail_opt.astro.kepler import propagate
    from esail_opt.units import MU_SUN_M3_S2

    r0, v0 = np.asarray(plan.departure_state[:3]), np.asarray(plan.departure_state[3:])
    return np.column_stack([propagate(r0, v0, float(t), MU_SUN_M3_S2)[0] for t in times_s])


def _rtn_to_inertial(z: np.ndarray, v_rtn: np.ndarray) -> np.ndarray:
    """RTN vectors (3, n) at states z (6+, n) in inertial axes."""
    r, v = z[0:3], z[3:6]
    R = r / np.linalg.norm(r, axis=0)
    N = np.cross(r.T, v.T).T
    N /= np.linalg.norm(N, axis=0)
    T = np.cross(N.T, R.T).T
    return R * v_rtn[0] + T * v_rtn[1] + N * v_rtn[2]


def voltage_for_ratio(sail: SailInWind, ratio: np.ndarray, density_m3: np.ndarray, speed_m_s: np.ndarray) -> np.ndarray:
    """The voltage (V) that gives thrust ratio ``ratio`` in a wind (V0 where it cannot; 0 for ratio 0), by bisection."""
    v0 = sail.max_voltage_v
    lo, hi = np.full(np.shape(ratio), 600.0), np.full(np.shape(ratio), v0)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        low = sail.thrust_ratio(mid, density_m3, speed_m_s) < ratio
        lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
    v = 0.5 * (lo + hi)
    v = np.where(sail.thrust_ratio(v0, density_m3, speed_m_s) <= ratio, v0, v)
    return np.where(np.asarray(ratio) <= 1e-9, 0.0, v)


def fly_closed_loop(
    plan: NavigationPlan,
    sail: SailInWind,
    density_m3: np.ndarray,
    speed_m_s: np.ndarray,
    seeds: list,
    settings: GuidanceSettings = GuidanceSettings(),
    navigation: NavigationModel = NavigationModel(),
    start_hours: np.ndarray | None = None,
    guidance: Guidance | None = None,
    record_available: np.ndarray | None = None,
    truth: TruthModel = TruthModel(),
    body: TargetBody | None = None,
) -> ClosedLoopFlights:
    """Fly ``plan`` closed loop with one spacecraft per column of the hourly wind arrays (n_hours, n_craft).

    ``seeds`` (one per spacecraft, e.g. [ensemble seed, member index]) draw each spacecraft's
    navigation and pointing errors, so a spacecraft flies the same whatever chunk it is flown in.
    ``record_available``: the thrust ratio at V0 in the hours of the wind record (its statistics give the
    far cap, :meth:`GuidanceSettings.far_cap`; without it, the design-wind fraction). ``truth``: how the
    spacecraft differs from the guidance's model (:class:`~esail_opt.nav.truth.TruthModel`); ``body``:
    the body arrived at (default :func:`~esail_opt.nav.arrival.arrival_body`), whose radius scales the
    re-solve's acceptance.
    """
    density_m3 = np.atleast_2d(np.asarray(density_m3, dtype=float))
    speed_m_s = np.atleast_2d(np.asarray(speed_m_s, dtype=float))
    body = body or arrival_body(plan)
    cap, how = settings.far_cap(sail, record_available)
    g = guidance or build_guidance(
        plan,
        cap,
        delay_days=settings.delay_days,
        accept_km=ACCEPT_RADII * body.radius_m / 1e3,
        delay_step_days=settings.delay_step_days,
    )
    end_s = g.grid_s[-1]
    n_hours = int(math.ceil(end_s / HOUR_S - 1e-9))
    n_craft = density_m3.shape[1]
    if density_m3.shape[0] < n_hours or density_m3.shape != speed_m_s.shape or len(seeds) != n_craft:
        raise PlanError(
            f"wind arrays of shape {density_m3.shape} / {speed_m_s.shape} and {len(seeds)} seeds do not "
            f"cover the {n_hours} hours of the plan and its arrival delay for every spacecraft"
        )
    largest = float(np.max(np.linalg.norm(g.reference_commands, axis=0) / g.segment_size))
    if largest > g.cap * (1 + 1e-9):
        raise PlanError(
            f"guidance: the plan commands up to {largest:.3f} of its a_c, above the far cap {g.cap:.3f} "
            f"({how}); the sail needs more margin (--margin, --mean-margin) or a larger cap (--cap-fraction)"
        )
    grid = g.grid_s
    t = np.unique(np.concatenate([np.arange(0.0, end_s, HOUR_S), grid]))
    t = t[np.concatenate([[True], np.diff(t) > 1e-6])]
    decision_step = {int(np.argmin(np.abs(t - tb))): j for j, tb in enumerate(grid[:-1])}
    hour = np.minimum((t[:-1] // HOUR_S).astype(int), n_hours - 1)
    h_tu = np.diff(t) / CANONICAL.time_s

    # every spacecraft's errors, from its own seed: navigation, then pointing (a bias, a noise per boundary)
    rngs = [np.random.default_rng(s) for s in seeds]
    draws = [navigation.draw(r, end_s) for r in rngs]
    fix_noise = np.stack([d.fix_noise_m for d in draws], axis=2)
    walk = np.stack([d.walk for d in draws], axis=2)
    bias = np.stack([d.bias_m_s2 for d in draws], axis=1)
    scale_error = np.array([d.scale for d in draws])
    pointing_bias = np.stack([truth.bias_axes(r) for r in rngs], axis=1)  # (2, n)
    pointing_noise = np.stack([truth.noise_axes(r, t.size - 1) for r in rngs], axis=2)  # (steps, 2, n): hourly
    fix_times = np.arange(fix_noise.shape[0]) * navigation.fix_interval_s
    reference_at_fixes = (
        np.stack([np.interp(fix_times, grid, g.reference_states[i]) for i in range(3)]) * CANONICAL.length_m
    )
    taken = navigation.fixes_taken(fix_times, reference_at_fixes, _station_track(plan, fix_times))
    scale = np.array([CANONICAL.length_m] * 3 + [CANONICAL.speed_m_s] * 3)[:, None]

    law = truth_law(plan, truth)
    flown_map = command_map(law, plan_pitch_rad(plan) if truth.law == "plan" else None)
    step = _truth_step(law, sail, truth.thrust_error_fraction).map(n_craft)
    flights_of: dict = {}  # steps between two decisions -> the step accumulated over them (one call per block)
    starts = sorted(k for k in set(decision_step) | {0} if k < t.size - 1)
    block_end = dict(zip(starts, starts[1:] + [t.size - 1]))
    z = np.zeros((7, n_craft))
    z[:6] = g.reference_states[:, :1]
    states = np.empty((t.size, 7, n_craft))
    states[0] = z
    commands_norm = np.zeros((t.size - 1, n_craft))
    saturated = np.zeros((t.size - 1, n_craft))
    corrections = np.zeros((3, g.n_segments, n_craft))
    multipliers = np.zeros((6, n_craft))  # of the last adopted re-solve: its warm start
    aim = np.zeros(n_craft, dtype=int)  # the candidate arrival date each spacecraft aims at
    replans = np.zeros(n_craft, dtype=int)
    failures = np.zeros(n_craft, dtype=int)
    last_replan = np.full(n_craft, -np.inf)
    max_cone = np.zeros(n_craft)
    arrival_index = np.array([a.index for a in g.arrivals])
    law_of_plan = law_from_plan(plan)
    a_c = law_of_plan.characteristic_acceleration_m_s2
    attitude, wanted, w_norm = np.tile([[1.0], [0.0], [0.0]], (1, n_craft)), np.zeros(n_craft), np.zeros(n_craft)
    w_inertial_m_s2 = np.zeros((3, n_craft))  # the thrust the accelerometer measures (for its scale error)
    # the sail's thrust at V0 over the model's, as the accelerometer calibrates it whenever the servo reaches V0
    thrust_factor = 1.0 + truth.thrust_error_fraction
    trim = np.zeros((2, n_craft))  # the pointing bias as calibrated so far (subtracted from the attitude commanded)
    measured_sum, measured_time = np.zeros((2, n_craft)), np.zeros(n_craft)
    for k in starts:
        j = decision_step.get(k)
        if j is not None:
            flying = arrival_index[aim] > j  # the spacecraft not yet at their arrival date
            acc_error = bias + scale_error[None, :] * w_inertial_m_s2
            estimate = z[:6] + navigation.estimation_error(t[k], fix_noise, acc_error, taken, walk) / scale
            dx = estimate - g.reference_states[:, j : j + 1]
            now = thrust_factor * np.asarray(
                sail.thrust_ratio(sail.max_voltage_v, density_m3[hour[k]], speed_m_s[hour[k]]), dtype=float
            )
            caps = np.full((g.n_segments - j, n_craft), g.cap * thrust_factor)
            near = g.grid_s[j:-1] < t[k] + settings.near_hours * HOUR_S  # the segments the wind of the hour reaches
            caps[near] = now[None, :]
            first_date = int(np.argmax(arrival_index > j)) if (arrival_index > j).any() else len(g.arrivals)
            due = np.zeros(n_craft, dtype=bool)
            miss = np.zeros((6, n_craft))
            for c in np.unique(aim[flying]):
                idx = np.flatnonzero(flying & (aim == c))
                miss[:, idx] = g.predicted_miss(j, dx[:, idx], corrections[:, :, idx], c)
                km = np.linalg.norm(miss[:3, idx], axis=0) * CANONICAL.length_m / 1e3
                m_s = np.linalg.norm(miss[3:, idx], axis=0) * CANONICAL.speed_m_s
                due[idx] = (
                    (t[k] - last_replan[idx] >= settings.cadence_days * DAY_S - 1.0)
                    | (km > settings.threshold_km)
                    | (m_s > settings.threshold_m_s)
                    | (t[k] >= g.arrival_s(c) - settings.endgame_days * DAY_S)
                )
            idx = np.flatnonzero(due)
            if idx.size:  # the earliest date the spacecraft can still meet, not only the one it aimed at
                new, new_miss, lam, date, ok = _resolve_to_a_date(
                    g, j, first_date, dx[:, idx], corrections[:, :, idx], multipliers[:, idx], caps[:, idx]
                )
                adopt = g.miss_size(new_miss) < g.miss_size(miss[:, idx])  # else the current commands are kept
                sel = idx[adopt]
                corrections[:, :, sel] = new[:, :, adopt]
                multipliers[:, sel] = lam[:, adopt]
                aim[sel] = date[adopt]
                replans[idx] += 1
                failures[idx[~ok]] += 1
                last_replan[idx] = t[k]
            w = g.reference_commands[:, j : j + 1] + corrections[:, j, :]
            w = g.project(w, caps[0])
            w[:, arrival_index[aim] <= j] = 0.0  # arrived: coasting with the target
            w_norm = np.linalg.norm(w, axis=0)  # held until the next boundary
            cone = np.degrees(np.arctan2(np.hypot(w[1], w[2]), np.maximum(w[0], 1e-300)))
            max_cone = np.maximum(max_cone, np.where(w_norm > 1e-9, cone, 0.0))
            flown = flown_map.project(w, np.inf)
            attitude, wanted = flown_map.attitude(flown)
            r_m = np.linalg.norm(z[:3], axis=0) * CANONICAL.length_m
            w_inertial_m_s2 = _rtn_to_inertial(z, w) * a_c * (AU_M / r_m) ** law_of_plan.radial_exponent
        # the commands hold until the next decision: the truth flies that block of steps in one call
        end = block_end[k]
        n = end - k
        fly = flights_of.get(n)
        if fly is None:
            fly = flights_of[n] = step.mapaccum(n)
        hours = hour[k:end]
        # the attitude flown: the command turned by the pointing error, less the trim calibrated so far
        angles = pointing_bias[None] + pointing_noise[k:end] - trim[None]  # (n, 2, n_craft)
        flown_attitude = tilt(
            np.repeat(attitude[:, None, :], n, axis=1).reshape(3, -1), angles.transpose(1, 0, 2).reshape(2, -1)
        )
        if (
            settings.calibrate_pointing
        ):  # the accelerometer's thrust direction against the command, over the thrust time
            weight = np.diff(t[k : end + 1])[:, None] * (w_norm > 1e-9)[None, :]  # (n, n_craft)
            measured_sum += np.einsum("sn,san->an", weight, pointing_bias[None] + pointing_noise[k:end])
            measured_time += weight.sum(axis=0)
            trim = np.where(measured_time > 0, measured_sum / np.maximum(measured_time, 1e-300), 0.0)
        # every input step-major, (1 or 3, n steps x n_craft): the step length too, per spacecraft
        z_all, sat = fly(
            z,
            flown_attitude,
            np.tile(wanted, n)[None, :],
            density_m3[hours].reshape(1, -1),
            speed_m_s[hours].reshape(1, -1),
            np.repeat(h_tu[k:end], n_craft)[None, :],
        )
        states[k + 1 : end + 1] = np.asarray(z_all).reshape(7, n, n_craft).transpose(1, 0, 2)
        z = states[end]
        commands_norm[k:end] = w_norm
        saturated[k:end] = np.asarray(sat).reshape(n, n_craft)
    states[:, :3] *= CANONICAL.length_m
    states[:, 3:] *= CANONICAL.speed_m_s
    use = _use(sail, g, t, hour, commands_norm, saturated, density_m3, speed_m_s, max_cone)
    use["arrival_delay_days"] = np.array([g.arrivals[c].delay_days for c in aim])
    unrecorded = np.full((t.size, n_craft), np.nan)  # the voltage is found daily, in ``use``, not at every step
    flight = EnsembleFlight(
        t,
        states,
        unrecorded,
        np.zeros(n_craft) if start_hours is None else np.asarray(start_hours),
        "closed-loop",
        None,
        sail.max_voltage_v,
        plan.t_end_s,
    )
    return ClosedLoopFlights(flight, replans, failures, use)


def _resolve_to_a_date(g: Guidance, j: int, c: int, dx, d, warm, caps):
    """Re-solve to date c; where that cannot reach the acceptance, to the later candidate dates in turn.

    Returns the corrections, predicted miss, multipliers, date and whether the acceptance was reached,
    per spacecraft: the first date that reaches it, else the date of the smallest predicted miss.
    """
    new, miss, lam = g.resolve(j, dx, d, warm, caps, c)
    date = np.full(dx.shape[1], c)
    ok = g.acceptable(miss)
    for later in range(c + 1, len(g.arrivals)):
        todo = np.flatnonzero(~ok)
        if todo.size == 0:
            break
        n2, m2, l2 = g.resolve(j, dx[:, todo], d[:, :, todo], None, caps[:, todo], later)
        ok2 = g.acceptable(m2)
        better = ok2 | (g.miss_size(m2) < g.miss_size(miss[:, todo]))
        sel = todo[better]
        new[:, :, sel], miss[:, sel], lam[:, sel] = n2[:, :, better], m2[:, better], l2[:, better]
        date[sel] = later
        ok[sel] = ok2[better]
    return new, miss, lam, date, ok


def _use(sail, g, t, hour, commands_norm, saturated, density, speed, max_cone) -> dict:
    """Voltage and attitude against their limits, per spacecraft, over the plan's thrust arcs.

    The thrust arcs are the guidance segments whose reference command is not zero (a coast of the
    plan stays a coast); the voltage that gives the commanded thrust is found once a day.
    """
    segment = np.clip(np.searchsorted(g.grid_s, t[:-1], side="right") - 1, 0, g.n_segments - 1)
    arcs = (np.linalg.norm(g.reference_commands, axis=0) > 1e-9)[segment][:, None]
    weight = np.diff(t)[:, None] * arcs
    total = np.maximum(weight.sum(axis=0), 1e-300)
    daily = np.arange(0, t.size - 1, 24)
    volts = voltage_for_ratio(sail, commands_norm[daily], density[hour[daily]], speed[hour[daily]])
    in_arcs = np.broadcast_to(arcs[daily], volts.shape)
    mean_v = np.sum(volts * in_arcs, axis=0) / np.maximum(in_arcs.sum(axis=0), 1) / sail.max_voltage_v
    return {
        "fraction_at_max_voltage": np.sum(weight * saturated, axis=0) / total,
        "fraction_at_zero_voltage": np.sum(weight * (commands_norm <= 1e-9), axis=0) / total,
        "mean_voltage_fraction": mean_v,
        "mean_command_fraction_of_cap": np.sum(weight * commands_norm, axis=0) / total / g.cap,
        "max_cone_angle_deg": max_cone,
        "cone_limit_deg": np.full(max_cone.shape, math.degrees(g.commands.max_angle_rad)),
    }


__all__ = ["ClosedLoopFlights", "GuidanceSettings", "fly_closed_loop", "voltage_for_ratio"]
