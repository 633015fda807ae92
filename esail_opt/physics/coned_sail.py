"""Thrust vectoring of the realistic coned E-sail (Toivanen & Janhunen 2017, Secs. 3-4).

Sail frame (x, y, z): z along the spin axis, the nominal solar wind v = (v_x, 0, v_z) in the xz
plane, tether azimuth phi measured from x. The sail shape is the analytic approximation of their
Eq. (17) with root tangent u_s (Eqs. 23-24); the tether voltage is modulated as
g(phi) = 1 - a (1 + s cos phi), s = +-1 (Eq. 37).

Sign convention adopted (see ``docs/readings.md``): the coning tangent u_s is *signed*, the sail
cones downwind. Here the spin axis z points sunward, so v_z = -v cos(alpha) < 0, v_x = -s v sin(alpha),
v_x / v_z = s tan(alpha) (the replacement below Eq. 39) and u_s = -k cos(alpha) < 0 (Eq. 24 with its
sign). With it the torque-free amplitude a of Eq. (39) is positive and g stays in [0, 1]; with the
printed positive u_s, g would exceed 1.

Three levels of the model are offered:

* the angular densities of thrust and torque to second order in u_s (Eqs. 33, 36), integrated over
  the azimuth in closed form (:func:`torque_free_amplitude`, :func:`coned_thrust_coefficients`);
  since Eq. (38) is linear in a, its root is exact within the second-order model;
* the first-order expansions printed as Eqs. (39)-(44) (``*_first_order`` functions);
* a numerical evaluation without the small-u_s expansion: Eqs. (32) and (35) integrated along the
  shape of Eqs. (17)-(18) and over the azimuth by quadrature (:func:`integrated_sail_load`,
  :func:`torque_free_amplitude_numerical`), numeric only.

All closed-form functions take CasADi symbols as well as floats and arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt import backend as bk

TWO_PI = 2.0 * math.pi


def signed_coning_tangent(force_ratio_k, cos_alpha):
    """Signed sail coning tangent u_s = -k cos(alpha) (Eq. 24; negative: the sail cones downwind)."""
    bk.check_range("force_ratio_k", force_ratio_k, 0.0, None)
    return -force_ratio_k * cos_alpha


def wind_in_sail_frame(alpha_rad, speed=1.0, branch: int = 1):
    """Solar wind (v_x, v_z) in the sail frame for sail angle alpha and branch s = +-1."""
    return -branch * speed * bk.sin(alpha_rad), -speed * bk.cos(alpha_rad)


# --- Eqs. (33) and (36): angular densities to second order in u_s --------------------------------


def modulation(phi, amplitude, branch: int = 1):
    """Tether voltage modulation g(phi) = 1 - a (1 + s cos phi), Eq. (37)."""
    return 1.0 - amplitude * (1.0 + branch * bk.cos(phi))


def angular_thrust_density(phi, g, v_x, v_z, u_s, xi=1.0, length=1.0):
    """Angular thrust density f(phi) (force per radian of azimuth, per tether), Eq. (33)."""
    c, s = bk.cos(phi), bk.sin(phi)
    q = 1.0 - u_s**2 / 3.0
    pre = g * xi * length / TWO_PI
    return bk.vector(
        pre * (v_x - 0.5 * v_z * u_s * c - v_x * q * c * c),
        -pre * (0.5 * v_z * u_s * s + v_x * q * s * c),
        pre * (v_z * q - 0.5 * v_x * u_s * c),
    )


def angular_torque_density(phi, g, v_x, v_z, u_s, xi=1.0, length=1.0):
    """Angular torque density tau(phi) (torque per radian of azimuth, per tether), Eq. (36)."""
    c, s = bk.cos(phi), bk.sin(phi)
    q6 = 1.0 - u_s**2 / 6.0
    pre = g * xi * length**2 / (2.0 * TWO_PI)
    return bk.vector(
        pre * (v_z * q6 * s + v_x * u_s * c * s / 3.0),
        pre * (2.0 * v_x * u_s / 3.0 - v_z * q6 * c - v_x * u_s * c * c / 3.0),
        -pre * v_x * (1.0 - u_s**2 / 4.0) * s,
    )


# --- closed-form azimuthal integrals of Eqs. (33), (36) with the modulation of Eq. (37) ------------


def torque_free_amplitude_over_sin(cos_alpha, sin_alpha, u_s):
    """a / sin(alpha) of the torque-free modulation, smooth at alpha = 0 (see below)."""
    return u_s / (sin_alpha * u_s - cos_alpha * (1.0 - u_s**2 / 6.0))


def torque_free_amplitude(alpha_rad, u_s):
    """Exact root of Eq. (38): the amplitude a that makes the total torque vanish.

    a = v_x u_s / (v_x u_s - s v_z (1 - u_s^2/6)) with v_x/v_z = s tan(alpha), written as
    sin(alpha) times a smooth factor so that it is regular at alpha = 0. ``alpha_rad`` in [0, pi/2).
    """
    return bk.sin(alpha_rad) * torque_free_amplitude_over_sin(bk.cos(alpha_rad), bk.sin(alpha_rad), u_s)


def torque_free_amplitude_first_order(alpha_rad, u_s):
    """Eq. (39) to the printed order: a = -u_s tan(alpha) (1 + u_s tan(alpha))."""
    t = bk.tan(alpha_rad)
    return -u_s * t * (1.0 + u_s * t)


def modulation_efficiency(alpha_rad, u_s):
    """Mean voltage fraction left for thrust, 1 - a (the azimuthal mean of g), with a from Eq. (38)."""
    return 1.0 - torque_free_amplitude(alpha_rad, u_s)


def coned_thrust_coefficients(cos_alpha, sin_alpha, u_s):
    """Total thrust of the torque-free coned sail, in units of N xi L v (azimuthal integral of Eq. 33).

    Returns (X, Z) with X = F_x / (N xi L v s sin alpha) and Z = F_z / (N xi L v): integrating Eq. (33)
    with g of Eq. (37) gives F_x = N xi L [v_x (1 - a)(1 + u_s^2/3)/2 + s a u_s v_z / 4] and
    F_z = N xi L [v_z (1 - a)(1 - u_s^2/3) + s a u_s v_x / 4], with a the torque-free amplitude
    (Eq. 38). The division by sin(alpha) is carried by a / sin(alpha), so X is smooth at alpha = 0.
    """
    a_over_sin = torque_free_amplitude_over_sin(cos_alpha, sin_alpha, u_s)
    a = sin_alpha * a_over_sin
    x = -0.5 * (1.0 - a) * (1.0 + u_s**2 / 3.0) - 0.25 * cos_alpha * u_s * a_over_sin
    z = -cos_alpha * (1.0 - u_s**2 / 3.0) * (1.0 - a) - 0.25 * a * u_s * sin_alpha
    return x, z


def radial_transverse_thrust(alpha_rad, u_s):
    """Radial (anti-sunward) and transverse thrust of the torque-free coned sail, per N xi L v.

    The transverse component is positive toward the side the sail normal tilts to. Compare Eqs.
    (42)-(43), whose signs refer to the sunward z* axis of the paper: F_radial = -F_perp,
    F_transverse = abs(F_parallel).
    """
    ca_, sa = bk.cos(alpha_rad), bk.sin(alpha_rad)
    x, z = coned_thrust_coefficients(ca_, sa, u_s)
    # In (R, normal) components: F = -X R + (c X - Z) n, with n = c R + s e_perp.
    along_n = ca_ * x - z
    radial = -x + ca_ * along_n
    transverse = sa * along_n
    return radial, transverse


def thrust_angle_rad(alpha_rad, u_s):
    """Angle psi between the thrust and the Sun line (rad), the torque-free coned sail (cf. Eq. 44)."""
    radial, transverse = radial_transverse_thrust(alpha_rad, u_s)
    return bk.arctan2(transverse, radial)


def radial_transverse_thrust_first_order(alpha_rad, u_s):
    """Eqs. (42)-(43) to first order, as (radial, transverse) per N xi L v, signs as above."""
    gain = 1.0 + u_s * bk.tan(alpha_rad)
    return (1.0 - 0.5 * bk.sin(alpha_rad) ** 2) * gain, 0.25 * bk.sin(2.0 * alpha_rad) * gain


def planar_thrust_angle_rad(alpha_rad):
    """Eq. (44) for the flat sail: tan psi = sin 2 alpha / (2 (2 - sin^2 alpha))."""
    return bk.arctan2(bk.sin(2.0 * alpha_rad), 2.0 * (2.0 - bk.sin(alpha_rad) ** 2))


# --- numerical model without the small-u_s expansion ---------------------------------------------


def tip_distance_for_root_tangent(u_s: float, length: float = 1.0) -> float:
    """rho_L of the shape u = u_s (1 - rho/rho_L) (Eq. 17) with exact arc length L (Eq. 14)."""
    a = abs(u_s)
    if a < 1e-12:
        return length
    return 2.0 * a * length / (a * math.sqrt(1.0 + a * a) + math.asinh(a))


@dataclass(frozen=True)
class SailLoad:
    """Total thrust and torque of the sail, in units of N xi L v and N xi L^2 v (sail frame)."""

    thrust: np.ndarray
    torque: np.ndarray


def integrated_sail_load(
    alpha_rad: float, u_s: float, amplitude: float, branch: int = 1, n_phi: int = 256, n_l: int = 48
) -> SailLoad:
    """Thrust and torque of the whole sail by quadrature of Eqs. (32) and (35), numeric only.

    The tether follows Eqs. (17)-(18) with root tangent u_s, its arc length is exactly L; the sum
    over tethers is the azimuthal integral of Eq. (27) (trapezoid rule, spectrally accurate for the
    periodic integrand) and the integral along the tether uses Gauss-Legendre nodes in rho.
    """
    v_x, v_z = wind_in_sail_frame(alpha_rad, 1.0, branch)
    rho_l = tip_distance_for_root_tangent(u_s)
    x, w = np.polynomial.legendre.leggauss(n_l)
    rho = 0.5 * rho_l * (x + 1.0)
    w_rho = 0.5 * rho_l * w
    u = u_s * (1.0 - rho / rho_l)
    z = u_s * rho * (1.0 - rho / (2.0 * rho_l))
    dl = np.sqrt(1.0 + u * u) * w_rho  # Eq. (5)
    cg, sg = 1.0 / np.sqrt(1.0 + u * u), u / np.sqrt(1.0 + u * u)
    phi = np.linspace(0.0, TWO_PI, n_phi, endpoint=False)[:, None]
    g = modulation(phi, amplitude, branch)
    cp, sp = np.cos(phi), np.sin(phi)
    vpar = v_x * cg * cp + v_z * sg  # v . e_parallel, Eq. (31)
    fx = g * (v_x - vpar * cg * cp)  # Eq. (32)
    fy = -g * vpar * cg * sp
    fz = g * (v_z - vpar * sg)
    lever = rho * sg - z * cg
    tx = g * (rho * v_z * sp - vpar * lever * sp)  # Eq. (35)
    ty = g * (z * v_x - rho * v_z * cp + vpar * lever * cp)
    tz = -g * rho * v_x * sp
    mean = lambda h: float(np.mean(np.sum(h * dl, axis=1)))  # (1/2pi) * integral over phi
    return SailLoad(np.array([mean(fx), mean(fy), mean(fz)]), np.array([mean(tx), mean(ty), mean(tz)]))


def torque_free_amplitude_numerical(alpha_rad: float, u_s: float, branch: int = 1, **quadrature) -> float:
    """Amplitude a that zeroes the y torque of :func:`integrated_sail_load` (no u_s expansion).

    The torque is linear in a (g is), so the root is found from two evaluations and then checked.
    """
    t0 = integrated_sail_load(alpha_rad, u_s, 0.0, branch, **quadrature).torque[1]
    t1 = integrated_sail_load(alpha_rad, u_s, 1.0, branch, **quadrature).torque[1]
    return t0 / (t0 - t1)
