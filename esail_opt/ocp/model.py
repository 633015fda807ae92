"""From a Problem to the pieces of an optimal control problem: dynamics, controls and their limits.

Controls, per thrust-vector law (d = 2 in the planar frame, 3 in 3-D; components in R, T(, N)):

* cone model: the *thrust vector fraction* w (d components): acceleration a_c (r0/r)^k w with
  |w| <= 1 and w inside the cone of half-angle ``max_cone_angle`` about R. This convex set holds
  both thrusting (|w| = 1) and coasting (w = 0), which lets the relaxed solve find the structure.
* sail laws (flat, shaped, coned): the unit sail normal n (d components, |n| = 1, pitch at most
  ``max_cone_angle``), followed by the throttle in [0, 1] when coasting is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, cartesian_rhs, polar_rhs, polar_to_cartesian
from esail_opt.astro.equinoctial import cartesian_path_to_mee, mee_rhs, mee_sun_distance, mee_to_cartesian
from esail_opt.ocp.problem import Problem, SailSpec
from esail_opt.physics.sail_thrust import SailThrust
from esail_opt.physics.vectoring import ConedSail, ConeModel, FlatSail, ShapedSail, ThrustLaw


def build_law(spec: SailSpec) -> ThrustLaw:
    """The thrust-vector law of a [sail] section (a physical design becomes a flat sail)."""
    a_c = spec.characteristic_acceleration_mm_s2 * 1e-3
    if spec.max_voltage_kv:
        a_c = design_characteristic_acceleration(spec)
    if spec.law == "cone":
        return ConeModel(a_c, spec.radial_exponent, math.radians(spec.max_cone_angle_deg))
    if spec.law == "flat":
        return FlatSail(a_c, radial_exponent=spec.radial_exponent)
    if spec.law == "shaped":
        return ShapedSail(a_c, spec.p_coefficient, spec.m_coefficient, spec.radial_exponent)
    return ConedSail(a_c, spec.force_ratio_k, spec.radial_exponent)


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
    law: ThrustLaw
    planar: bool
    coordinates: str  # "polar" | "cartesian" | "mee"
    nx: int
    n_attitude: int
    has_throttle_control: bool

    @property
    def is_cone(self) -> bool:
        return isinstance(self.law, ConeModel)

    @property
    def max_angle_rad(self) -> float:
        return math.radians(self.problem.sail.max_cone_angle_deg)

    def nu(self, coasting_relaxed: bool) -> int:
        """Control count of a thrust (or relaxed) phase."""
        return self.thrust(coasting_relaxed).n_controls

    def thrust(self, coasting_relaxed: bool) -> SailThrust:
        """The control-to-acceleration mapping of a thrust (or relaxed) phase (the physics layer's one)."""
        return SailThrust(self.law, self.n_attitude, coasting_relaxed and not self.is_cone)

    # --- symbolic pieces --------------------------------------------------------------------------
    def sun_distance(self, x):
        if self.coordinates == "polar":
            return x[0]
        if self.coordinates == "mee":
            return mee_sun_distance(x)
        return ca.norm_2(x[0:3])

    def acceleration_rtn(self, x, u, coasting_relaxed: bool):
        """Propulsive acceleration in RTN, canonical units."""
        r_m = self.sun_distance(x) * CANONICAL.length_m
        return self.thrust(coasting_relaxed).acceleration_rtn(u, r_m) / CANONICAL.acceleration_m_s2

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
        if self.is_cone:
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
        if coasting_relaxed and not self.is_cone:
            lb.append(0.0)
            ub.append(1.0)
        return lb, ub


def build_model(problem: Problem) -> TransferModel:
    """The TransferModel of a validated problem."""
    planar = problem.frame == "planar"
    coordinates = "polar" if planar else ("cartesian" if problem.solver.coordinates == "cartesian" else "mee")
    law = build_law(problem.sail)
    cone = isinstance(law, ConeModel)
    return TransferModel(
        problem=problem,
        law=law,
        planar=planar,
        coordinates=coordinates,
        nx=4 if planar else 6,
        n_attitude=2 if planar else 3,
        has_throttle_control=problem.coasting.allowed and not cone,
    )


__all__ = ["TransferModel", "build_model", "build_law", "ConeModel", "FlatSail", "ShapedSail", "ConedSail"]
