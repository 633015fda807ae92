"""What the endpoints that move with time share: a body on an orbit (a planet, a small body).

A moving endpoint's state is a CasADi Function of time (:mod:`esail_opt.astro.symbolic_ephemeris`),
so its date may be a decision variable: the departure meets the body at the (free or fixed)
departure date, the arrival at the arrival date, which is free (minimum time) or fixed by
``arrival.date``. The Function is built into the NLP's expressions, so the body's identity and the
source of its states are part of the NLP cache key.
"""

from __future__ import annotations

import math

import numpy as np

from esail_opt.astro.dynamics import CANONICAL
from esail_opt.astro.equinoctial import MEE_ECCENTRICITY_LIMIT, MEE_NODE_LIMIT, outside_mee_box
from esail_opt.errors import ProblemError
from esail_opt.ocp.endpoints.base import Boundary, EndpointKind, canonical_state
from esail_opt.ocp.schema import DATE, Key
from esail_opt.units import AU_M

ARRIVAL_DATE = Key("date", DATE, "a fixed arrival date (ISO); absent: the arrival date is free")


class MovingBody(EndpointKind):
    """Base of endpoints on an orbit: subclasses give :meth:`build_state_function`, :meth:`identity` and the keys."""

    moving = True
    frames = ("3d",)

    def __init__(self, problem, role, values):
        super().__init__(problem, role, values)
        self.state_function = self.build_state_function()

    rendezvous = True  # the arrival matches the body's velocity too (a flyby does not)

    @classmethod
    def check(cls, values, problem, role, source):
        if role == "arrival" and values.get("date") and not problem.departure_date:
            raise ProblemError(f"{source}: arrival.date = {values['date']!r} needs a dated departure (departure.date)")
        if role == "arrival" and cls.rendezvous and problem.solver.coordinates != "cartesian":
            el = cls.orbit_elements(values)
            if el is not None and outside_mee_box(
                el.eccentricity, el.inclination_rad, el.raan_rad, el.argument_of_perihelion_rad
            ):
                raise ProblemError(
                    f"{source}: a rendezvous with {cls.body_name(values)} (e = {el.eccentricity:.3f}, i = "
                    f"{math.degrees(el.inclination_rad):.1f} deg) ends outside the equinoctial coordinates' bounds "
                    f"(e cos, e sin <= {MEE_ECCENTRICITY_LIMIT}, tan(i/2) cos, sin <= {MEE_NODE_LIMIT}); fly by it "
                    "(arrival.kind = 'flyby') or set solver.coordinates = 'cartesian'"
                )

    @classmethod
    def orbit_elements(cls, values):
        """The body's orbit (OrbitalElements) as the problem file gives it, where known without building it."""
        return None

    @classmethod
    def body_name(cls, values) -> str:
        return str(values.get("body") or "the body")

    def build_state_function(self):
        raise NotImplementedError

    def identity(self) -> tuple:
        """What tells this body's states apart from another's (part of the cache key)."""
        raise NotImplementedError

    @property
    def fixed_arrival(self) -> bool:
        return self.role == "arrival" and bool(self.values.get("date"))

    def cache_key(self):
        return super().cache_key() + (self.identity(), self.ephemeris, self.fixed_arrival)

    def data(self):
        if self.fixed_arrival:
            from esail_opt.astro.ephemeris import jd_from_iso

            return np.array([(jd_from_iso(self["date"]) - self.epoch_jd) / CANONICAL.time_days])
        return np.zeros(0)

    def constraint(self, ctx):
        g = ctx.cartesian - self.state_function(ctx.t_ephemeris)
        if self.fixed_arrival:
            import casadi as ca

            g = ca.vertcat(g, ctx.t - ctx.data[0])
        return Boundary.equal(g)

    def guess_state(self, t_tu, radius_hint):
        return self.state_at(t_tu)

    def mean_radius_au(self):
        return self.elements_at(self.epoch_jd).semi_major_axis_m / AU_M

    def relative_speed_km_s(self, cartesian: np.ndarray, t_tu: float) -> float:
        """Speed relative to the body (km/s) of a canonical Cartesian state at ``t_tu``."""
        v = (cartesian[3:6] - self.state_at(t_tu)[3:6]) * CANONICAL.speed_m_s / 1e3
        return float(np.linalg.norm(v))


__all__ = ["ARRIVAL_DATE", "MovingBody", "canonical_state"]
