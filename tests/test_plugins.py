"""A thrust law and an endpoint kind added from outside the package, solved, verified by replay, and refused by name.

The contract of the plug-in parts (docs/architecture.md): a law is a dataclass and a registry line
(:func:`esail_opt.physics.laws.register_law`), an endpoint kind a class and a registry line
(:func:`esail_opt.ocp.endpoints.register_endpoint`). Nothing inside ``esail_opt/`` is edited here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pytest

from esail_opt import backend as bk
from esail_opt.errors import ProblemError
from esail_opt.ocp import endpoints
from esail_opt.ocp.endpoints.base import ArrivalMiss, Boundary, EndpointKind, circular_state
from esail_opt.ocp.problem import EndpointSpec, Problem, SailSpec
from esail_opt.ocp.schema import FLOAT, Key
from esail_opt.physics import laws
from esail_opt.physics.attitude_frames import radial_unit_rtn
from esail_opt.physics.solar_wind import power_law_factor
from esail_opt.units import AU_M, MU_SUN_M3_S2


@dataclass(frozen=True)
class CosineSquaredSail:
    """A toy sail: thrust a_c (r0/r)^k cos^2(alpha) along the normal n (alpha: pitch from the Sun line)."""

    characteristic_acceleration_m_s2: float
    radial_exponent: float = 2.0
    reference_distance_m: float = AU_M

    def acceleration_rtn(self, attitude_rtn, throttle, r_m):
        c = bk.dot(radial_unit_rtn(), attitude_rtn)
        size = (
            throttle
            * self.characteristic_acceleration_m_s2
            * power_law_factor(r_m, self.radial_exponent, self.reference_distance_m)
        )
        return bk.scale(size * c * c, attitude_rtn)


class OrbitEnergy(EndpointKind):
    """A toy arrival: any orbit of semi-major axis ``orbit_semi_major_axis_au`` (its energy), shape and phase free."""

    kind = "orbit_energy"
    summary = "an orbit of the given semi-major axis (energy), shape and phase free"
    roles = ("arrival",)
    target_kind = "orbit_energy"
    target_fields = (("semi_major_axis_m",), ())
    KEY = Key(
        "orbit_semi_major_axis_au", FLOAT, "semi-major axis of the final orbit", required=True, low=0.1, high=50.0
    )

    @classmethod
    def keys(cls, role):
        return (cls.KEY,)

    def data(self):
        return np.array([self["orbit_semi_major_axis_au"]])

    def constraint(self, ctx):
        if ctx.planar:
            r, vr, vt = ctx.x[0], ctx.x[2], ctx.x[3]
            energy = 0.5 * (vr**2 + vt**2) - 1.0 / r
        else:
            energy = 0.5 * ca.sumsqr(ctx.cartesian[3:6]) - 1.0 / ca.norm_2(ctx.cartesian[0:3])
        return Boundary.equal(energy + 1.0 / (2.0 * ctx.data[0]))

    def guess_state(self, t_tu, radius_hint):
        return circular_state(self["orbit_semi_major_axis_au"], self.planar)

    def plan_target(self):
        return {"kind": "orbit_energy", "semi_major_axis_m": self["orbit_semi_major_axis_au"] * AU_M}

    @classmethod
    def check_target(cls, target, check):
        if check.real("target.semi_major_axis_m", target["semi_major_axis_m"]) <= 0:
            check.bad("target.semi_major_axis_m", target["semi_major_axis_m"], "a positive length (m)")

    @classmethod
    def measure_miss(cls, target, epoch_jd, t_s, state):
        r, v = np.linalg.norm(state[:3]), np.linalg.norm(state[3:])
        a = 1.0 / (2.0 / r - v * v / MU_SUN_M3_S2)
        return ArrivalMiss(abs(a - target["semi_major_axis_m"]), 0.0)


@pytest.fixture
def plugins():
    laws.register_law(
        laws.LawInfo(
            "cos2_sail",
            CosineSquaredSail,
            laws.SAIL_NORMAL,
            "toy: thrust a_c cos^2(pitch) along the normal",
            "this test",
        )
    )
    endpoints.register_endpoint(OrbitEnergy)
    yield
    laws.LAWS.pop("cos2_sail")
    endpoints.ENDPOINTS.pop("orbit_energy")
    endpoints.TARGETS.pop("orbit_energy")


def _problem(**sail) -> Problem:
    return Problem(
        name="toy",
        departure=EndpointSpec(kind="circular", radius_au=1.0),
        arrival=EndpointSpec(kind="orbit_energy", orbit_semi_major_axis_au=1.3),
        sail=SailSpec(
            law="cos2_sail", characteristic_acceleration_mm_s2=1.0, radial_exponent=2.0, max_cone_angle_deg=60.0, **sail
        ),
    )


def test_a_law_and_an_endpoint_from_outside_the_package_solve_and_verify(plugins):
    from esail_opt.nav.verify import solve_verified

    outcome = solve_verified(_problem())
    assert outcome.verified, outcome.message()
    s = outcome.solution
    # the orbit reached has the semi-major axis asked for, by the toy's own miss measure on the replay
    assert outcome.replay.miss_position_km < outcome.tolerance.position_km
    x = s.cartesian(s.phases[-1].states[:, -1:])[:, 0]
    a = 1.0 / (2.0 / np.linalg.norm(x[:3]) - np.dot(x[3:], x[3:]))
    assert a == pytest.approx(1.3, abs=1e-6)
    # the plan names the toy law and target, and reads back through the validating loader
    assert outcome.plan.sail["law"] == "cos2_sail" and outcome.plan.target["kind"] == "orbit_energy"
    # the toy sail's best transverse pitch is 35.26 deg (tan = 1/sqrt(2)), so the thrust arcs pitch near it
    pitch = np.degrees(np.arctan2(np.abs(s.phases[0].controls[1]), s.phases[0].controls[0]))
    assert 20.0 < np.median(pitch) < 50.0


def test_the_plug_ins_round_trip_through_a_plan_file(plugins, tmp_path):
    from esail_opt.nav.io import load_plan, save_plan
    from esail_opt.nav.propagate import replay
    from esail_opt.nav.verify import solve_verified

    plan = solve_verified(_problem()).plan
    again = load_plan(save_plan(plan, tmp_path / "plan.json"))
    assert again == plan
    assert replay(again).miss_position_km == pytest.approx(replay(plan).miss_position_km, rel=1e-9)


def test_keys_of_the_plug_ins_are_checked_and_refused_by_name(plugins):
    with pytest.raises(
        ProblemError, match=r"arrival\.orbit_semi_major_axis_au = 99\.0 is out of range; allowed: \[0\.1, 50\.0\]"
    ):
        Problem(
            departure=EndpointSpec(kind="circular", radius_au=1.0),
            arrival=EndpointSpec(kind="orbit_energy", orbit_semi_major_axis_au=99.0),
            sail=SailSpec(law="cos2_sail", characteristic_acceleration_mm_s2=1.0),
        )
    with pytest.raises(
        ProblemError,
        match=r"arrival\.radius_au = 1\.3 does not apply to arrival\.kind = 'orbit_energy'; "
        r"its keys: orbit_semi_major_axis_au",
    ):
        Problem(
            departure=EndpointSpec(kind="circular", radius_au=1.0),
            arrival=EndpointSpec(kind="orbit_energy", orbit_semi_major_axis_au=1.3, radius_au=1.3),
            sail=SailSpec(law="cos2_sail", characteristic_acceleration_mm_s2=1.0),
        )
    with pytest.raises(ProblemError, match=r"departure\.kind = 'orbit_energy' is not allowed; choose one of: "):
        Problem(
            departure=EndpointSpec(kind="orbit_energy", orbit_semi_major_axis_au=1.0),
            arrival=EndpointSpec(kind="circular", radius_au=1.3),
            sail=SailSpec(law="cos2_sail", characteristic_acceleration_mm_s2=1.0),
        )


def test_unknown_laws_and_kinds_are_refused_by_name():
    base = dict(
        departure=EndpointSpec(kind="circular", radius_au=1.0), arrival=EndpointSpec(kind="circular", radius_au=1.5)
    )
    with pytest.raises(
        ProblemError, match=r"sail\.law = 'photon' is not allowed; choose one of: cone, flat, shaped, coned"
    ):
        Problem(**base, sail=SailSpec(law="photon", characteristic_acceleration_mm_s2=1.0))
    with pytest.raises(
        ProblemError, match=r"arrival\.kind = 'circle' is not allowed; choose one of: circular, distance"
    ):
        Problem(
            departure=base["departure"],
            arrival=EndpointSpec(kind="circle", radius_au=1.5),
            sail=SailSpec(characteristic_acceleration_mm_s2=1.0),
        )
    with pytest.raises(KeyError, match="thrust law 'photon' is not registered; registered: cone, flat, shaped, coned"):
        laws.law_info("photon")
    assert math.isfinite(laws.law_info("cone").build(1e-3, 7 / 6, 0.3).characteristic_acceleration_m_s2)
