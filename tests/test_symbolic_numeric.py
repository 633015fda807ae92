"""One code path: every law gives the same numbers for CasADi SX/MX symbols and for numpy (to 1e-12)."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from esail_opt.physics import coned_sail as cs
from esail_opt.physics import thrust_law as tl
from esail_opt.physics.attitude_frames import normal_from_pitch_clock
from esail_opt.physics.solar_wind import SolarWind, physical_acceleration_factor
from esail_opt.physics.vectoring import ConedSail, ConeModel, FlatSail, ShapedSail
from esail_opt.units import AU_M

SCALAR_LAWS = {
    "thrust_per_length": (lambda v, n, u, t: tl.thrust_per_length_n_m(v, n, u, t, 5e-4), [1e4, 7.3e6, 4e5, 12.0]),
    "oml_current": (lambda v, n: tl.oml_current_per_length_a_m(v, n, 1e-5), [2e4, 5e6]),
    "power_mass": (lambda v, n: tl.power_unit_mass_per_length_kg_m(v, n, 1e-5, 0.25), [3e4, 3.4e6]),
    "power_limited_voltage": (lambda n: tl.power_limited_voltage_v(4e4, 3.4e6, n), [9e6]),
    "sigma": (lambda v: tl.sigma_design_kg_m_s(v), [2e4]),
    "physical_radial_factor": (lambda r: physical_acceleration_factor(r, tl.SailDesign(), SolarWind()), [1.7 * AU_M]),
    "torque_free_amplitude": (lambda a, u: cs.torque_free_amplitude(a, u), [0.7, -0.12]),
    "thrust_angle": (lambda a, u: cs.thrust_angle_rad(a, u), [0.9, -0.1]),
}


def _compare(fun, values, sym):
    args = [sym.sym(f"x{i}") for i in range(len(values))]
    f = ca.Function("f", args, [fun(*args)])
    symbolic = float(f(*values))
    numeric = float(fun(*values))
    assert symbolic == pytest.approx(numeric, rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("sym", [ca.SX, ca.MX])
@pytest.mark.parametrize("name", sorted(SCALAR_LAWS))
def test_scalar_law_symbolic_equals_numeric(name, sym):
    fun, values = SCALAR_LAWS[name]
    _compare(fun, values, sym)


LAWS = [
    ConeModel(0.5e-3),
    FlatSail(1e-3),
    ShapedSail(1e-3, p_coefficient=0.98, m_coefficient=0.005),
    ConedSail(1e-3, force_ratio_k=0.15),
]


@settings(max_examples=25, deadline=None)
@given(
    pitch=st.floats(0.0, 1.45),
    clock=st.floats(-3.1, 3.1),
    throttle=st.floats(0.0, 1.0),
    r_au=st.floats(0.3, 30.0),
)
def test_vector_laws_symbolic_equals_numeric(pitch, clock, throttle, r_au):
    attitude = ca.SX.sym("n", 3)
    thr = ca.SX.sym("throttle")
    r = ca.SX.sym("r")
    n_value = normal_from_pitch_clock(pitch, clock)
    for law in LAWS:
        f = ca.Function("acc", [attitude, thr, r], [law.acceleration_rtn(attitude, thr, r)])
        symbolic = np.array(f(n_value, throttle, r_au * AU_M)).ravel()
        numeric = law.acceleration_rtn(n_value, throttle, r_au * AU_M)
        np.testing.assert_allclose(symbolic, numeric, rtol=1e-12, atol=1e-12 * law.characteristic_acceleration_m_s2)


def test_vector_laws_accept_point_sets():
    pitches = np.linspace(0.0, 1.2, 7)
    normals = normal_from_pitch_clock(pitches, 0.4)  # (3, 7)
    for law in LAWS:
        many = law.acceleration_rtn(normals, 1.0, AU_M)
        assert many.shape == (3, 7)
        np.testing.assert_allclose(many[:, 3], law.acceleration_rtn(normals[:, 3], 1.0, AU_M), rtol=1e-14)


def test_symbolic_inputs_skip_range_checks_but_numeric_do_not():
    x = ca.SX.sym("n")
    tl.thrust_per_length_n_m(1e4, x, 4e5, 12.0, 5e-4)  # no error: a symbol has no value to check
    with pytest.raises(ValueError, match="density_m3"):
        tl.thrust_per_length_n_m(1e4, 0.0, 4e5, 12.0, 5e-4)
