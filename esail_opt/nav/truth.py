"""The truth of a closed-loop flight: how the real spacecraft differs from the guidance's model of it.

The guidance (:mod:`esail_opt.nav.guidance`) plans with the plan's own thrust law at full accuracy.
The spacecraft it commands is not that model:

* **pointing**: the thrust direction flown is off the commanded one by a bias, fixed per spacecraft
  (``pointing_bias_deg``, in a direction drawn at random about the commanded thrust), and a noise
  redrawn every hour, at every step of the truth (``pointing_noise_deg``, 1-sigma per axis). The
  defaults, 0.5 and 1 deg, are assumptions: no E-sail has flown. The spin plane of an E-sail is turned by tether
  voltage modulation (Toivanen & Janhunen 2017, Eqs. 37-39); its nutation (Bassetto et al. 2019,
  Fig. 4: periods of 46 s and 6.5 min) averages out within an hour;
* **thrust**: the real sail gives (1 + ``thrust_error_fraction``) times the model's thrust at a
  voltage. The voltage servo closes on the accelerometer, so below V0 the commanded thrust is still
  reached; at V0 the sail gives that much less than the guidance expects. Default -0.05: T&J 2009
  (Sec. 7) estimate that the overlap of the tethers' potential structures near the spacecraft
  reduces the sail area by 5 %;
* **law**: ``law = "coned"`` flies the truth with the coned sail of Toivanen & Janhunen 2017 (force
  ratio ``coned_force_ratio_k``, the paper's k = 0.1 at 1 au and full voltage) while the guidance
  plans with the plan's law; the attitude is set from the coned sail's thrust-angle table at 1 au
  and full voltage (:class:`~esail_opt.nav.command_map.CommandMap`), so the thrust angle it flies
  drifts with the voltage and the Sun distance, as a real sail's would.

The navigation errors (fix noise, outages, accelerometer bias, scale factor and noise) are those of
:class:`~esail_opt.nav.navigation_model.NavigationModel`. These errors fly in the closed loop
(:mod:`esail_opt.nav.closed_loop`); passive and active flights (:mod:`esail_opt.nav.flight`) keep the
plan's attitude exactly, as T&J 2009 fly them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from esail_opt.errors import PhysicalRangeError

TRUTH_LAWS = ("plan", "coned")


@dataclass(frozen=True)
class TruthModel:
    """Pointing, thrust and law errors of the spacecraft flown against the guidance's model (see the module docstring)."""

    pointing_bias_deg: float = 0.5
    pointing_noise_deg: float = 1.0
    thrust_error_fraction: float = -0.05
    law: str = "plan"
    coned_force_ratio_k: float = 0.1

    def __post_init__(self) -> None:
        for name, lo, hi in (
            ("pointing_bias_deg", 0.0, 30.0),
            ("pointing_noise_deg", 0.0, 30.0),
            ("thrust_error_fraction", -0.5, 0.5),
            ("coned_force_ratio_k", 0.0, 1.0),
        ):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
                raise PhysicalRangeError(f"truth model: {name} = {v!r} is out of range; allowed: [{lo}, {hi}]")
        if self.law not in TRUTH_LAWS:
            raise PhysicalRangeError(f"truth model: law = {self.law!r}; allowed: {', '.join(TRUTH_LAWS)}")

    @classmethod
    def ideal(cls) -> "TruthModel":
        """The guidance's own model: perfect pointing and thrust (for tests and comparisons)."""
        return cls(0.0, 0.0, 0.0)

    def bias_axes(self, rng: np.random.Generator) -> np.ndarray:
        """One spacecraft's pointing bias (2,): the tilt (rad) about the two axes normal to the thrust."""
        phase = rng.uniform(0.0, 2.0 * math.pi)
        return math.radians(self.pointing_bias_deg) * np.array([math.cos(phase), math.sin(phase)])

    def noise_axes(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n draws of the pointing noise (n, 2), rad."""
        return rng.normal(0.0, math.radians(self.pointing_noise_deg), (n, 2))


def tilt(direction: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Unit directions (3, n) turned by small angles (2, n) about two axes normal to each (exact rotation)."""
    d = direction / np.maximum(np.linalg.norm(direction, axis=0), 1e-300)
    helper = np.where(np.abs(d[2:3]) < 0.9, np.array([[0.0], [0.0], [1.0]]), np.array([[1.0], [0.0], [0.0]]))
    e1 = np.cross(d.T, helper.T).T
    e1 /= np.maximum(np.linalg.norm(e1, axis=0), 1e-300)
    e2 = np.cross(d.T, e1.T).T
    size = np.hypot(angles[0], angles[1])
    axis_dir = (angles[0] * e1 + angles[1] * e2) / np.maximum(size, 1e-300)
    return d * np.cos(size) + axis_dir * np.sin(size)


__all__ = ["TRUTH_LAWS", "TruthModel", "tilt"]
