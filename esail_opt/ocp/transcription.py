"""Collocation of one phase: Hermite-Simpson (compressed) and Legendre-Gauss-Radau.

A phase of duration T (a decision variable) is cut into segments with fractions ``mesh`` (summing
to 1). Each transcription lays out the phase's state and control variables, returns the collocation
defects, and knows the normalized times of its state and control points, so a solution can be
interpolated exactly as the transcription implies:

* Hermite-Simpson: states at the mesh nodes, controls at nodes and segment midpoints; the state is
  the cubic Hermite interpolant and the control the quadratic through node, midpoint, node.
* Radau (LGR) of degree d: states at the segment start and d Radau points (the last one is the
  segment end), controls at the d Radau points; both are Lagrange polynomials on each segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


def radau_points(degree: int) -> np.ndarray:
    """LGR collocation points on (0, 1] (the last is 1)."""
    return np.array(ca.collocation_points(degree, "radau"))


def lagrange_derivative_matrix(tau: np.ndarray) -> np.ndarray:
    """D[i, j] = derivative of the i-th Lagrange basis polynomial of nodes ``tau`` at tau[j]."""
    n = len(tau)
    d = np.zeros((n, n))
    for i in range(n):
        others = np.delete(tau, i)
        coeffs = np.poly(others) / np.prod(tau[i] - others)
        d[i] = np.polyval(np.polyder(coeffs), tau)
    return d


@dataclass
class PhaseVariables:
    """Symbols of one transcribed phase and the normalized times of its points."""

    states: ca.SX  # (nx, n_state_points)
    controls: ca.SX  # (nu, n_control_points)
    state_tau: np.ndarray  # normalized times in [0, 1]
    control_tau: np.ndarray
    defects: ca.SX


class HermiteSimpson:
    """Compressed Hermite-Simpson collocation (fourth order in the state)."""

    name = "hermite_simpson"

    def points(self, mesh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nodes = np.concatenate([[0.0], np.cumsum(mesh)])
        nodes[-1] = 1.0
        mids = 0.5 * (nodes[:-1] + nodes[1:])
        control = np.empty(2 * len(mesh) + 1)
        control[0::2], control[1::2] = nodes, mids
        return nodes, control

    def transcribe(self, f: ca.Function, nx: int, nu: int, duration, mesh: np.ndarray, tag: str,
                   mesh_symbols=None, extra=()) -> PhaseVariables:
        """Variables and defects of one phase; ``mesh_symbols`` (n,) stand for the fractions in the
        defects when given (the numeric ``mesh`` still places the points), ``extra`` are further
        inputs of ``f`` shared by every point."""
        n = len(mesh)
        state_tau, control_tau = self.points(mesh)
        x = ca.SX.sym(f"x_{tag}", nx, n + 1)
        u = ca.SX.sym(f"u_{tag}", nu, 2 * n + 1)
        h = duration * (ca.DM(mesh).T if mesh_symbols is None else mesh_symbols.T)  # (1, n)
        f_nodes = f.map(n + 1)(x, u[:, 0::2], *extra)
        x_mid = 0.5 * (x[:, :-1] + x[:, 1:]) + ca.repmat(h, nx, 1) / 8.0 * (f_nodes[:, :-1] - f_nodes[:, 1:])
        f_mid = f.map(n)(x_mid, u[:, 1::2], *extra)
        defects = x[:, 1:] - x[:, :-1] - ca.repmat(h, nx, 1) / 6.0 * (f_nodes[:, :-1] + 4.0 * f_mid + f_nodes[:, 1:])
        return PhaseVariables(x, u, state_tau, control_tau, ca.vec(defects))


class Radau:
    """Legendre-Gauss-Radau collocation of a given degree per segment."""

    name = "radau"

    def __init__(self, degree: int = 3):
        self.degree = degree
        self.tau = radau_points(degree)
        self.derivative = lagrange_derivative_matrix(np.concatenate([[0.0], self.tau]))

    def points(self, mesh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nodes = np.concatenate([[0.0], np.cumsum(mesh)])
        nodes[-1] = 1.0
        inner = (nodes[:-1, None] + mesh[:, None] * self.tau[None, :]).ravel()
        inner[-1] = 1.0
        return np.concatenate([[0.0], inner]), inner

    def transcribe(self, f: ca.Function, nx: int, nu: int, duration, mesh: np.ndarray, tag: str,
                   mesh_symbols=None, extra=()) -> PhaseVariables:
        """Variables and defects of one phase (``mesh_symbols`` and ``extra`` as for Hermite-Simpson)."""
        n, d = len(mesh), self.degree
        state_tau, control_tau = self.points(mesh)
        x = ca.SX.sym(f"x_{tag}", nx, n * d + 1)
        u = ca.SX.sym(f"u_{tag}", nu, n * d)
        f_col = f.map(n * d)(x[:, 1:], u, *extra)
        dmat = ca.DM(self.derivative[:, 1:])  # (d+1, d)
        fractions = mesh if mesh_symbols is None else mesh_symbols
        defects = []
        for k in range(n):
            xk = x[:, k * d: k * d + d + 1]
            defects.append(ca.mtimes(xk, dmat) - duration * fractions[k] * f_col[:, k * d: (k + 1) * d])
        return PhaseVariables(x, u, state_tau, control_tau, ca.vec(ca.horzcat(*defects)))


def make_transcription(name: str, radau_degree: int = 3):
    """The transcription strategy called ``name`` ("hermite_simpson" or "radau")."""
    if name == "hermite_simpson":
        return HermiteSimpson()
    if name == "radau":
        return Radau(radau_degree)
    raise ValueError(f"transcription = {name!r}; allowed: hermite_simpson, radau")


# --- interpolation of a solved phase, exactly as the transcription implies ----------------------

def interpolate_controls(transcription, mesh: np.ndarray, controls: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Controls (nu, len(tau)) at normalized times ``tau``, by the transcription's own interpolant."""
    nodes = np.concatenate([[0.0], np.cumsum(mesh)])
    nodes[-1] = 1.0
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    # A segment boundary belongs to the segment it ends for Radau (its last collocation point) and
    # to either for Hermite-Simpson (the interpolant is continuous there).
    side = "right" if isinstance(transcription, HermiteSimpson) else "left"
    seg = np.clip(np.searchsorted(nodes, tau, side=side) - 1, 0, len(mesh) - 1)
    s = (tau - nodes[seg]) / mesh[seg]
    out = np.empty((controls.shape[0], len(tau)))
    if isinstance(transcription, HermiteSimpson):
        u0, um, u1 = controls[:, 2 * seg], controls[:, 2 * seg + 1], controls[:, 2 * seg + 2]
        # quadratic through s = 0, 1/2, 1
        out[:] = u0 * (2 * s - 1) * (s - 1) + um * 4 * s * (1 - s) + u1 * s * (2 * s - 1)
        return out
    d = transcription.degree
    pts = transcription.tau
    for i in range(len(tau)):
        k = seg[i]
        basis = np.array([np.prod([(s[i] - pts[m]) / (pts[j] - pts[m]) for m in range(d) if m != j]) for j in range(d)])
        out[:, i] = controls[:, k * d:(k + 1) * d] @ basis
    return out
