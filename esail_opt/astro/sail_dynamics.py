"""The one equation of motion of a sailing spacecraft in canonical units: gravity plus the sail's thrust.

Every flight of esail_opt integrates this: the collocation (through :mod:`esail_opt.ocp.model`, in
its own coordinates), the validating replay (:mod:`esail_opt.nav.propagate`), the ensemble flights
(:mod:`esail_opt.nav.flight`), the closed-loop truth and the guidance's reference
(:mod:`esail_opt.nav.closed_loop`, :mod:`esail_opt.nav.guidance`). The thrust comes from the physics
layer's :class:`~esail_opt.physics.sail_thrust.SailThrust` (a law and its control layout), scaled
by the thrust ratio the wind and the voltage give; positions in au, times in TU, mu = 1
(:data:`esail_opt.astro.dynamics.CANONICAL`). Symbols (CasADi) and numbers (numpy) alike.
"""

from __future__ import annotations

from esail_opt import backend as bk
from esail_opt.astro.dynamics import CANONICAL, cartesian_rhs


def sail_acceleration_rtn(thrust, u, r_au, thrust_ratio=1.0):
    """The sail's acceleration (canonical, RTN) for control ``u`` at Sun distance ``r_au`` (au)."""
    return thrust.acceleration_rtn(u, r_au * CANONICAL.length_m, thrust_ratio) / CANONICAL.acceleration_m_s2


def sail_rhs(thrust, x, u, thrust_ratio=1.0):
    """d/dt of the canonical Cartesian state ``x`` (6) under gravity and the sail; also the acceleration (RTN).

    Returns ``(dx/dt, acceleration_rtn)``: the acceleration is what an accelerometer on board measures.
    """
    r_au = bk.norm(x[0:3])
    acc = sail_acceleration_rtn(thrust, u, r_au, thrust_ratio)
    return cartesian_rhs(x, acc), acc


__all__ = ["sail_acceleration_rtn", "sail_rhs"]
