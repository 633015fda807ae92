"""Thrust-vector laws: the propulsive acceleration of an E-sail in the local RTN frame.

Each law is a frozen dataclass with one method,
``acceleration_rtn(attitude_rtn, throttle, r_m) -> 3-vector (m/s^2)``, where ``attitude_rtn`` is a
unit vector in the radial-transverse-normal frame (see :mod:`esail_opt.physics.attitude_frames`),
``throttle`` in [0, 1] scales the tether voltage (force per length) and ``r_m`` is the Sun distance.
The same method takes CasADi symbols (for the optimizer) and floats or ``(3, n)`` arrays (for the
propagator).

``characteristic_acceleration_m_s2`` a_c is the acceleration of the Sun-facing sail at full voltage
at ``reference_distance_m`` (1 au by default); it scales with (r0/r)^radial_exponent:

* :class:`ConeModel` - Mengali et al. (2008): magnitude a_c (r0/r)^k along the commanded direction,
  which the optimizer keeps within ``max_cone_angle_rad`` of the Sun line; k = 7/6 by default;
* :class:`FlatSail` - Bassetto et al. (2019), Eq. (7); the attitude is the sail normal;
* :class:`ShapedSail` - Bassetto et al. (2019), Eqs. (2)-(3), shape coefficients P, M;
* :class:`ConedSail` - Toivanen & Janhunen (2017): the coned sail with torque-free voltage
  modulation (Eqs. 33, 37-38), force ratio k of Eq. (22) given at r0 and scaled with the force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from esail_opt import backend as bk
from esail_opt.physics import coned_sail as cs
from esail_opt.physics.attitude_frames import radial_unit_rtn
from esail_opt.physics.shaped_sail import shaped_sail_thrust, shaped_sail_torque
from esail_opt.physics.solar_wind import power_law_factor
from esail_opt.units import AU_M

# Smoothing of sqrt(1 - c^2) at the Sun-facing attitude, so that derivatives stay finite.
_SIN_EPS = 1e-14


def _check_common(a_c: float, exponent: float, r0: float) -> None:
    bk.check_range("characteristic_acceleration_m_s2", a_c, 0.0, 0.1, low_inclusive=False, unit="m/s^2")
    bk.check_range("radial_exponent", exponent, 0.0, 3.0)
    bk.check_range("reference_distance_m", r0, 0.0, None, low_inclusive=False, unit="m")


def _check_inputs(throttle, r_m) -> None:
    bk.check_range("throttle", throttle, 0.0, 1.0)
    bk.check_range("r_m", r_m, 0.0, None, low_inclusive=False, unit="m")


@dataclass(frozen=True)
class ConeModel:
    """Classical E-sail cone model (Mengali et al. 2008): thrust along a direction in a cone.

    The attitude is the thrust direction itself; ``max_cone_angle_rad`` is the half-angle of the
    allowed cone about the Sun line (imposed by the optimizer as a path constraint).
    """

    characteristic_acceleration_m_s2: float
    radial_exponent: float = 7.0 / 6.0
    max_cone_angle_rad: float = math.radians(35.0)
    reference_distance_m: float = AU_M

    def __post_init__(self) -> None:
        _check_common(self.characteristic_acceleration_m_s2, self.radial_exponent, self.reference_distance_m)
        bk.check_range("max_cone_angle_rad", self.max_cone_angle_rad, 0.0, math.pi / 2.0)

    def magnitude_m_s2(self, throttle, r_m):
        """Acceleration magnitude throttle a_c (r0/r)^k (m/s^2)."""
        _check_inputs(throttle, r_m)
        return (
            throttle
            * self.characteristic_acceleration_m_s2
            * power_law_factor(r_m, self.radial_exponent, self.reference_distance_m)
        )

    def acceleration_rtn(self, attitude_rtn, throttle, r_m):
        return bk.scale(self.magnitude_m_s2(throttle, r_m), attitude_rtn)


@dataclass(frozen=True)
class ShapedSail:
    """Axisymmetric shaped E-sail, Bassetto et al. (2019) Eqs. (2)-(3); attitude = spin axis (normal).

    a_c = N L sigma u / m at r0; sigma ~ 1/r (Eq. 4) gives the default radial exponent 1.
    """

    characteristic_acceleration_m_s2: float
    p_coefficient: float = 1.0
    m_coefficient: float = 0.0
    radial_exponent: float = 1.0
    reference_distance_m: float = AU_M

    def __post_init__(self) -> None:
        _check_common(self.characteristic_acceleration_m_s2, self.radial_exponent, self.reference_distance_m)
        bk.check_range("p_coefficient", self.p_coefficient, 0.0, 1.0)
        bk.check_range("m_coefficient", self.m_coefficient, 0.0, 1.0)

    def _scale(self, throttle, r_m):
        _check_inputs(throttle, r_m)
        return (
            throttle
            * self.characteristic_acceleration_m_s2
            * power_law_factor(r_m, self.radial_exponent, self.reference_distance_m)
        )

    def acceleration_rtn(self, attitude_rtn, throttle, r_m):
        return shaped_sail_thrust(self._scale(throttle, r_m), self.p_coefficient, radial_unit_rtn(), attitude_rtn)

    def torque_per_mass_rtn(self, attitude_rtn, throttle, r_m, length_m):
        """Propulsive torque divided by the spacecraft mass (N m / kg = m^2/s^2), Eq. (3)."""
        return shaped_sail_torque(
            self._scale(throttle, r_m), length_m, self.m_coefficient, radial_unit_rtn(), attitude_rtn
        )


@dataclass(frozen=True)
class FlatSail(ShapedSail):
    """Flat E-sail, Bassetto et al. (2019) Eq. (7): F = 1/2 N L sigma u [r + (r . n) n]."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.p_coefficient != 1.0 or self.m_coefficient != 0.0:
            raise ValueError(
                f"FlatSail has p_coefficient = 1 and m_coefficient = 0; got {self.p_coefficient}, "
                f"{self.m_coefficient}: use ShapedSail for a shaped sail"
            )


@dataclass(frozen=True)
class ConedSail:
    """Realistic coned E-sail with torque-free voltage modulation (Toivanen & Janhunen 2017).

    ``force_ratio_k`` is k of Eq. (22) at r0 and full voltage; it scales with the force per length
    (throttle times the radial factor) at a fixed spin rate. The coning tangent is
    u_s = -k cos(alpha) (Eq. 24, signed), the modulation amplitude the exact root of Eq. (38), and the
    thrust the azimuthal integral of Eq. (33). a_c is N xi L v / m at r0.
    """

    characteristic_acceleration_m_s2: float
    force_ratio_k: float = 0.1
    radial_exponent: float = 1.0
    reference_distance_m: float = AU_M

    def __post_init__(self) -> None:
        _check_common(self.characteristic_acceleration_m_s2, self.radial_exponent, self.reference_distance_m)
        bk.check_range("force_ratio_k", self.force_ratio_k, 0.0, 1.0)

    def acceleration_rtn(self, attitude_rtn, throttle, r_m):
        _check_inputs(throttle, r_m)
        factor = throttle * power_law_factor(r_m, self.radial_exponent, self.reference_distance_m)
        r_hat = radial_unit_rtn()
        c = bk.dot(r_hat, attitude_rtn)
        s = bk.sqrt(bk.fmax(1.0 - c * c, 0.0) + _SIN_EPS)
        u_s = cs.signed_coning_tangent(self.force_ratio_k * factor, c)
        x, z = cs.coned_thrust_coefficients(c, s, u_s)  # torque-free modulation, Eqs. (33), (37)-(38)
        # F = -X r_hat + (c X - Z) n  (sail frame z = -n, x = (c n - r_hat)/sin alpha)
        a = self.characteristic_acceleration_m_s2 * factor
        return bk.add(bk.scale(-a * x, r_hat), bk.scale(a * (c * x - z), attitude_rtn))


ThrustLaw = ConeModel | ShapedSail | FlatSail | ConedSail
"""The shipped laws; :mod:`esail_opt.physics.laws` registers them (and any other) by name."""
