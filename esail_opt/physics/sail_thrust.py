"""The one mapping from a sail's control variables to its propulsive acceleration.

:class:`SailThrust` turns a control vector ``u`` (as the optimizer and a navigation plan lay it out),
the Sun distance and the thrust ratio of the solar wind into the acceleration in the local RTN
frame. The collocation (:mod:`esail_opt.ocp.model`), the validating replay
(:mod:`esail_opt.nav.propagate`), the ensemble flights (:mod:`esail_opt.nav.flight`) and the
re-planner all evaluate this one object, on CasADi symbols or numpy values alike.

Control layout (d = 2 attitude components in the planar frame, R and T; 3 in 3-D, R, T and N):

* cone model (Mengali et al. 2008): ``u = w``, the thrust-vector fraction; the acceleration is
  a_c (r0/r)^k w, so |w| in [0, 1] is the throttle and w = 0 a coast;
* sail laws (flat, shaped, coned; Bassetto et al. 2019, Toivanen & Janhunen 2017): ``u = n`` (the
  unit sail normal), followed by the throttle in [0, 1] when the layout carries one (else full).

``thrust_ratio`` multiplies the commanded thrust: 1 in the design wind; the achieved-to-nominal
acceleration ratio of :mod:`esail_opt.nav.sail_in_wind` when a plan flies through a real wind.
"""

from __future__ import annotations

from dataclasses import dataclass

from esail_opt import backend as bk
from esail_opt.physics.laws import info_of

_NORM_EPS = 1e-16  # keeps |w| differentiable at w = 0 (a coast of the cone model)
_ZERO_ATTITUDE = 1e-12  # an attitude vector shorter than this is no direction (a coast): flown Sun-facing


@dataclass(frozen=True)
class SailThrust:
    """A thrust-vector law together with the layout of its control vector.

    Parameters
    ----------
    law
        The thrust-vector law of :mod:`esail_opt.physics.vectoring`.
    n_attitude
        Number of attitude components: 2 (R, T; planar) or 3 (R, T, N).
    with_throttle
        Whether a throttle follows the attitude (sail laws only; the cone model's |w| is its throttle).
    """

    law: object  # a registered thrust-vector law (esail_opt.physics.laws)
    n_attitude: int
    with_throttle: bool = False

    def __post_init__(self) -> None:
        if self.n_attitude not in (2, 3):
            raise ValueError(f"n_attitude = {self.n_attitude!r}; allowed: 2 (planar) or 3")
        if self.with_throttle and self.is_thrust_vector:
            raise ValueError("a thrust-vector law carries its throttle in |w|: with_throttle must be False")

    @property
    def is_thrust_vector(self) -> bool:
        """Whether the control is a thrust-vector fraction w (the cone model) rather than a sail normal."""
        return info_of(self.law).is_thrust_vector

    @property
    def n_controls(self) -> int:
        return self.n_attitude + (1 if self.with_throttle else 0)

    def attitude_rtn(self, u):
        """The attitude (cone: thrust-vector fraction; sails: normal) as an RTN 3-vector."""
        return bk.vector(u[0], u[1], u[2] if self.n_attitude == 3 else 0.0)

    def throttle(self, u):
        """The commanded throttle: |w| for the cone model, the throttle entry (or 1) for sails."""
        if self.is_thrust_vector:
            return bk.sqrt(bk.dot(self.attitude_rtn(u), self.attitude_rtn(u)) + _NORM_EPS)
        return u[self.n_attitude] if self.with_throttle else 1.0

    def acceleration_rtn(self, u, r_m, thrust_ratio=1.0):
        """Propulsive acceleration (m/s^2, RTN) of control vector ``u`` at Sun distance ``r_m``."""
        attitude = self.attitude_rtn(u)
        if self.is_thrust_vector:  # w carries direction and throttle
            return self.law.acceleration_rtn(attitude, thrust_ratio, r_m)
        return self.law.acceleration_rtn(attitude, self.throttle(u) * thrust_ratio, r_m)

    def admissible(self, u):
        """The nearest admissible control of an interpolated one: unit sail normal, throttle in [0, 1].

        Between a plan's control points the interpolant of a unit normal is not of unit length, and
        a throttle interpolated between values at 1 can pass 1 by rounding; the spacecraft flies the
        normal's direction and a saturated throttle. A zero attitude (a plan's coast carries no
        controls) is flown Sun-facing, n = R, so that every flight has a defined attitude. The cone
        model's w is flown as it is.
        """
        if self.is_thrust_vector:
            return u
        attitude = self.attitude_rtn(u)
        size = bk.norm(attitude)
        defined = size > _ZERO_ATTITUDE
        scale = 1.0 / bk.if_else(defined, size, 1.0)
        n = bk.vector(attitude[0] * scale + bk.if_else(defined, 0.0, 1.0), attitude[1] * scale, attitude[2] * scale)
        rows = [n[0], n[1]] + ([n[2]] if self.n_attitude == 3 else [])
        if self.with_throttle:
            rows.append(bk.fmin(bk.fmax(u[self.n_attitude], 0.0), 1.0))
        return bk.vector(*rows)
