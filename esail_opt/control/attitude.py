"""Attitude dynamics of an axisymmetric spinning E-sail under its propulsive torque.

Bassetto, Mengali & Quarta (2019), "Stability and control of spinning E-sail in heliostationary
orbit", Eqs. (27)-(47) ("Bassetto" below).

Frames. The inertial frame T_I has its z_I axis along the Sun-spacecraft line r_hat; the body frame
T_B has z_B along the spin (symmetry) axis k_hat. T_B is reached from T_I by the rotation sequence
3(psi) -> 1(phi) -> 2(theta), so that ``[r_hat]_B = (-cos phi sin theta, sin phi, cos phi cos theta)``
(Eq. 27). The body angular velocity is ``(Omega_x, Omega_y, omega)``.

Two models of the same rigid body:

* the full nonlinear one (:func:`simulate_attitude`): Euler's equations of the axisymmetric body
  (transverse inertia I_t, axial I_z) driven by the torque of Eq. (3),
  ``T = 1/2 M N L^2 sigma u (k_hat x r_hat)`` (:func:`esail_opt.physics.shaped_sail.shaped_sail_torque`),
  with the exact kinematics of the 3-1-2 Euler angles (Eqs. 31-33 are their linearization),
  integrated with scipy's DOP853 at ``rtol = 1e-12``;
* the linear one of Eqs. (34)-(43) (:func:`linear_attitude`): the state matrix A of Eq. (43), its
  eigenvalues, and the nutation and precession periods that follow from them.

The shape coefficients P and M come from the logarithmic tether shape at the spin rate
(Bassetto Eqs. 1, 5, 6, 10, 11; :mod:`esail_opt.physics.tether_shape`). For L = 2 km at 40 rph that
gives M = 0.0053, not the 0.0026 printed after Eq. (44) (see ``docs/readings.md``); the printed
periods (46 s nutation, about 6.5 min precession) follow from the computed value. The printed value
can be imposed with ``m_coefficient_override`` for comparison.

Periods. In the frame that spins with psi the linear motion is the sum of two circular modes of the
complex angle ``z = phi + i theta`` with signed frequencies sigma_1, sigma_2 (units of omega), the roots
of ``sigma^2 + (1 + lambda) sigma - (h - lambda) = 0`` (Eqs. 34-39 combined). The pitch angle
``alpha_n ~ |z|`` beats at ``|sigma_1 - sigma_2| omega = sqrt((1 - lambda)^2 + 4 h) omega``: this is the
"nutation" oscillation of alpha_n in Bassetto's Fig. 4 (46 s). In the inertial frame the spin axis
``k_x + i k_y = -i z exp(i psi)`` turns with ``sigma_j + 1``; the slow mode is the precession
(about 6.5 min), the fast one the inertial nutation cone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from esail_opt.backend import check_range
from esail_opt.control.spinning_sail import SpinningSail
from esail_opt.errors import PhysicalRangeError
from esail_opt.physics.shaped_sail import shaped_sail_thrust, shaped_sail_torque

__all__ = [
    "LinearAttitude",
    "AttitudeHistory",
    "state_matrix",
    "linear_attitude",
    "linear_response",
    "simulate_attitude",
    "euler_from_pitch_clock",
    "pitch_clock_from_euler",
    "sun_line_in_body",
    "spin_axis_in_inertial",
]

_Z_HAT = np.array([0.0, 0.0, 1.0])
_INTEGRATION_RTOL = 1e-12
_INTEGRATION_ATOL = 1e-14


# --- frames and angles (Eqs. 27-29, 45-47) ---------------------------------------------------------


def sun_line_in_body(phi, theta) -> np.ndarray:
    """[r_hat]_B = (-cos phi sin theta, sin phi, cos phi cos theta), Eq. (27)."""
    phi, theta = np.asarray(phi, float), np.asarray(theta, float)
    return np.stack([-np.cos(phi) * np.sin(theta), np.sin(phi), np.cos(phi) * np.cos(theta)])


def spin_axis_in_inertial(phi, theta, psi) -> np.ndarray:
    """[k_hat]_I, the third row of the 3-1-2 rotation matrix (the brackets of Eqs. 45-47)."""
    phi, theta, psi = (np.asarray(x, float) for x in (phi, theta, psi))
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    return np.stack([st * np.cos(psi) + sf * ct * np.sin(psi), st * np.sin(psi) - sf * ct * np.cos(psi), cf * ct])


def pitch_clock_from_euler(phi, theta) -> tuple[np.ndarray, np.ndarray]:
    """Pitch alpha_n and clock delta_n (rad) of Eq. (28) from the Euler angles.

    ``cos alpha_n = cos phi cos theta``; ``delta_n`` is the angle of ``r_hat`` about z_B from x_B toward
    y_B, in [0, 2 pi): ``sin delta_n = sin phi / sin alpha_n``, ``cos delta_n = -cos phi sin theta /
    sin alpha_n``. (Eq. 29 prints ``cos alpha_n`` in the last denominator; Eq. 28 and the unit norm of
    (cos, sin) need ``sin alpha_n``.)
    """
    r = sun_line_in_body(phi, theta)
    pitch = np.arctan2(np.hypot(r[0], r[1]), r[2])
    clock = np.mod(np.arctan2(r[1], r[0]), 2.0 * math.pi)
    return pitch, clock


def euler_from_pitch_clock(pitch_rad: float, clock_rad: float) -> tuple[float, float]:
    """Euler angles (phi, theta) of a given pitch and clock angle, Eq. (29) inverted.

    ``sin phi = sin alpha_n sin delta_n`` and ``tan theta = -tan alpha_n cos delta_n``.
    """
    check_range("pitch_rad", pitch_rad, 0.0, 0.5 * math.pi, high_inclusive=False, unit="rad")
    phi = math.asin(math.sin(pitch_rad) * math.sin(clock_rad))
    theta = math.atan2(-math.sin(pitch_rad) * math.cos(clock_rad), math.cos(pitch_rad))
    return phi, theta


# --- linear model (Eqs. 34-43) ---------------------------------------------------------------------


def state_matrix(h: float, inertia_parameter: float) -> np.ndarray:
    """A of Eq. (43): d/dt~ [Omega~_x, Omega~_y, phi, theta] = A x, with t~ = omega t (Eq. 42)."""
    check_range("h", h, 0.0)
    check_range("inertia_parameter", inertia_parameter, -1.0, 1.0, high_inclusive=False)
    lam = inertia_parameter
    return np.array(
        [
            [0.0, lam, -h, 0.0],  # Eq. (38)
            [-lam, 0.0, 0.0, -h],  # Eq. (39)
            [1.0, 0.0, 0.0, 1.0],  # Eq. (34)
            [0.0, 1.0, -1.0, 0.0],
        ]
    )  # Eq. (35)


@dataclass(frozen=True)
class LinearAttitude:
    """Eigen-analysis of the linear attitude model of Eq. (43).

    Attributes
    ----------
    state_matrix
        A of Eq. (43) (dimensionless time omega t).
    eigenvalues
        Its four eigenvalues (complex; purely imaginary pairs when stable).
    body_frequencies
        Signed frequencies (sigma_1, sigma_2) of the two circular modes of ``phi + i theta`` in the
        spinning frame, in units of omega (positive: same sense as the spin), sigma_1 > sigma_2.
    spin_rate_rad_s
        omega, to make the periods dimensional.
    """

    state_matrix: np.ndarray
    eigenvalues: np.ndarray
    body_frequencies: tuple[float, float]
    spin_rate_rad_s: float

    @property
    def stable(self) -> bool:
        """All eigenvalues on the imaginary axis (Routh-Hurwitz, as stated below Eq. 43)."""
        return bool(np.all(np.abs(self.eigenvalues.real) < 1e-9 * np.abs(self.eigenvalues).max()))

    @property
    def nutation_period_s(self) -> float:
        """Period of the pitch oscillation, 2 pi / (|sigma_1 - sigma_2| omega), s (46 s in Fig. 4)."""
        s1, s2 = self.body_frequencies
        return 2.0 * math.pi / (abs(s1 - s2) * self.spin_rate_rad_s)

    @property
    def inertial_frequencies(self) -> tuple[float, float]:
        """Frequencies sigma_j + 1 of the spin axis in T_I, units of omega (k_x + i k_y = -i z e^{i psi})."""
        low, high = sorted((s + 1.0 for s in self.body_frequencies), key=abs)
        return low, high

    @property
    def precession_period_s(self) -> float:
        """Period of the slow inertial mode (precession of the spin axis about r_hat), s."""
        return 2.0 * math.pi / (abs(self.inertial_frequencies[0]) * self.spin_rate_rad_s)

    @property
    def inertial_nutation_period_s(self) -> float:
        """Period of the fast inertial mode (nutation cone of the spin axis in T_I), s."""
        return 2.0 * math.pi / (abs(self.inertial_frequencies[1]) * self.spin_rate_rad_s)


def _signed_mode_frequencies(a: np.ndarray) -> tuple[float, float]:
    """Signed frequencies of phi + i theta from the eigenvectors of A.

    For an eigenvalue i sigma (sigma > 0) with eigenvector v, the real motion Re(v e^{i sigma t})
    turns ``phi + i theta`` as ``exp(+- i sigma t)`` with the sign of Im(v_phi conj(v_theta)).
    """
    values, vectors = np.linalg.eig(a)
    out = []
    for lam_j, v in zip(values, vectors.T):
        if lam_j.imag > 0.0:
            out.append(lam_j.imag * math.copysign(1.0, float(np.imag(v[2] * np.conj(v[3])))))
    if len(out) != 2:
        raise PhysicalRangeError(f"state matrix eigenvalues {values} are not two imaginary pairs")
    return tuple(sorted(out, reverse=True))


def linear_attitude(sail: SpinningSail) -> LinearAttitude:
    """State matrix, eigenvalues and periods of the linear attitude model (Eqs. 41-43)."""
    a = state_matrix(sail.h, sail.inertia_parameter)
    return LinearAttitude(a, np.linalg.eigvals(a), _signed_mode_frequencies(a), sail.spin_rate_rad_s)


def linear_response(
    sail: SpinningSail,
    pitch0_rad: float,
    clock0_rad: float,
    times_s,
    body_rates0_rad_s: tuple[float, float] = (0.0, 0.0),
) -> dict[str, np.ndarray]:
    """Solution x(t) = expm(A omega t) x0 of Eq. (43) from a given pitch and clock angle.

    Returns
    -------
    dict
        ``"time_s"``, ``"phi"``, ``"theta"`` (rad), ``"body_rate_rad_s"`` (2, n) and
        ``"pitch_rad"`` = arccos(cos phi cos theta).
    """
    phi0, theta0 = euler_from_pitch_clock(pitch0_rad, clock0_rad)
    w = sail.spin_rate_rad_s
    x0 = np.array([body_rates0_rad_s[0] / w, body_rates0_rad_s[1] / w, phi0, theta0])
    a = state_matrix(sail.h, sail.inertia_parameter)
    t = np.atleast_1d(np.asarray(times_s, dtype=float))
    x = np.empty((4, t.size))
    dt = np.diff(t)
    if dt.size and np.allclose(dt, dt[0], rtol=1e-12, atol=0.0):  # uniform grid: exact stepping
        step = expm(a * w * dt[0])
        x[:, 0] = expm(a * w * t[0]) @ x0
        for i in range(dt.size):
            x[:, i + 1] = step @ x[:, i]
    else:
        for i, ti in enumerate(t):
            x[:, i] = expm(a * w * ti) @ x0
    return {
        "time_s": t,
        "phi": x[2],
        "theta": x[3],
        "body_rate_rad_s": x[:2] * w,
        "pitch_rad": np.arccos(np.clip(np.cos(x[2]) * np.cos(x[3]), -1.0, 1.0)),
    }


# --- nonlinear model --------------------------------------------------------------------------------


def _euler_angle_rates(phi, theta, rates) -> tuple[float, float, float]:
    """Exact kinematics of the 3-1-2 sequence (their linearization is Eqs. 31-33).

    Omega_x = cos(theta) phi' - sin(theta) cos(phi) psi', Omega_y = theta' + sin(phi) psi',
    omega = sin(theta) phi' + cos(theta) cos(phi) psi', solved for the angle rates.
    """
    wx, wy, wz = rates
    ct, st = math.cos(theta), math.sin(theta)
    phi_dot = ct * wx + st * wz
    psi_dot = (ct * wz - st * wx) / math.cos(phi)
    theta_dot = wy - math.sin(phi) * psi_dot
    return phi_dot, theta_dot, psi_dot


class _RigidSail:
    """Right-hand side of the attitude motion: state (phi, theta, psi, Omega_x, Omega_y, omega)."""

    def __init__(self, sail: SpinningSail):
        self.i_t = sail.transverse_inertia_kg_m2
        self.i_z = sail.axial_inertia_kg_m2
        self.force_scale = sail.force_scale_n
        self.length = sail.length_m
        self.m_coef = sail.m_coefficient
        # Eq. (3) is linear in r_hat for k_hat = z_B: T = G [r_hat]_B, G built column by column
        # from the physics function itself (keeps the right-hand side cheap).
        self.torque_matrix = self.torque_body_of_sun_line(np.eye(3))

    def torque_body_of_sun_line(self, r_body) -> np.ndarray:
        """T in T_B from Eq. (3), k_hat = z_B, for sun-line direction(s) ``r_body`` in T_B."""
        return shaped_sail_torque(self.force_scale, self.length, self.m_coef, r_body, _Z_HAT)

    def torque_body(self, phi, theta) -> np.ndarray:
        """T in T_B from Eq. (3), k_hat = z_B, r_hat of Eq. (27)."""
        return self.torque_body_of_sun_line(sun_line_in_body(phi, theta))

    def __call__(self, _t, y):
        phi, theta, _psi, wx, wy, wz = y
        cf = math.cos(phi)
        tx, ty, tz = self.torque_matrix @ (-cf * math.sin(theta), math.sin(phi), cf * math.cos(theta))
        dphi, dtheta, dpsi = _euler_angle_rates(phi, theta, (wx, wy, wz))
        # Euler's equations of the axisymmetric body (Eqs. 38-40 before linearization)
        return [
            dphi,
            dtheta,
            dpsi,
            (tx + (self.i_t - self.i_z) * wy * wz) / self.i_t,
            (ty - (self.i_t - self.i_z) * wx * wz) / self.i_t,
            tz / self.i_z,
        ]


@dataclass(frozen=True)
class AttitudeHistory:
    """A nonlinear attitude simulation, sampled at ``time_s``.

    Attributes
    ----------
    time_s
        Sample times, s.
    euler_rad
        (3, n) Euler angles phi, theta, psi, rad.
    body_rate_rad_s
        (3, n) angular velocity in T_B (Omega_x, Omega_y, omega), rad/s.
    pitch_rad, clock_rad
        Pitch alpha_n and clock delta_n of Eq. (28), rad.
    spin_axis_inertial
        (3, n) components k_x, k_y, k_z of k_hat in T_I.
    thrust_inertial_n
        (3, n) thrust F_x, F_y, F_z in T_I, N (Eq. 2; Eqs. 45-47 in Euler angles).
    torque_body_n_m
        (3, n) propulsive torque in T_B, N m (Eq. 3).
    energy_j
        Rotational kinetic energy plus the torque potential -C cos(alpha_n), J (a first integral).
    sun_line_momentum_kg_m2_s
        Angular momentum along r_hat (the torque is normal to r_hat: a first integral).
    """

    time_s: np.ndarray
    euler_rad: np.ndarray
    body_rate_rad_s: np.ndarray
    pitch_rad: np.ndarray
    clock_rad: np.ndarray
    spin_axis_inertial: np.ndarray
    thrust_inertial_n: np.ndarray
    torque_body_n_m: np.ndarray
    energy_j: np.ndarray
    sun_line_momentum_kg_m2_s: np.ndarray

    @property
    def pitch_deg(self) -> np.ndarray:
        return np.degrees(self.pitch_rad)

    @property
    def max_pitch_deg(self) -> float:
        return float(self.pitch_deg.max())


def simulate_attitude(
    sail: SpinningSail,
    pitch0_rad: float,
    clock0_rad: float,
    duration_s: float,
    *,
    body_rates0_rad_s: tuple[float, float] = (0.0, 0.0),
    psi0_rad: float = 0.0,
    n_out: int = 2401,
) -> AttitudeHistory:
    """Nonlinear attitude motion of the spinning sail (Euler's equations with Eq. 3's torque).

    Parameters
    ----------
    sail
        The sail (inertia, spin rate, shape coefficients).
    pitch0_rad, clock0_rad
        Initial pitch alpha_n0 in [0, pi/2) and clock delta_n0 (rad), Eq. (28).
    duration_s
        Simulated time, s (> 0).
    body_rates0_rad_s
        Initial (Omega_x, Omega_y), rad/s; the spin omega is ``sail.spin_rate_rad_s``.
    psi0_rad
        Initial psi, rad.
    n_out
        Number of output samples (uniform in time).

    Returns
    -------
    AttitudeHistory
    """
    check_range("duration_s", duration_s, 0.0, low_inclusive=False, unit="s")
    check_range("n_out", n_out, 2.0)
    phi0, theta0 = euler_from_pitch_clock(pitch0_rad, clock0_rad)
    rhs = _RigidSail(sail)
    y0 = [phi0, theta0, psi0_rad, body_rates0_rad_s[0], body_rates0_rad_s[1], sail.spin_rate_rad_s]
    t_eval = np.linspace(0.0, duration_s, int(n_out))
    sol = solve_ivp(
        rhs, (0.0, duration_s), y0, method="DOP853", t_eval=t_eval, rtol=_INTEGRATION_RTOL, atol=_INTEGRATION_ATOL
    )
    if not sol.success:
        raise PhysicalRangeError(f"attitude integration failed: {sol.message}")
    phi, theta, psi, wx, wy, wz = sol.y
    return _history(sail, rhs, sol.t, phi, theta, psi, np.vstack([wx, wy, wz]))


def _history(sail, rhs, t, phi, theta, psi, rates) -> AttitudeHistory:
    pitch, clock = pitch_clock_from_euler(phi, theta)
    k_inertial = spin_axis_in_inertial(phi, theta, psi)
    thrust = shaped_sail_thrust(sail.force_scale_n, sail.p_coefficient, _Z_HAT, k_inertial)  # Eq. (2)
    torque = rhs.torque_body(phi, theta)
    c = sail.torque_coefficient_n_m
    energy = 0.5 * rhs.i_t * (rates[0] ** 2 + rates[1] ** 2) + 0.5 * rhs.i_z * rates[2] ** 2 - c * np.cos(pitch)
    r_body = sun_line_in_body(phi, theta)
    h_body = np.vstack([rhs.i_t * rates[0], rhs.i_t * rates[1], rhs.i_z * rates[2]])
    return AttitudeHistory(
        t,
        np.vstack([phi, theta, psi]),
        rates,
        pitch,
        clock,
        k_inertial,
        thrust,
        torque,
        energy,
        np.sum(h_body * r_body, axis=0),
    )
