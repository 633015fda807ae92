"""Fly one plan with many spacecraft at once through a solar wind: passive or active navigation.

Every spacecraft starts from the plan's departure state at its own start hour in the wind record
and flies the plan's commands (attitude and throttle, coasts on the plan's dates) for the plan's
duration. The wind sets the achieved thrust through :class:`~esail_opt.nav.sail_in_wind.SailInWind`.

* passive: the tether voltage is the nominal one (power-limited by Eq. 7 of T&J 2009);
* active: Toivanen & Janhunen (2009), Eq. (8): once an hour the "orbital speed" is compared with
  the plan's, and the voltage steps by V0/12 up (behind the plan) or down (ahead), kept in [0, V0];
  the coast dates are kept. Two readings of the speed (:data:`READINGS`), as modes:

  - ``active-speed-gain`` (and ``active``, here): the speed integrated from the onboard accelerometer.
    An accelerometer senses the propulsive acceleration only (gravity acts on the proof mass too),
    so the "measured orbital speed" is the propulsive speed gain, the time integral of the thrust
    acceleration, compared with the same integral along the plan;
  - ``active-orbital-speed``: the magnitude of the heliocentric velocity against the optimal orbit's
    at the same time (the text's words taken literally). On an outward spiral this is destabilizing:
    more thrust raises the orbit and lowers the speed.

* ``...-extended``: the flight goes on past the plan's arrival date, coasting (no thrust, no voltage
  steps), for :data:`EXTEND_DAYS` days, so that the closest approach may fall after it.

Which of these ``esail-opt navigate --mode active`` flies, and why, is
:data:`esail_opt.nav.montecarlo.ACTIVE_DEFAULT`.

The integration is a classical Runge-Kutta step of one hour (the wind's sampling and the control
period), with the plan's own thrust-vector law from the physics layer; the plan's reference speed
comes from the same integrator flown in the nominal wind, so a flight in nominal wind reproduces it
exactly. The step (a CasADi function) is compiled to C together with the loops over the steps and
the spacecraft, and the whole ensemble is flown in one call (:mod:`esail_opt.nav.flight_kernel`,
cached on disk); without a C compiler, or with ``ESAIL_OPT_NO_COMPILE=1``, the step is evaluated
by CasADi step by step (:func:`_integrate_per_step`), to the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, rk4_step
from esail_opt.astro.sail_dynamics import sail_rhs
from esail_opt.errors import PlanError
from esail_opt.nav.controls import controls_at, plan_thrust
from esail_opt.nav.flight_kernel import compiler, fly_compiled, load_kernel
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sail_in_wind import SailInWind

HOUR_S = 3600.0
READINGS = ("speed-gain", "orbital-speed")  # the readings of Eq. (8)'s "orbital speed" (module docstring)
EXTENDED = "-extended"  # mode suffix: fly on past the arrival date, coasting, while the closest approach is sought
EXTEND_DAYS = 60.0
_BASE_MODES = ("passive", "active") + tuple(f"active-{r}" for r in READINGS)
MODES = _BASE_MODES + tuple(m + EXTENDED for m in _BASE_MODES)


@dataclass(frozen=True)
class ModeSpec:
    """What a navigation mode name means: the voltage rule, the reading of Eq. (8), the days flown after arrival."""

    active: bool
    reading: str | None  # None for passive
    extend_days: float


def mode_spec(mode: str) -> ModeSpec:
    """Parse a mode name of :data:`MODES` ("active" at this level is the speed-gain reading (a))."""
    if mode not in MODES:
        raise PlanError(f"navigation mode = {mode!r}; allowed: {', '.join(MODES)}")
    extend = EXTEND_DAYS if mode.endswith(EXTENDED) else 0.0
    base = mode[: -len(EXTENDED)] if extend else mode
    if base == "passive":
        return ModeSpec(False, None, extend)
    return ModeSpec(True, "speed-gain" if base == "active" else base[len("active-") :], extend)


def reference_speed(reference: "EnsembleFlight", reading: str = "speed-gain") -> np.ndarray:
    """The reference of Eq. (8) on the plan's grid (m/s) from the plan's reference flight (:func:`reference_flight`).

    speed-gain: the accelerometer-integrated propulsive speed gain; orbital-speed: the magnitude of
    the heliocentric velocity of the optimal orbit at the same time.
    """
    if reading == "speed-gain":
        return reference.states[:, 6, 0].copy()
    if reading == "orbital-speed":
        return np.linalg.norm(reference.states[:, 3:6, 0], axis=1)
    raise PlanError(f"Eq. (8) reading = {reading!r}; allowed: {', '.join(READINGS)}")


def flight_grid(plan: NavigationPlan) -> np.ndarray:
    """Whole hours of the plan plus every switching time, so that no step straddles a switch."""
    hours = np.arange(0.0, plan.t_end_s, HOUR_S)
    switches = [s.t_end_s for s in plan.segments]
    return np.unique(np.concatenate([hours, switches]))


def _step_function(plan: NavigationPlan, sail: SailInWind, active: bool, reading: str = "speed-gain") -> ca.Function:
    """One step for one spacecraft: RK4 of the dynamics, then the hourly voltage rule.

    State z = (position, velocity [canonical], accelerometer speed gain [canonical], voltage [V]).
    Inputs: z, the controls at the step's start, middle and end, the wind density and speed, a
    thrust flag, the step h (TU), whether the step ends on a whole hour, and the plan's reference
    at the step's end (m/s; the speed gain or the orbital speed, by ``reading``). The wind response
    is the thrust law of the physics layer, compiled with the dynamics.
    """
    if reading not in READINGS:
        raise PlanError(f"Eq. (8) reading = {reading!r}; allowed: {', '.join(READINGS)}")
    thrust = plan_thrust(plan)
    nu = len(plan.control_layout)
    z = ca.SX.sym("z", 8)
    u0, um, u1 = ca.SX.sym("u0", nu), ca.SX.sym("um", nu), ca.SX.sym("u1", nu)
    density, speed, on, h, hourly, reference = (
        ca.SX.sym(n) for n in ("density", "speed", "on", "h", "hourly", "reference")
    )
    volts = z[7]
    g = on * sail.thrust_ratio(volts, density, speed)

    def F(zz, uu):
        rhs, acc = sail_rhs(thrust, zz[0:6], thrust.admissible(uu), thrust_ratio=g)
        return ca.vertcat(rhs, ca.norm_2(acc))

    y_next = rk4_step(lambda y: F(y, u0), z[0:7], h, lambda y: F(y, um), lambda y: F(y, u1))
    if active:  # Eq. (8): +-V0/12 once an hour on thrust arcs, kept in [0, V0]
        v0 = sail.max_voltage_v
        measured = y_next[6] if reading == "speed-gain" else ca.norm_2(y_next[3:6])
        behind = measured * CANONICAL.speed_m_s < reference
        stepped = ca.fmin(ca.fmax(volts + ca.if_else(behind, v0 / 12.0, -v0 / 12.0), 0.0), v0)
        volts_next = ca.if_else(hourly * on > 0.5, stepped, volts)
    else:
        volts_next = volts
    return ca.Function(
        "step", [z, u0, um, u1, density, speed, on, h, hourly, reference], [ca.vertcat(y_next, volts_next)]
    )


def _integrate_per_step(
    step: ca.Function, z0: np.ndarray, per_step: tuple, density: np.ndarray, speed: np.ndarray
) -> np.ndarray:
    """Apply ``step`` over all steps for all spacecraft; returns (n_steps + 1, 8, n_craft).

    The path without the compiled flight (and its reference in the tests); ``density`` and
    ``speed`` are per step (n_steps, n_craft).

    A few spacecraft: the whole flight is one CasADi call (mapaccum over time), which costs little
    per step. Many: a loop over time calls the step compiled to machine code and mapped over the
    spacecraft, so the work per step is vectorized.
    """
    n_craft = z0.shape[1]
    n_steps = density.shape[0]
    u0, um, u1, on, h, hourly, ref = per_step
    if n_craft <= 4:
        rep = lambda a: np.repeat(np.atleast_2d(a), n_craft, axis=1)  # mapaccum splits inputs per step and craft
        flight = step.map(n_craft).mapaccum(n_steps)
        z = np.array(
            flight(
                z0,
                rep(u0),
                rep(um),
                rep(u1),
                density.reshape(1, -1),
                speed.reshape(1, -1),
                rep(on),
                rep(h),
                rep(hourly),
                rep(ref),
            )
        )
        return np.concatenate([z0[None], z.reshape(8, n_steps, n_craft).transpose(1, 0, 2)], axis=0)
    mapped = _compiled(step).map(n_craft)
    traj = np.empty((n_steps + 1, 8, n_craft))
    traj[0] = z = z0
    for k in range(n_steps):
        z = mapped(
            z,
            u0[:, k],
            um[:, k],
            u1[:, k],
            density[k][None, :],
            speed[k][None, :],
            on[0, k],
            h[0, k],
            hourly[0, k],
            ref[0, k],
        ).full()
        traj[k + 1] = z
    return traj


def _compiled(f: ca.Function) -> ca.Function:
    """``f`` compiled to machine code when a C compiler is available (else interpreted as is)."""
    if compiler() is not None:
        try:
            return ca.Function(
                f"{f.name()}_jit",
                f.sx_in(),
                f.call(f.sx_in()),
                {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O2"], "verbose": False}},
            )
        except RuntimeError:
            pass
    return f


def _kernel(step: ca.Function):
    """The compiled whole-flight kernel of ``step``, or None (no compiler, disabled, or it failed to build)."""
    import subprocess
    import warnings

    try:
        return load_kernel(step)
    except (subprocess.CalledProcessError, OSError) as exc:
        detail = getattr(exc, "stderr", "") or str(exc)
        warnings.warn(
            f"flight kernel not compiled ({detail.strip()[:300]}); flying the interpreted step",
            RuntimeWarning,
            stacklevel=2,
        )
        return None


@dataclass
class EnsembleFlight:
    """States of every spacecraft at every hour (canonical units inside, SI accessors)."""

    times_s: np.ndarray  # (n_steps + 1,)
    states: np.ndarray  # (n_steps + 1, 7, n_craft), SI: position, velocity, accelerometer speed gain (m/s)
    voltage_v: np.ndarray  # (n_steps + 1, n_craft)
    start_hours: np.ndarray  # (n_craft,)
    mode: str
    thrusting: np.ndarray | None = None  # (n_steps,): the thrust flag of each step (None: not recorded)
    max_voltage_v: float | None = None
    arrival_s: float | None = None  # the plan's arrival date; the flight goes on after it in the extended modes

    def voltage_use(self) -> dict:
        """Per spacecraft, over the thrusting time: fractions at V0 and at 0 and the mean voltage / V0.

        The commanded voltage held over each thrusting step (weighted by its length); None when the
        flight did not record its thrust flags.
        """
        if self.thrusting is None or self.max_voltage_v is None:
            return {}
        w = np.diff(self.times_s) * (np.asarray(self.thrusting) > 0.5)
        if w.sum() <= 0:
            return {}
        w = w / w.sum()
        v = self.voltage_v[:-1] / self.max_voltage_v  # held over the step that starts there
        return {
            "fraction_at_max_voltage": w @ (v >= 1.0 - 1e-9),
            "fraction_at_zero_voltage": w @ (v <= 1e-9),
            "mean_voltage_fraction": w @ v,
        }


def fly_ensemble(
    plan: NavigationPlan,
    sail: SailInWind,
    density_m3: np.ndarray,
    speed_m_s: np.ndarray,
    mode: str = "active",
    reference_speed_m_s: np.ndarray | None = None,
    start_hours: np.ndarray | None = None,
    threads: int | None = None,
    extend_days: float | None = None,
) -> EnsembleFlight:
    """Fly ``plan`` with one spacecraft per column of the hourly wind arrays (n_hours, n_craft).

    The steps are the whole hours and the plan's switching times (:func:`flight_grid`); the extended
    modes (``...-extended``) add whole hours after the arrival date, coasting (no thrust), for
    :data:`EXTEND_DAYS` (the wind rows past the arrays' end are not needed: no thrust there).
    ``reference_speed_m_s`` is the plan's reference on the plan's grid, as the mode's reading wants it
    (:func:`reference_speed` of :func:`reference_flight`; for "active", the speed gain
    ``ref.states[:, 6, 0]``). ``threads``: how many threads the compiled flight shares the
    spacecraft among (default: the machine's cores; see :func:`esail_opt.nav.flight_kernel.fly_compiled`).
    ``extend_days``: days flown after the arrival date, replacing the mode's (0 or :data:`EXTEND_DAYS`).
    """
    spec = mode_spec(mode)
    t_plan = flight_grid(plan)
    n_ext = int(round((spec.extend_days if extend_days is None else extend_days) * 24))
    t = np.concatenate([t_plan, plan.t_end_s + HOUR_S * np.arange(1, n_ext + 1)]) if n_ext else t_plan
    n_plan_steps = t_plan.size - 1
    n_hours = int(np.ceil(plan.t_end_s / HOUR_S - 1e-9))
    density_m3 = np.atleast_2d(np.asarray(density_m3, dtype=float))
    speed_m_s = np.atleast_2d(np.asarray(speed_m_s, dtype=float))
    density_m3, speed_m_s = density_m3[:n_hours], speed_m_s[:n_hours]
    if density_m3.shape[0] < n_hours or density_m3.shape != speed_m_s.shape:
        raise PlanError(
            f"wind arrays of shape {density_m3.shape} / {speed_m_s.shape} do not cover the plan's "
            f"{n_hours} hours for every spacecraft"
        )
    n_craft = density_m3.shape[1]
    if spec.active and reference_speed_m_s is None:
        raise PlanError("active navigation needs the plan's reference speed (see reference_flight)")
    tp = t_plan
    u0, _ = controls_at(plan, tp[:-1])
    um, thrusting = controls_at(plan, 0.5 * (tp[:-1] + tp[1:]))
    u1, _ = controls_at(plan, tp[1:])
    thrusting = thrusting.astype(float)
    ref = np.zeros(n_plan_steps + 1) if reference_speed_m_s is None else np.asarray(reference_speed_m_s, dtype=float)
    if n_ext:  # after the arrival date: the last command, thrust off (the voltage rule acts on thrust arcs only)
        last = np.repeat(u1[:, -1:], n_ext, axis=1)
        u0, um, u1 = (np.hstack([u, last]) for u in (u0, um, u1))
        thrusting = np.concatenate([thrusting, np.zeros(n_ext)])
        ref = np.concatenate([ref, np.zeros(n_ext)])
    hour_of_step = np.minimum((t[:-1] // HOUR_S).astype(int), n_hours - 1)
    ends_on_hour = np.isclose(np.mod(t[1:], HOUR_S), 0.0, atol=1e-6)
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
                n_craft,
                axis=1,
            ),
            np.full((1, n_craft), sail.nominal_voltage_v),
        ]
    )
    h = np.diff(t) / CANONICAL.time_s
    per_step = (u0, um, u1, thrusting[None, :], h[None, :], ends_on_hour.astype(float)[None, :], ref[1:][None, :])
    step = _step_function(plan, sail, spec.active, spec.reading or "speed-gain")
    kernel = _kernel(step)
    if kernel is not None:
        scale = np.array([CANONICAL.length_m] * 3 + [CANONICAL.speed_m_s] * 4)  # velocity and the integrated speed gain
        out_x, out_v = fly_compiled(
            kernel, z0, u0, um, u1, np.vstack(per_step[3:]), hour_of_step, density_m3, speed_m_s, scale, threads
        )
    else:
        traj = _integrate_per_step(step, z0, per_step, density_m3[hour_of_step], speed_m_s[hour_of_step])
        out_x = traj[:, :7].copy()
        out_v = traj[:, 7].copy()
        out_x[:, :3] *= CANONICAL.length_m
        out_x[:, 3:] *= CANONICAL.speed_m_s  # velocity and the integrated speed gain
    return EnsembleFlight(
        t,
        out_x,
        out_v,
        np.zeros(n_craft) if start_hours is None else np.asarray(start_hours),
        mode,
        thrusting,
        sail.max_voltage_v,
        plan.t_end_s,
    )


def reference_flight(plan: NavigationPlan, sail: SailInWind) -> EnsembleFlight:
    """The plan flown in the design wind at the nominal voltage: the reference of active navigation."""
    n_hours = int(np.ceil(plan.t_end_s / HOUR_S - 1e-9))
    ratio_one = np.full((n_hours, 1), 1.0)
    # the design wind gives thrust ratio 1 at V_nom: pass it as a constant wind
    from esail_opt.physics.baseline import DESIGN_WIND

    return fly_ensemble(
        plan, sail, ratio_one * DESIGN_WIND.density_m3, ratio_one * DESIGN_WIND.speed_m_s, mode="passive"
    )
