"""Collocation accuracy: the defects of each transcription, solved on a Kepler arc, converge at their order."""

import math

import casadi as ca
import numpy as np
import pytest

from esail_opt.astro import kepler
from esail_opt.astro.dynamics import cartesian_rhs
from esail_opt.ocp.transcription import HermiteSimpson, Radau, interpolate_controls, lagrange_derivative_matrix


def _collocated_final_state(transcription, n_segments, x0, duration):
    x = ca.SX.sym("x", 6)
    u = ca.SX.sym("u", 0)
    f = ca.Function("f", [x, u], [cartesian_rhs(x, ca.DM.zeros(3))])
    mesh = np.full(n_segments, 1.0 / n_segments)
    pv = transcription.transcribe(f, 6, 0, duration, mesh, "t")
    w = ca.vec(pv.states)
    g = ca.vertcat(pv.defects, pv.states[:, 0] - x0)
    solver = ca.rootfinder("r", "newton", ca.Function("g", [w], [g]), {"abstol": 1e-13})
    # start Newton near the answer (the exact arc, perturbed) so that the test measures the defects
    guess = np.column_stack([np.concatenate(kepler.propagate(x0[:3], x0[3:], t * duration, 1.0)) for t in pv.state_tau])
    guess[:, 1:] *= 1.0 + 1e-3
    z = np.array(solver(ca.DM(guess.ravel(order="F")))).ravel()
    return z.reshape(pv.states.shape, order="F")[:, -1]


@pytest.mark.parametrize("transcription, order", [(HermiteSimpson(), 4.0), (Radau(3), 5.0)], ids=["hs", "radau3"])
def test_kepler_arc_error_converges_at_the_transcription_order(transcription, order):
    r0, v0 = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.1, 0.05])  # an eccentric, inclined arc
    duration = 3.0
    x0 = np.concatenate([r0, v0])
    exact = np.concatenate(kepler.propagate(r0, v0, duration, 1.0))
    errors = [np.max(np.abs(_collocated_final_state(transcription, n, x0, duration) - exact)) for n in (8, 16, 32)]
    rates = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert min(rates) > order - 0.6, (errors, rates)


def test_lagrange_derivative_matrix_differentiates_polynomials_exactly():
    tau = np.concatenate([[0.0], np.array(ca.collocation_points(3, "radau"))])
    d = lagrange_derivative_matrix(tau)
    p = lambda t: 2 * t**3 - t + 0.5
    dp = lambda t: 6 * t**2 - 1
    np.testing.assert_allclose(p(tau) @ d, dp(tau), atol=1e-12)


@pytest.mark.parametrize("transcription", [HermiteSimpson(), Radau(3)], ids=["hs", "radau3"])
def test_control_interpolant_passes_through_the_control_points(transcription):
    mesh = np.array([0.2, 0.5, 0.3])
    _, control_tau = transcription.points(mesh)
    rng = np.random.default_rng(1)
    controls = rng.normal(size=(2, len(control_tau)))
    np.testing.assert_allclose(interpolate_controls(transcription, mesh, controls, control_tau), controls, atol=1e-12)
