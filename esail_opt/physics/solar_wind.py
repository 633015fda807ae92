"""Radial scaling of the solar wind and of the E-sail acceleration.

Toivanen & Janhunen (2009), Sec. 3: density n ~ r^-2, constant speed, electron temperature
T_e ~ r^(-1/3) (Sittler & Scudder 1980). Their Eq. (1), a ~ r^(-7/6), is a fit (after Mengali et al.
2008); the physical law (Eq. 3 with the scaled wind) decays a little faster because of the logarithm
(see ``docs/readings.md``). Both the fitted power laws and the physical law are offered.
"""

from __future__ import annotations

from dataclasses import dataclass

from esail_opt import backend as bk
from esail_opt.units import AU_M

#: Exponent of the fitted law of Mengali et al. (2008), T&J (2009) Eq. (1).
MENGALI_EXPONENT = 7.0 / 6.0
DENSITY_EXPONENT = 2.0
SPEED_EXPONENT = 0.0
ELECTRON_TEMPERATURE_EXPONENT = 1.0 / 3.0


@dataclass(frozen=True)
class SolarWind:
    """Solar wind plasma state: density (m^-3), speed (m/s) and electron temperature (eV).

    The default is the design wind of Toivanen & Janhunen (2009), Sec. 4, at 1 au.
    """

    density_m3: float = 3.4e6
    speed_m_s: float = 421.0e3
    electron_temperature_ev: float = 12.15

    def __post_init__(self) -> None:
        bk.check_range("density_m3", self.density_m3, 0.0, None, low_inclusive=False, unit="m^-3")
        bk.check_range("speed_m_s", self.speed_m_s, 0.0, None, low_inclusive=False, unit="m/s")
        bk.check_range(
            "electron_temperature_ev", self.electron_temperature_ev, 0.0, None, low_inclusive=False, unit="eV"
        )

    def at_distance(self, r_m, r0_m: float = AU_M) -> tuple:
        """The wind at Sun distance ``r_m`` when ``self`` holds at ``r0_m``: (n, v, T_e).

        Returns a tuple rather than a SolarWind so that ``r_m`` may be a CasADi symbol.
        """
        bk.check_range("r_m", r_m, 0.0, None, low_inclusive=False, unit="m")
        x = r0_m / r_m
        return (
            self.density_m3 * x**DENSITY_EXPONENT,
            self.speed_m_s * x**SPEED_EXPONENT,
            self.electron_temperature_ev * x**ELECTRON_TEMPERATURE_EXPONENT,
        )


def power_law_factor(r_m, exponent, r0_m: float = AU_M):
    """Fitted radial factor (r0/r)^exponent: 7/6 for Mengali et al. (2008), 1 for sigma ~ 1/r."""
    bk.check_range("r_m", r_m, 0.0, None, low_inclusive=False, unit="m")
    return (r0_m / r_m) ** exponent


def physical_acceleration_factor(r_m, design, wind: SolarWind = SolarWind(), r0_m: float = AU_M):
    """a(r)/a(r0) from the thrust law (T&J 2009 Eq. 3) with the radially scaled wind.

    The power unit is taken to keep its design point: solar power and OML current both fall as
    r^-2, so the reference density of Eq. (7) scales with the wind density and the voltage stays
    at V0 when it did at r0.

    Parameters
    ----------
    r_m
        Sun distance (m), float, array or CasADi symbol.
    design
        :class:`esail_opt.physics.thrust_law.SailDesign`.
    wind
        Wind at ``r0_m``.
    """
    from esail_opt.physics.thrust_law import power_limited_voltage_v, thrust_per_length_n_m

    n, v, te = wind.at_distance(r_m, r0_m)
    n0 = design.reference_density_m3 * (r0_m / r_m) ** DENSITY_EXPONENT
    f = thrust_per_length_n_m(power_limited_voltage_v(design.max_voltage_v, n0, n), n, v, te, design.radius_m)
    f0 = thrust_per_length_n_m(
        power_limited_voltage_v(design.max_voltage_v, design.reference_density_m3, wind.density_m3),
        wind.density_m3,
        wind.speed_m_s,
        wind.electron_temperature_ev,
        design.radius_m,
    )
    return f / f0
