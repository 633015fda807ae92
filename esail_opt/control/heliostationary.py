"""Radial dynamics and voltage control of an E-sail about a heliostationary point.

Bassetto, Mengali & Quarta (2019), Eqs. (16)-(26) and the Appendix, Eqs. (48)-(51) ("Bassetto").

At the reference point r = r_0 (1 au in the paper) the Sun-facing sail's thrust balances gravity
(Eq. 16); the thrust falls as 1/r through sigma (Eq. 4), so the radial motion is
``r'' = mu/r_0^2 [(r_0/r) u - (r_0/r)^2]`` (Eq. 18) where ``u`` is the commanded fraction of the
nominal thrust (the tether voltage factor). With the dimensionless error ``nu = r/r_0 - 1`` and
``n = sqrt(mu / r_0^3)``:

* uncontrolled (u = 1): ``nu'' = n^2 nu`` to first order (Eq. 19) - unstable, growth rate n;
* proportional control ``u = 1 - k_p nu`` (Eq. 20): harmonic motion at ``omega_n = n sqrt(k_p - 1)``
  (Eqs. 22-23), so the period is ``2 pi / omega_n``; for k_p = 2 it is ``2 pi sqrt(r_0^3/mu)``,
  one sidereal year at 1 au;
* proportional-derivative control ``u = 1 - k_p nu - k_d nu_dot / n`` (Eq. 24): a second-order system
  with damping ``zeta = k_d / (2 sqrt(k_p - 1))`` (Eq. 25); at zeta = 1 Eq. (26).

Voltage. Bassetto take the thrust proportional to V. By Eq. (4) it is proportional to ``V - V_w``
(sigma = 0.18 max(0, V - V_w) sqrt(eps0 m_p n)), so the voltage for a thrust factor u is
``V = V_w + u (V_bar - V_w)`` and the voltage the sail can give, ``0 <= V <= V_max``, limits u to
``[0, sigma(V_max) / sigma(V_bar)]``. ``throttle_*`` results are the factor u (Bassetto's
Delta V / V_bar); ``voltage_*`` results use Eq. (4).

Printed values checked here: for P control with ``nu_dot_0 = 0`` Eq. (21) gives
``Delta V_max / V_bar = 2 k_p nu_0`` (peak to peak); for PD control at zeta = 1 the largest voltage
change is ``k_p nu_0``, not the printed ``nu_0`` (``docs/readings.md``). The Lyapunov function of
Eq. (51) is positive only for ``q_1`` above a negative bound (:func:`lyapunov_positivity_bound`), so
the stability it proves is local, not for all q as printed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq

from esail_opt.backend import check_range
from esail_opt.errors import PhysicalRangeError
from esail_opt.physics.thrust_law import sigma_design_kg_m_s
from esail_opt.units import AU_M, MU_SUN_M3_S2

__all__ = [
    "RadialController",
    "RadialHistory",
    "mean_motion_rad_s",
    "simulate_radial",
    "linear_radial_response",
    "required_throttle_variation",
    "lyapunov_function",
    "lyapunov_positivity_bound",
    "lyapunov_saddle",
]

_ESCAPE_NU = 1.0  # |nu| at which a run has left the neighbourhood of the reference point
_COLLAPSE_NU = -0.9  # r = 0.1 r_0: falling into the Sun


def mean_motion_rad_s(reference_distance_m: float = AU_M) -> float:
    """n = sqrt(mu / r_0^3), rad/s: the growth rate of Eq. (19) and the unit of omega_n (Eq. 23)."""
    check_range("reference_distance_m", reference_distance_m, 0.0, low_inclusive=False, unit="m")
    return math.sqrt(MU_SUN_M3_S2 / reference_distance_m**3)


@dataclass(frozen=True)
class RadialController:
    """Voltage feedback on the radial error (Bassetto Eqs. 20, 24) with an optional voltage limit.

    Attributes
    ----------
    proportional_gain
        k_p (dimensionless, >= 0; the closed loop oscillates for k_p > 1). 0 with k_d = 0: no control.
    derivative_gain
        k_d (dimensionless, >= 0) of Eq. (24).
    max_voltage_factor
        V_max / V_bar, the largest voltage the sail can give over the nominal one (> V_w / V_bar);
        ``None``: no upper limit (the linear analysis of the paper). The lower limit V >= 0, i.e.
        u >= 0, always applies: an E-sail can only push away from the Sun.
    nominal_voltage_v
        V_bar, V (20 kV in the paper).
    wind_potential_v
        V_w of Eq. (4), V (1 kV).
    reference_distance_m
        r_0 of the heliostationary point, m (1 au).
    """

    proportional_gain: float = 2.0
    derivative_gain: float = 0.0
    max_voltage_factor: float | None = None
    nominal_voltage_v: float = 20e3
    wind_potential_v: float = 1e3
    reference_distance_m: float = AU_M

    def __post_init__(self) -> None:
        check_range("proportional_gain", self.proportional_gain, 0.0)
        check_range("derivative_gain", self.derivative_gain, 0.0)
        check_range("wind_potential_v", self.wind_potential_v, 0.0, unit="V")
        check_range("nominal_voltage_v", self.nominal_voltage_v, self.wind_potential_v, low_inclusive=False, unit="V")
        check_range("reference_distance_m", self.reference_distance_m, 0.0, low_inclusive=False, unit="m")
        if self.max_voltage_factor is not None:
            check_range(
                "max_voltage_factor",
                self.max_voltage_factor,
                self.wind_potential_v / self.nominal_voltage_v,
                low_inclusive=False,
            )

    @classmethod
    def with_damping(cls, proportional_gain: float, damping_ratio: float, **kwargs) -> "RadialController":
        """PD controller with k_d = 2 zeta sqrt(k_p - 1) (Eq. 25); needs k_p > 1."""
        check_range("proportional_gain", proportional_gain, 1.0, low_inclusive=False)
        check_range("damping_ratio", damping_ratio, 0.0)
        kd = 2.0 * damping_ratio * math.sqrt(proportional_gain - 1.0)
        return cls(proportional_gain=proportional_gain, derivative_gain=kd, **kwargs)

    @property
    def mean_motion_rad_s(self) -> float:
        return mean_motion_rad_s(self.reference_distance_m)

    @property
    def natural_frequency_rad_s(self) -> float:
        """omega_n = sqrt(mu (k_p - 1) / r_0^3) (Eq. 23); NaN when k_p <= 1 (no oscillation)."""
        kp = self.proportional_gain
        return self.mean_motion_rad_s * math.sqrt(kp - 1.0) if kp > 1.0 else math.nan

    @property
    def damping_ratio(self) -> float:
        """zeta = k_d / (2 sqrt(k_p - 1)) (Eq. 25); NaN when k_p <= 1."""
        kp = self.proportional_gain
        return self.derivative_gain / (2.0 * math.sqrt(kp - 1.0)) if kp > 1.0 else math.nan

    @property
    def linear_period_s(self) -> float:
        """2 pi / omega_n, s: the period of Eq. (23) (undamped), one sidereal year for k_p = 2."""
        return 2.0 * math.pi / self.natural_frequency_rad_s

    @property
    def max_throttle(self) -> float:
        """Largest thrust factor u the voltage limit allows: sigma(V_max) / sigma(V_bar) (Eq. 4)."""
        if self.max_voltage_factor is None:
            return math.inf
        v_max = self.max_voltage_factor * self.nominal_voltage_v
        return float(
            sigma_design_kg_m_s(v_max, wind_potential_v=self.wind_potential_v)
            / sigma_design_kg_m_s(self.nominal_voltage_v, wind_potential_v=self.wind_potential_v)
        )

    def commanded_throttle(self, nu, nu_rate_per_n):
        """u = 1 - k_p nu - k_d nu_dot / n (Eqs. 20, 24), before any voltage limit."""
        return 1.0 - self.proportional_gain * nu - self.derivative_gain * nu_rate_per_n

    def throttle(self, nu, nu_rate_per_n):
        """Commanded u limited to what the sail can give, [0, sigma(V_max)/sigma(V_bar)]."""
        return np.clip(self.commanded_throttle(nu, nu_rate_per_n), 0.0, self.max_throttle)

    def voltage_v(self, throttle):
        """Tether voltage giving the thrust factor u: V = V_w + u (V_bar - V_w) (Eq. 4 inverted)."""
        return self.wind_potential_v + np.asarray(throttle) * (self.nominal_voltage_v - self.wind_potential_v)


@dataclass(frozen=True)
class RadialHistory:
    """A nonlinear radial simulation (Eq. 18 with the controller's thrust factor).

    Attributes
    ----------
    time_s
        Sample times, s.
    nu
        Dimensionless radial error r/r_0 - 1.
    nu_rate_per_s
        d nu / dt, 1/s.
    throttle
        Applied thrust factor u (after the voltage limit).
    voltage_v
        Tether voltage of Eq. (4) for that u, V.
    saturated
        Where the commanded u was outside what the sail can give.
    upward_crossings_s
        Times at which nu crosses 0 upward (to measure the oscillation period), s.
    left_neighbourhood
        True when the run stopped because |nu| reached 1 or nu reached -0.9.
    """

    time_s: np.ndarray
    nu: np.ndarray
    nu_rate_per_s: np.ndarray
    throttle: np.ndarray
    voltage_v: np.ndarray
    saturated: np.ndarray
    upward_crossings_s: np.ndarray
    left_neighbourhood: bool

    @property
    def period_s(self) -> float:
        """Mean interval between upward zero crossings of nu, s (NaN with fewer than two)."""
        c = self.upward_crossings_s
        return float(np.mean(np.diff(c))) if c.size >= 2 else math.nan

    @property
    def throttle_range(self) -> float:
        """max u - min u over the run: Delta V_max / V_bar of Eq. (21) (thrust taken as ~ V)."""
        return float(self.throttle.max() - self.throttle.min())

    @property
    def max_throttle_deviation(self) -> float:
        """max |u - 1| over the run: the largest change from the nominal voltage, as a fraction."""
        return float(np.max(np.abs(self.throttle - 1.0)))

    @property
    def voltage_range_v(self) -> float:
        """max V - min V over the run with Eq. (4), V."""
        return float(self.voltage_v.max() - self.voltage_v.min())

    @property
    def final_error(self) -> float:
        return float(self.nu[-1])


def _radial_rhs(controller: RadialController):
    """d/dtau (nu, nu') with tau = n t: nu'' = u/(1 + nu) - 1/(1 + nu)^2 (Eq. 18; Eq. 48 for P)."""

    def rhs(_tau, y):
        nu, dnu = y
        u = float(controller.throttle(nu, dnu))
        return [dnu, u / (1.0 + nu) - 1.0 / (1.0 + nu) ** 2]

    return rhs


def simulate_radial(
    controller: RadialController,
    nu0: float,
    duration_s: float,
    *,
    nu_rate0_per_s: float = 0.0,
    n_out: int = 2001,
) -> RadialHistory:
    """Fly the nonlinear radial dynamics of Eq. (18) under ``controller`` (DOP853, rtol 1e-11).

    Parameters
    ----------
    controller
        Gains and voltage limit (``RadialController(0, 0)`` for the uncontrolled sail).
    nu0
        Insertion error nu_0 = r_0'/r_0 - 1, dimensionless, in (-0.9, 1).
    duration_s
        Simulated time, s.
    nu_rate0_per_s
        Initial d nu / dt, 1/s.
    n_out
        Number of output samples (uniform in time up to where the run stops).
    """
    check_range("nu0", nu0, _COLLAPSE_NU, _ESCAPE_NU, low_inclusive=False, high_inclusive=False)
    check_range("duration_s", duration_s, 0.0, low_inclusive=False, unit="s")
    check_range("n_out", n_out, 2.0)
    n = controller.mean_motion_rad_s
    tau_end = duration_s * n

    def escape(_tau, y):
        return _ESCAPE_NU - abs(y[0])

    def collapse(_tau, y):
        return y[0] - _COLLAPSE_NU

    def crossing(_tau, y):
        return y[0]

    escape.terminal = collapse.terminal = True  # type: ignore[attr-defined]  # solve_ivp's event attributes
    crossing.direction = 1.0  # type: ignore[attr-defined]
    rhs = _radial_rhs(controller)
    y0 = [nu0, nu_rate0_per_s / n]
    sol = solve_ivp(
        rhs,
        (0.0, tau_end),
        y0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-14,
        events=(escape, collapse, crossing),
        dense_output=True,
    )
    if sol.status < 0:
        raise PhysicalRangeError(f"radial integration failed: {sol.message}")
    tau = np.linspace(0.0, sol.t[-1], int(n_out))
    nu, dnu = sol.sol(tau)
    commanded = controller.commanded_throttle(nu, dnu)
    u = controller.throttle(nu, dnu)
    return RadialHistory(
        tau / n, nu, dnu * n, u, controller.voltage_v(u), commanded != u, sol.t_events[2] / n, sol.status == 1
    )


def linear_radial_response(
    controller: RadialController, nu0: float, times_s, nu_rate0_per_s: float = 0.0
) -> np.ndarray:
    """nu(t) of the linearized dynamics, Eqs. (19), (22), (25): nu'' + k_d n nu' + (k_p - 1) n^2 nu = 0.

    Eqs. (23) and (26) are its closed forms for zeta = 0 and zeta = 1. No voltage limit.
    """
    n = controller.mean_motion_rad_s
    kp, kd = controller.proportional_gain, controller.derivative_gain
    a = np.array([[0.0, 1.0], [-(kp - 1.0), -kd]])  # in tau = n t
    x0 = np.array([nu0, nu_rate0_per_s / n])
    t = np.asarray(times_s, dtype=float)
    return np.array([(expm(a * (n * ti)) @ x0)[0] for ti in t.ravel()]).reshape(t.shape)


def required_throttle_variation(
    controller: RadialController, nu0: float, nu_rate0_per_s: float = 0.0
) -> dict[str, float]:
    """Voltage variation the linear closed loop needs (Eqs. 21, 23, 26), no voltage limit.

    For P control the motion of Eq. (23) has amplitude ``A = sqrt(nu_0^2 + (nu_dot_0/omega_n)^2)``, so
    Eq. (21) gives ``Delta V_max / V_bar = 2 k_p A`` (``2 k_p nu_0`` for nu_dot_0 = 0) and the largest
    change from the nominal voltage is ``k_p A``. With a derivative term the factor u is evaluated
    along the linear solution over ten natural periods (the steady value u = 1 included).

    Returns
    -------
    dict
        ``"throttle_range"`` (max u - min u, Eq. 21) and ``"max_throttle_deviation"`` (max |u - 1|).
    """
    kp, kd = controller.proportional_gain, controller.derivative_gain
    check_range("proportional_gain", kp, 1.0, low_inclusive=False)
    n = controller.mean_motion_rad_s
    if kd == 0.0:
        amp = math.hypot(nu0, nu_rate0_per_s / controller.natural_frequency_rad_s)
        return {"throttle_range": 2.0 * kp * amp, "max_throttle_deviation": kp * amp}
    n_steps = 4000
    step = expm(np.array([[0.0, 1.0], [-(kp - 1.0), -kd]]) * (20.0 * math.pi / math.sqrt(kp - 1.0) / n_steps))
    x = np.empty((2, n_steps + 1))
    x[:, 0] = (nu0, nu_rate0_per_s / n)
    for i in range(n_steps):  # exact on the uniform grid: x(tau + d) = expm(A d) x(tau)
        x[:, i + 1] = step @ x[:, i]
    u = np.append(controller.commanded_throttle(x[0], x[1]), 1.0)
    return {"throttle_range": float(u.max() - u.min()), "max_throttle_deviation": float(np.abs(u - 1).max())}


# --- Appendix: Lyapunov function of the P-controlled motion (Eqs. 48-51) ----------------------------


def _potential(q1, kp):
    """W(q1) = q1/(1+q1) + k_p q1 - (1 + k_p) ln(1 + q1), the bracket of Eq. (51); W' = -g / n^2."""
    q1 = np.asarray(q1, dtype=float)
    return q1 / (1.0 + q1) + kp * q1 - (1.0 + kp) * np.log1p(q1)


def lyapunov_function(q1, q2_per_s, proportional_gain: float, reference_distance_m: float = AU_M):
    """V(q) = mu/r_0^3 [q1/(1+q1) + k_p q1 - (1+k_p) ln(1+q1)] + q2^2/2, Eq. (51), in 1/s^2.

    ``q1 = nu`` (> -1), ``q2 = d nu / dt`` (1/s). V is conserved along the P-controlled motion of
    Eq. (48) (V = -int g dq1 + q2^2/2, Eq. 50).
    """
    check_range("q1", q1, -1.0, low_inclusive=False)
    n2 = mean_motion_rad_s(reference_distance_m) ** 2
    return n2 * _potential(q1, proportional_gain) + 0.5 * np.asarray(q2_per_s, dtype=float) ** 2


def lyapunov_saddle(proportional_gain: float) -> float:
    """q1* = -(k_p - 1)/k_p, the other equilibrium of Eq. (48) (g = 0), a saddle for k_p > 1.

    There the potential W has its local maximum on q1 < 0: closed orbits about the origin are those
    with q1 > q1* and V < V(q1*, 0).
    """
    check_range("proportional_gain", proportional_gain, 1.0, low_inclusive=False)
    return -(proportional_gain - 1.0) / proportional_gain


def lyapunov_positivity_bound(proportional_gain: float) -> float:
    """The negative bound q1_b above which V of Eq. (51) is positive (for q != 0), k_p > 1.

    W(q1) -> -inf as q1 -> -1+, rises to its maximum W(q1*) > 0 at the saddle q1* and falls to
    W(0) = 0; q1_b is its zero in (-1, q1*), found with Brent's method. For q1 <= q1_b, V(q1, 0) <= 0:
    Eq. (51) is a Lyapunov function only on q1 > q1_b (local stability), not for all q as printed.
    """
    q_star = lyapunov_saddle(proportional_gain)
    lo = -1.0 + 1e-15
    return brentq(lambda q: float(_potential(q, proportional_gain)), lo, q_star, xtol=1e-15, rtol=1e-14)
