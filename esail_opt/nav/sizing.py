"""How big the sail that flies a plan is: its payload fraction, from a margin or as the papers size it.

A plan is optimized for a characteristic acceleration a_c. The spacecraft that flies it keeps the
tether layout and power system of T&J 2009 Table 1 at a maximum voltage V0; only the payload mass
fraction eta changes (T&J 2009 Eq. 2: a = (1 - eta) sigma_F / (sigma_mb + sigma_mt), with the
power-limited voltage of Eq. 7). Four ways to choose eta (:class:`Sizing`):

* ``design-margin`` m: at V0 in the design wind (421 km/s, 3.4 cm^-3) the sail gives a_c (1 + m);
* ``mean-margin`` m: over the hours of the wind record flown, the mean acceleration at V0 is a_c (1 + m);
* ``payload-fraction`` eta: given directly;
* ``paper``: as T&J 2009 size their sails. Passive navigation (Sec. 5): the mean acceleration at V0
  over the record is a_c (mean margin 0; their eta 0.72 at 40 kV and 0.75 at 10 kV, Fig. 6).
  Active navigation and the closed loop (Sec. 6): eta 0.60 at 40 kV (their Fig. 9); at another V0,
  the same margin over the record mean as that 40 kV sail has (the paper states eta for 40 kV only;
  its Table 2 at 10 kV flies a sail with the same navigation reserve).

The margin over the design wind is what the solver's a_c means (the design wind is the plan's
wind); the margin over the record mean is what the spacecraft can count on over a transfer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import PhysicalRangeError
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.physics.baseline import DESIGN_WIND
from esail_opt.physics.thrust_law import SailDesign

SIZING_KINDS = ("design-margin", "mean-margin", "payload-fraction", "paper")
PAPER_ACTIVE_PAYLOAD_FRACTION = 0.60  # T&J 2009 Sec. 6 and Fig. 9: the actively navigated sail, at 40 kV
PAPER_ACTIVE_VOLTAGE_V = 40e3
MARGIN_RANGE = (0.0, 5.0)
PAYLOAD_FRACTION_RANGE = (0.0, 0.99)


def _record_mean_at_v0(
    max_voltage_v: float, density_m3: np.ndarray, speed_m_s: np.ndarray, payload_fraction: float = 0.0
) -> float:
    """The mean acceleration (m/s^2) at V0 (power-limited, Eq. 7) over the record's hours, for a payload fraction."""
    design = SailDesign(
        max_voltage_v=max_voltage_v, reference_density_m3=DESIGN_WIND.density_m3, payload_fraction=payload_fraction
    )
    return float(
        np.mean(
            design.acceleration_m_s2(np.asarray(density_m3), np.asarray(speed_m_s), DESIGN_WIND.electron_temperature_ev)
        )
    )


@dataclass(frozen=True)
class Sizing:
    """A rule for the sail's payload fraction (see the module docstring); ``value`` is the margin or eta."""

    kind: str
    value: float | None = None

    @property
    def number(self) -> float:
        """``value`` where the rule has one (a margin or eta): every kind but the paper's own rule does."""
        if self.value is None:
            raise PhysicalRangeError(f"sizing {self.kind}: has no value")
        return float(self.value)

    def __post_init__(self) -> None:
        if self.kind not in SIZING_KINDS:
            raise PhysicalRangeError(f"sizing kind = {self.kind!r}; allowed: {', '.join(SIZING_KINDS)}")
        if self.kind == "paper":
            if self.value is not None:
                raise PhysicalRangeError(f"sizing 'paper' takes no value (got {self.value!r})")
            return
        lo, hi = PAYLOAD_FRACTION_RANGE if self.kind == "payload-fraction" else MARGIN_RANGE
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
            raise PhysicalRangeError(f"sizing {self.kind} = {v!r} is out of range; allowed: [{lo}, {hi}]")

    @property
    def label(self) -> str:
        return self.kind if self.value is None else f"{self.kind} {self.value:g}"

    def payload_fraction(
        self,
        a_c_m_s2: float,
        max_voltage_v: float,
        density_m3: np.ndarray | None = None,
        speed_m_s: np.ndarray | None = None,
        active: bool = True,
    ) -> float:
        """The payload fraction eta for a plan's a_c at V0, over the wind record flown (needed by mean sizing)."""
        if self.kind == "payload-fraction":
            return self.number
        if self.kind == "design-margin":
            wind = np.array([DESIGN_WIND.density_m3]), np.array([DESIGN_WIND.speed_m_s])
            margin = self.number
        else:
            if density_m3 is None or speed_m_s is None:
                raise PhysicalRangeError(f"sizing {self.kind}: needs the wind record flown (its mean thrust)")
            wind = np.asarray(density_m3), np.asarray(speed_m_s)
            margin = self.number if self.kind == "mean-margin" else (paper_mean_margin(*wind) if active else 0.0)
        bare = _record_mean_at_v0(max_voltage_v, *wind)  # eta = 0
        eta = 1.0 - a_c_m_s2 * (1.0 + margin) / bare
        if not PAYLOAD_FRACTION_RANGE[0] <= eta < 1.0:
            raise PhysicalRangeError(
                f"sizing {self.label}: a sail at V0 = {max_voltage_v / 1e3:g} kV cannot give {1 + margin:.3g} x a_c = "
                f"{a_c_m_s2 * (1 + margin) * 1e3:.3g} mm/s^2 even without payload (at most {bare * 1e3:.3g} mm/s^2); "
                "allowed: a smaller margin or a larger voltage"
            )
        return float(eta)

    def sail(
        self,
        a_c_m_s2: float,
        max_voltage_v: float,
        density_m3: np.ndarray | None = None,
        speed_m_s: np.ndarray | None = None,
        active: bool = True,
    ) -> SailInWind:
        """The sail (:class:`SailInWind`) that flies a plan of characteristic acceleration ``a_c_m_s2``."""
        eta = self.payload_fraction(a_c_m_s2, max_voltage_v, density_m3, speed_m_s, active)
        return SailInWind.for_payload_fraction(a_c_m_s2, max_voltage_v, eta)


def paper_mean_margin(density_m3: np.ndarray, speed_m_s: np.ndarray) -> float:
    """The margin over the record mean of T&J 2009's active sail (eta 0.60 at 40 kV) in this record."""
    mean = _record_mean_at_v0(PAPER_ACTIVE_VOLTAGE_V, density_m3, speed_m_s, PAPER_ACTIVE_PAYLOAD_FRACTION)
    from esail_opt.physics.baseline import DESIGN_ACCELERATION_M_S2

    return mean / DESIGN_ACCELERATION_M_S2 - 1.0


def sizing_summary(sail: SailInWind, density_m3: np.ndarray, speed_m_s: np.ndarray) -> dict:
    """What a sail is, in all three measures: its eta, its margin over the design wind and over the record's mean."""
    design = sail.thrust_ratio(sail.max_voltage_v, DESIGN_WIND.density_m3, DESIGN_WIND.speed_m_s)
    mean = float(np.mean(sail.thrust_ratio(sail.max_voltage_v, np.asarray(density_m3), np.asarray(speed_m_s))))
    return {
        "payload_fraction": float(sail.design.payload_fraction),
        "design_margin": float(design) - 1.0,
        "record_mean_margin": mean - 1.0,
    }


DEFAULT_SIZING = Sizing("design-margin", 0.4)
"""The sizing of the navigation modes unless told: 40 % over the design wind (T&J 2009's 40 kV active sail)."""

__all__ = [
    "DEFAULT_SIZING",
    "PAPER_ACTIVE_PAYLOAD_FRACTION",
    "SIZING_KINDS",
    "Sizing",
    "paper_mean_margin",
    "sizing_summary",
]
