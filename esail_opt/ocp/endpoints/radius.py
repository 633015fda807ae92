"""What the endpoints given by a Sun distance share (a circular orbit, a Sun distance to reach).

Their key is ``radius_au``; their guess is the circular state at that distance, their plan target
``{"kind": ..., "radius_m": ...}`` and their figures draw the circle.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from esail_opt.ocp.endpoints.base import EndpointKind, circular_state
from esail_opt.ocp.schema import FLOAT, Key
from esail_opt.units import AU_M


def radius_key(doc: str) -> Key:
    return Key("radius_au", FLOAT, doc, required=True, low=0.05, high=1000.0)


class RadiusEndpoint(EndpointKind):
    """Base of the endpoints at a Sun distance ``radius_au``."""

    target_fields: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = (("radius_m",), ())

    @property
    def radius(self) -> float:
        return float(self["radius_au"])

    def data(self):
        return np.array([self.radius])

    def guess_state(self, t_tu, radius_hint):
        return circular_state(self.radius, self.planar)

    def mean_radius_au(self):
        return self.radius

    def radius_au(self):
        return self.radius

    def plan_target(self):
        return {"kind": self.target_kind, "radius_m": self.radius * AU_M}

    @classmethod
    def check_target(cls, target, check):
        if check.real("target.radius_m", target["radius_m"]) <= 0:
            check.bad("target.radius_m", target["radius_m"], "a positive Sun distance (m)")
