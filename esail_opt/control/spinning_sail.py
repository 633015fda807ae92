"""The axisymmetric spinning E-sail of Bassetto, Mengali & Quarta (2019): its tethers, inertia and shape.

:class:`SpinningSail` holds what the attitude dynamics (:mod:`esail_opt.control.attitude`), the
modulation models (:mod:`esail_opt.control.modulation`) and the plan check need: N tethers of length
L, the transverse inertia and inertia parameter, the spin rate, sigma of Eq. (4), and the shape
coefficients P and M of the logarithmic tether shape at that spin rate (Eqs. 1, 5, 6, 10, 11;
:mod:`esail_opt.physics.log_shape`). For L = 2 km at 40 rph that gives M = 0.0053, not the 0.0026
printed after Eq. (44) (see the module docstring of :mod:`esail_opt.control.attitude`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from esail_opt.backend import check_range
from esail_opt.errors import PhysicalRangeError
from esail_opt.physics import log_shape as ls
from esail_opt.physics import tether_shape as ts
from esail_opt.physics.thrust_law import sigma_design_kg_m_s
from esail_opt.units import RPH_RAD_S

__all__ = ["SpinningSail"]


@dataclass(frozen=True)
class SpinningSail:
    """An axisymmetric spinning E-sail with logarithmic tether shape (Bassetto Eqs. 1-15, 41).

    Defaults are the example of Bassetto et al. after their Eq. (44): N = 500 tethers of L = 2 km,
    I_t = 1000 kg m^2, lambda = -1/2, 40 rph, sigma of Eq. (4) at 20 kV, u = 400 km/s,
    rho = 1e-5 kg/m.

    Attributes
    ----------
    tethers
        Number of tethers N (> 2, Bassetto Sec. "Mathematical Preliminaries").
    length_m
        Tether arc length L, m (Eq. 1).
    transverse_inertia_kg_m2
        Transverse moment of inertia I_t, kg m^2.
    inertia_parameter
        lambda = (I_t - I_z) / I_t of Eq. (41), in [-1, 1) (an axisymmetric body has I_z <= 2 I_t).
    spin_rate_rad_s
        Spin rate omega, rad/s (a constant of the motion, Eq. 40).
    sigma_kg_m_s
        Design parameter sigma of Eq. (4), kg/m/s (sigma u is the force per length).
    wind_speed_m_s
        Solar wind speed u, m/s.
    linear_density_kg_m
        Tether linear density rho, kg/m (enters b of Eq. 11 and the force ratio of T&J 2017 Eq. 22).
    remote_unit_mass_kg
        Tip mass per tether for the force ratio k of T&J 2017 Eq. (22) (Bassetto has none).
    m_coefficient_override
        Shape coefficient M to use instead of the log-shape value (e.g. the printed 0.0026).
    """

    tethers: int = 500
    length_m: float = 2000.0
    transverse_inertia_kg_m2: float = 1000.0
    inertia_parameter: float = -0.5
    spin_rate_rad_s: float = 40.0 * RPH_RAD_S
    sigma_kg_m_s: float = float(sigma_design_kg_m_s(20e3))
    wind_speed_m_s: float = 400e3
    linear_density_kg_m: float = 1e-5
    remote_unit_mass_kg: float = 0.0
    m_coefficient_override: float | None = None

    def __post_init__(self) -> None:
        check_range("tethers", self.tethers, 3.0)
        check_range("length_m", self.length_m, 0.0, low_inclusive=False, unit="m")
        check_range("transverse_inertia_kg_m2", self.transverse_inertia_kg_m2, 0.0, low_inclusive=False, unit="kg m^2")
        check_range("inertia_parameter", self.inertia_parameter, -1.0, 1.0, high_inclusive=False)
        check_range("spin_rate_rad_s", self.spin_rate_rad_s, 0.0, low_inclusive=False, unit="rad/s")
        check_range("sigma_kg_m_s", self.sigma_kg_m_s, 0.0, low_inclusive=False, unit="kg/m/s")
        check_range("wind_speed_m_s", self.wind_speed_m_s, 0.0, low_inclusive=False, unit="m/s")
        check_range("linear_density_kg_m", self.linear_density_kg_m, 0.0, low_inclusive=False, unit="kg/m")
        check_range("remote_unit_mass_kg", self.remote_unit_mass_kg, 0.0, unit="kg")
        if self.m_coefficient_override is not None:
            check_range("m_coefficient_override", self.m_coefficient_override, 0.0, 1.0)
        else:
            self._check_log_shape_spin()

    def _check_log_shape_spin(self) -> None:
        """The log shape of Eq. (10) needs omega > omega_min = sqrt(5 sigma u / (rho x_t)), Eq. (9)."""
        try:
            x_t = self.tip_distance_m
        except PhysicalRangeError as exc:
            raise PhysicalRangeError(f"spin_rate_rad_s = {self.spin_rate_rad_s:g} rad/s: {exc}") from None
        omega_min = math.sqrt(5.0 * self.sigma_kg_m_s * self.wind_speed_m_s / (self.linear_density_kg_m * x_t))
        if self.spin_rate_rad_s <= omega_min:
            raise PhysicalRangeError(
                f"spin_rate_rad_s = {self.spin_rate_rad_s:g} rad/s "
                f"({self.spin_rate_rad_s / RPH_RAD_S:.3g} rph) is below omega_min = {omega_min:g} rad/s "
                f"({omega_min / RPH_RAD_S:.3g} rph) of Bassetto Eq. (9): the logarithmic tether shape "
                f"does not hold; allowed: spin_rate_rad_s > {omega_min:g} rad/s"
            )

    # --- inertia and forces -----------------------------------------------------------------------
    @property
    def axial_inertia_kg_m2(self) -> float:
        """I_z = I_t (1 - lambda), kg m^2 (Eq. 41)."""
        return self.transverse_inertia_kg_m2 * (1.0 - self.inertia_parameter)

    @property
    def tether_axial_inertia_kg_m2(self) -> float:
        """Axial inertia of the tethers alone as straight radial rods with tip masses, N (rho L^3/3 + m_ru L^2).

        A floor for I_z of a real sail; Bassetto's I_t = 1000 kg m^2 lies far below it for their
        N = 500, L = 2 km, rho = 1e-5 kg/m (about 1.3e7 kg m^2).
        """
        per_tether = self.linear_density_kg_m * self.length_m**3 / 3.0
        per_tether += self.remote_unit_mass_kg * self.length_m**2
        return self.tethers * per_tether

    @property
    def force_scale_n(self) -> float:
        """N L sigma u, N: the thrust of the Sun-facing flat sail (Eqs. 2, 16)."""
        return self.tethers * self.length_m * self.sigma_kg_m_s * self.wind_speed_m_s

    @property
    def reference_length_m(self) -> float:
        """b = 2 sigma u / (rho omega^2), m (Eq. 11)."""
        return ls.log_shape_reference_length(
            self.sigma_kg_m_s, self.wind_speed_m_s, self.linear_density_kg_m, self.spin_rate_rad_s
        )

    @cached_property
    def tip_distance_m(self) -> float:
        """x_t of the log-shaped tether of arc length L (Eq. 1 solved for x_t), m."""
        return ls.tip_distance_for_length(
            self.length_m, self.sigma_kg_m_s, self.wind_speed_m_s, self.linear_density_kg_m, self.spin_rate_rad_s
        )

    @cached_property
    def _shape(self) -> tuple[float, float, float]:
        return ls.shape_coefficients(self.tip_distance_m, self.reference_length_m)

    @property
    def p_coefficient(self) -> float:
        """Shape coefficient P of Eq. (5) for the log shape (1 with an override of M)."""
        return 1.0 if self.m_coefficient_override is not None else self._shape[1]

    @property
    def m_coefficient(self) -> float:
        """Shape coefficient M of Eq. (6) (log shape, Eqs. 10-11) or the override."""
        if self.m_coefficient_override is not None:
            return float(self.m_coefficient_override)
        return self._shape[2]

    @property
    def torque_coefficient_n_m(self) -> float:
        """C = 1/2 M N L^2 sigma u, N m: |T| = C sin(alpha_n) (Eq. 3)."""
        return 0.5 * self.m_coefficient * self.force_scale_n * self.length_m

    @property
    def h(self) -> float:
        """h of Eq. (41) with the shape coefficient M: h = M N L^2 sigma u (1 - lambda) / (2 I_z omega^2).

        Eq. (41) itself writes ``ln(2) b / L`` for M (the small-slope Eq. 14); see :attr:`h_eq41`.
        """
        return self.torque_coefficient_n_m / (self.transverse_inertia_kg_m2 * self.spin_rate_rad_s**2)

    @property
    def h_eq41(self) -> float:
        """h exactly as printed in Eq. (41): ln(2) b N L sigma u (1 - lambda) / (2 I_z omega^2)."""
        b = self.reference_length_m
        return (
            math.log(2.0)
            * b
            * self.force_scale_n
            * (1.0 - self.inertia_parameter)
            / (2.0 * self.axial_inertia_kg_m2 * self.spin_rate_rad_s**2)
        )

    @property
    def force_ratio_k(self) -> float:
        """k of T&J 2017 Eq. (22) with xi v = sigma u (force ratio of sail to centrifugal force)."""
        return ts.force_ratio(
            self.length_m,
            self.sigma_kg_m_s * self.wind_speed_m_s,
            self.linear_density_kg_m,
            self.remote_unit_mass_kg,
            self.spin_rate_rad_s,
        )
