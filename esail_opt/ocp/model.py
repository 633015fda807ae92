"""From a Problem to the pieces of an optimal control problem: dynamics, controls and their limits.

Controls, by the control layout the law declares (:mod:`esail_opt.physics.laws`; d = 2 in the
planar frame, 3 in 3-D; components in R, T(, N)):

* thrust vector (the cone model): the *thrust vector fraction* w (d components): acceleration
  a_c (r0/r)^k w with |w| <= 1 and w inside the cone of half-angle ``max_cone_angle`` about R. This
  convex set holds both thrusting (|w| = 1) and coasting (w = 0), which lets the relaxed solve find
  the structure.
* sail normal (flat, shaped, coned sails): the unit sail normal n (d components, |n| = 1, pitch at
  most ``max_cone_angle``), followed by the throttle in [0, 1] when coasting is allowed.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import cartesian_rhs, polar_rhs, polar_to_cartesian
from esail_opt.astro.equinoctial import cartesian_path_to_mee, mee_rhs, mee_sun_distance, mee_to_cartesian
from esail_opt.astro.sail_dynamics import sail_acceleration_rtn
from esail_opt.ocp.problem import Problem, SailSpec
from esail_opt.physics.laws import LawInfo, info_of, law_info
from esail_opt.physics.sail_thrust import SailThrust


def build_law(spec: SailSpec):
    """The thrust-vector law of a validated [sail] section (its registered law, with a physical design's a_c)."""
    a_c = (
        design_characteristic_acceleration(spec)
        if spec.max_voltage_kv is not None
        else spec.characteristic_acceleration_mm_s2 * 1e-3
    )
    info = law_info(spec.law)
    return info.build(
        a_c,
        spec.radial_exponent,
        math.radians(spec.max_cone_angle_deg),
        {p.key: spec.get(p.key, p.default) for p in info.parameters},
    )


def design_characteristic_acceleration(spec: SailSpec) -> float:
    """a_c of a physical design in the T&J (2009) design wind (Eqs. 2-7)."""
    from esail_opt.physics.baseline import DESIGN_WIND
    from esail_opt.physics.thrust_law import SailDesign

    design = SailDesign(max_voltage_v=spec.max_voltage_kv * 1e3, payload_fraction=spec.payload_fraction)
    w = DESIGN_WIND
    return float(design.acceleration_m_s2(w.density_m3, w.speed_m_s, w.electron_temperature_ev))


@dataclass(frozen=True)
class TransferModel:
    """Dynamics and control limits of one problem, in canonical units."""

    problem: Problem
    law: Any  # a registered thrust-vector law (esail_opt.physics.laws): the laws share a contract, not a base class
    planar: bool
    coordinates: str  # "polar" | "cartesian" | "mee"
    nx: int
    n_attitude: int
    has_throttle_control: bool

    @property
    def law_info(self) -> LawInfo:
        return info_of(self.law)

    @property
    def is_thrust_vector(self) -> bool:
        """Whether the control is the law's thrust-vector fraction w (|w| is the throttle: coasting is w = 0)."""
        return self.law_info.is_thrust_vector

    @property
    def max_angle_rad(self) -> float:
        return math.radians(self.problem.sail.max_cone_angle_deg)

    def nu(self, coasting_relaxed: bool) -> int:
        """Control count of a thrust (or relaxed) phase."""
        return self.thrust(coasting_relaxed).n_controls

    def thrust(self, coasting_relaxed: bool) -> SailThrust:
        """The control-to-acceleration mapping of a thrust (or relaxed) phase (the physics layer's one)."""
        return SailThrust(self.law, self.n_attitude, coasting_relaxed and not self.is_thrust_vector)

    # --- symbolic pieces --------------------------------------------------------------------------
    def sun_distance(self, x):
        if self.coordinates == "polar":
            return x[0]
        if self.coordinates == "mee":
            return mee_sun_distance(x)
        return ca.norm_2(x[0:3])

    def acceleration_rtn(self, x, u, coasting_relaxed: bool):
        """Propulsive acceleration in RTN, canonical units."""
        return sail_acceleration_rtn(self.thrust(coasting_relaxed), u, self.sun_distance(x))

    def rhs(self, x, accel_rtn):
        if self.coordinates == "polar":
            return polar_rhs(x, accel_rtn)
        if self.coordinates == "mee":
            return mee_rhs(x, accel_rtn)
        return cartesian_rhs(x, accel_rtn)

    def to_cartesian(self, x):
        """Cartesian 6-state (canonical) of model states (symbolic: one state; numpy: (nx, n))."""
        if self.coordinates == "mee":
            return mee_to_cartesian(x)
        if self.coordinates == "polar":
            if isinstance(x, (ca.SX, ca.MX)):
                c, s = ca.cos(x[1]), ca.sin(x[1])
                return ca.vertcat(x[0] * c, x[0] * s, 0.0, x[2] * c - x[3] * s, x[2] * s + x[3] * c, 0.0)
            return polar_to_cartesian(x)
        return x

    def from_cartesian(self, states):
        """Model states of Cartesian states (6, n), numeric; polar is not reachable this way."""
        if self.coordinates == "mee":
            return cartesian_path_to_mee(states)
        if self.coordinates == "cartesian":
            return states
        raise ValueError("planar guesses are built in polar coordinates")

    def dynamics(self, coasting_relaxed: bool, coast: bool = False, scaled: bool = False) -> ca.Function:
        """CasADi Function (x, u) -> dx/dt (u is empty for a coast phase).

        With ``scaled`` the Function takes a third input, the thrust scale s (the problem's a_c over
        the law's), and returns the dynamics under s times the law's thrust: a built NLP is then
        re-solved for another characteristic acceleration by changing a parameter.
        """
        x = ca.SX.sym("x", self.nx)
        scale = ca.SX.sym("s")
        if coast:
            u = ca.SX.sym("u", 0)
            acc = ca.DM.zeros(3)
        else:
            u = ca.SX.sym("u", self.nu(coasting_relaxed))
            acc = self.acceleration_rtn(x, u, coasting_relaxed) * (scale if scaled else 1.0)
        inputs = [x, u, scale] if scaled else [x, u]
        return ca.Function("f", inputs, [self.rhs(x, acc)])

    def cone_constants(self, max_angle_rad: float | None = None) -> np.ndarray:
        """(tan^2, cos) of the cone or pitch limit: the numbers the path constraint takes as input."""
        angle = self.max_angle_rad if max_angle_rad is None else max_angle_rad
        return np.array([math.tan(angle) ** 2, math.cos(angle)])

    def control_constraints(self, coasting_relaxed: bool, thrusting: bool) -> tuple[ca.Function, list, list]:
        """Path constraints on one control point: Function (u, c) -> g, with bounds (lbg, ubg).

        c = (tan^2, cos) of the cone or pitch limit (:meth:`cone_constants`), an input so that a built
        NLP can be re-solved for another limit.
        """
        u = ca.SX.sym("u", self.nu(coasting_relaxed))
        c = ca.SX.sym("c", 2)
        a = u[: self.n_attitude]
        lateral = ca.sumsqr(a[1:])
        if self.is_thrust_vector:
            g = [ca.sumsqr(a), lateral - c[0] * a[0] ** 2]
            lb = [1.0 if thrusting and not coasting_relaxed else 0.0, -ca.inf]
            ub = [1.0, 0.0]
        else:
            g = [ca.sumsqr(a), a[0] - c[1] * ca.sqrt(ca.sumsqr(a) + 1e-16)]
            lb = [1.0, 0.0]
            ub = [1.0, ca.inf]
        return ca.Function("path_u", [u, c], [ca.vertcat(*g)]), lb, ub

    def control_bounds(self, coasting_relaxed: bool) -> tuple[list, list]:
        n = self.n_attitude
        lb = [0.0] + [-1.0] * (n - 1)
        ub = [1.0] * n
        if coasting_relaxed and not self.is_thrust_vector:
            lb.append(0.0)
            ub.append(1.0)
        return lb, ub

    def cache_key(self) -> tuple:
        """What of the model shapes a built NLP: coordinates, layout, the law and its fields that are not parameters."""
        parameters = ("characteristic_acceleration_m_s2", "max_cone_angle_rad")  # parameters of the NLP, not structure
        law = (self.law_info.name,) + tuple(
            (f.name, getattr(self.law, f.name)) for f in dataclasses.fields(self.law) if f.name not in parameters
        )
        return (self.coordinates, self.nx, self.n_attitude, repr(law))


def build_model(problem: Problem) -> TransferModel:
    """The TransferModel of a validated problem."""
    planar = problem.frame == "planar"
    coordinates = "polar" if planar else ("cartesian" if problem.solver.coordinates == "cartesian" else "mee")
    law = build_law(problem.sail)
    return TransferModel(
        problem=problem,
        law=law,
        planar=planar,
        coordinates=coordinates,
        nx=4 if planar else 6,
        n_attitude=2 if planar else 3,
        has_throttle_control=problem.coasting.allowed and not info_of(law).is_thrust_vector,
    )


__all__ = ["TransferModel", "build_model", "build_law"]
