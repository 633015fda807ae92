"""How a plan's thrust responds to the real solar wind (Toivanen & Janhunen 2009, Eqs. 2-7).

A plan is optimized for a nominal acceleration a_c at 1 au. The spacecraft that flies it carries a
physical sail: maximum voltage V0, a payload fraction solved so that at V0 in the design wind it
gives a_c (1 + margin) (the thrust margin the active navigation spends), and the nominal voltage
V_nom that gives exactly a_c in the design wind. In a wind (n, v) with commanded voltage V, the power
unit holds min(V, V0 (n0/n)^(2/3)) (Eq. 7) and the acceleration is that of Eqs. (2)-(3). The ratio to
a_c scales the plan's thrust-vector law, keeping its direction and its radial law; like the paper,
the wind measured at 1 au is applied at the spacecraft's time, whatever its position.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from esail_opt import backend as bk
from esail_opt.errors import PlanError
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.physics.solar_wind import SolarWind
from esail_opt.physics.thrust_law import SailDesign, acceleration_m_s2, power_limited_voltage_v, thrust_per_length_n_m

VOLTAGE_TOL_V = 1e-6  # the nominal voltage is found to this


def _increasing_root(f, low: float, high: float, tol: float) -> float:
    """The root of an increasing ``f`` in [low, high] (f(low) < 0 < f(high)) by bisection, to ``tol``.

    About 40 halvings for a voltage: cheaper than importing scipy for one root on every command's path.
    """
    while high - low > tol:
        mid = 0.5 * (low + high)
        if f(mid) < 0.0:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


@dataclass(frozen=True)
class SailInWind:
    """A physical sail sized for a plan's a_c with a thrust margin."""

    design: SailDesign
    nominal_voltage_v: float
    nominal_acceleration_m_s2: float
    electron_temperature_ev: float = DESIGN_WIND.electron_temperature_ev

    @classmethod
    def for_acceleration(
        cls, a_c_m_s2: float, max_voltage_v: float = 40e3, margin: float = 0.4, wind: SolarWind = DESIGN_WIND
    ) -> "SailInWind":
        """Size the payload fraction for a_c (1 + margin) at V0 in ``wind``; find V_nom for a_c."""
        if not 0.0 <= margin <= 5.0:
            raise PlanError(f"thrust margin = {margin!r} is out of range; allowed: [0, 5]")
        base = SailDesign(max_voltage_v=max_voltage_v, reference_density_m3=wind.density_m3)
        design = base.with_payload_for(
            a_c_m_s2 * (1.0 + margin), wind.density_m3, wind.speed_m_s, wind.electron_temperature_ev
        )
        return cls.for_payload_fraction(a_c_m_s2, max_voltage_v, design.payload_fraction, wind)

    @classmethod
    def for_payload_fraction(
        cls, a_c_m_s2: float, max_voltage_v: float, payload_fraction: float, wind: SolarWind = DESIGN_WIND
    ) -> "SailInWind":
        """The sail of payload fraction eta at V0; V_nom gives a_c in ``wind`` (V0 where V0 gives no more)."""
        design = SailDesign(
            max_voltage_v=max_voltage_v, reference_density_m3=wind.density_m3, payload_fraction=payload_fraction
        )
        sail = cls(design, max_voltage_v, a_c_m_s2, wind.electron_temperature_ev)
        f = lambda v: sail.acceleration_m_s2(v, wind.density_m3, wind.speed_m_s) - a_c_m_s2
        if f(max_voltage_v) > 1e-9 * a_c_m_s2:
            sail = cls(
                design, _increasing_root(f, 1.0, max_voltage_v, VOLTAGE_TOL_V), a_c_m_s2, wind.electron_temperature_ev
            )
        return sail

    @property
    def max_voltage_v(self) -> float:
        return self.design.max_voltage_v

    def acceleration_m_s2(self, voltage_v, density_m3, speed_m_s):
        """Acceleration (m/s^2) at commanded voltage V in a wind; V = 0 gives 0 (numbers or CasADi symbols)."""
        if not bk.is_symbolic(voltage_v, density_m3, speed_m_s):
            voltage_v = np.asarray(voltage_v, dtype=float)
        v_held = bk.fmin(
            voltage_v, power_limited_voltage_v(self.max_voltage_v, self.design.reference_density_m3, density_m3)
        )
        safe = bk.fmax(v_held, 500.0)  # below ~1 kV the law is meaningless (and exp overflows); masked below
        f = thrust_per_length_n_m(safe, density_m3, speed_m_s, self.electron_temperature_ev, self.design.radius_m)
        a = acceleration_m_s2(
            f,
            self.design.power_mass_per_length_kg_m,
            self.design.tether_mass_per_length_kg_m,
            self.design.payload_fraction,
        )
        return bk.if_else(v_held > 0.5, a, 0.0)

    def thrust_ratio(self, voltage_v, density_m3, speed_m_s):
        """Acceleration relative to the plan's a_c: the factor applied to the plan's thrust law."""
        return self.acceleration_m_s2(voltage_v, density_m3, speed_m_s) / self.nominal_acceleration_m_s2
