"""Collocation of one phase: Hermite-Simpson (compressed) and Legendre-Gauss-Radau, each owning its grid.

A phase of duration T (a decision variable) is cut into segments with fractions ``mesh`` (summing
to 1). A transcription is a strategy class, registered by the name problems and plans give it
(:data:`TRANSCRIPTIONS`). It lays out a phase's state and control variables and returns the
collocation defects (:meth:`Transcription.transcribe`), and it owns the **grid** of a mesh
(:class:`Grid`): the segment boundaries, the normalized times of its state and control points,
which control points belong to which segment and how they are interpolated. The NLP, mesh
refinement, the plan (its control points and interpolation rule), the replay and the ensembles all
ask the grid, so that a solution is interpolated exactly as the transcription implies:

* Hermite-Simpson: states at the mesh nodes, controls at nodes and segment midpoints; the state is
  the cubic Hermite interpolant and the control the quadratic through node, midpoint, node
  (fourth order in the state);
* Radau (LGR) of degree d: states at the segment start and d Radau points (the last one is the
  segment end), controls at the d Radau points; both are Lagrange polynomials on each segment
  (order 2d - 1 at the mesh points).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, ClassVar, Literal

import casadi as ca
import numpy as np

MAX_ORDER = 5.0  # the highest order a replay miss was measured to fall with (Radau-3; tests/test_transcription.py)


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


def mesh_nodes(mesh) -> np.ndarray:
    """The segment boundaries in [0, 1] of segment fractions ``mesh`` (the last exactly 1)."""
    nodes = np.concatenate([[0.0], np.cumsum(np.asarray(mesh, dtype=float))])
    nodes[-1] = 1.0
    return nodes


@dataclass
class PhaseVariables:
    """Symbols of one transcribed phase and the normalized times of its points."""

    states: ca.SX | ca.MX  # (nx, n_state_points)
    controls: ca.SX | ca.MX  # (nu, n_control_points)
    state_tau: np.ndarray  # normalized times in [0, 1]
    control_tau: np.ndarray
    defects: ca.SX | ca.MX


@dataclass(frozen=True)
class Grid:
    """The points of a transcription on one mesh, and the interpolation of its controls.

    ``nodes``: the segment boundaries; ``state_tau``, ``control_tau``: the normalized times of the
    state and control points; segment k's first and last state points are columns
    :meth:`state_columns` (k) and its controls the columns :meth:`control_slice` (k).
    """

    transcription: "Transcription"
    mesh: np.ndarray
    nodes: np.ndarray
    state_tau: np.ndarray
    control_tau: np.ndarray

    @property
    def segments(self) -> int:
        return len(self.mesh)

    def state_columns(self, k: int) -> tuple[int, int]:
        """The state columns at the start and end of segment k."""
        d = self.transcription.states_per_segment
        return k * d, (k + 1) * d

    def control_slice(self, k: int) -> slice:
        return self.transcription.control_slice(k)

    def segment_of(self, tau) -> np.ndarray:
        """The segment each normalized time falls in (a node belongs to the segment the transcription says)."""
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
        return np.clip(np.searchsorted(self.nodes, tau, side=self.transcription.node_side) - 1, 0, self.segments - 1)

    def interpolate_controls(self, controls: np.ndarray, tau) -> np.ndarray:
        """Controls (nu, len(tau)) at normalized times ``tau`` by the transcription's own interpolant."""
        tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), 0.0, 1.0)
        seg = self.segment_of(tau)
        out = np.empty((controls.shape[0], tau.size))
        for k in np.unique(seg):
            sel = seg == k
            s = (tau[sel] - self.nodes[k]) / self.mesh[k]
            out[:, sel] = controls[:, self.control_slice(int(k))] @ np.vstack(self.transcription.control_weights(s))
        return out


class Transcription:
    """Base of the collocation strategies (see the module docstring): a registered name and a grid."""

    name: ClassVar[str] = ""
    title: ClassVar[str] = ""  # the name a figure or table prints
    states_per_segment: ClassVar[int] = 1  # state columns a segment adds
    node_side: ClassVar[Literal["left", "right"]] = (
        "right"  # "right": a node belongs to the segment it starts; "left": the one it ends
    )

    def __init__(self, degree: int = 3):
        """``degree``: the collocation points per segment, for the transcriptions that take one."""

    @property
    def order(self) -> float:
        """The order q at which the replay miss falls with the segments N (as N^-q)."""
        raise NotImplementedError

    def cache_key(self) -> tuple:
        return (self.name,)

    def grid(self, mesh) -> Grid:
        mesh = np.asarray(mesh, dtype=float)
        state_tau, control_tau = self.points(mesh)
        return Grid(self, mesh, mesh_nodes(mesh), state_tau, control_tau)

    def points(self, mesh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def control_slice(self, k: int) -> slice:
        raise NotImplementedError

    def control_weights(self, s) -> list:
        """Weights of one segment's control points at local time s in [0, 1] (numbers, arrays or CasADi symbols)."""
        raise NotImplementedError

    def transcribe(
        self,
        f: ca.Function,
        nx: int,
        nu: int,
        duration,
        mesh: np.ndarray,
        tag: str,
        mesh_symbols=None,
        extra=(),
        symbolic: Any = ca.SX,
    ) -> PhaseVariables:
        """Variables and defects of one phase; ``mesh_symbols`` (n,) stand for the fractions in the defects when
        given (the numeric ``mesh`` still places the points), ``extra`` are further inputs of ``f`` shared by every point.
        ``symbolic``: the type of the state and control symbols (ca.SX, or ca.MX, where ``f`` stays one mapped call)."""
        raise NotImplementedError


class HermiteSimpson(Transcription):
    """Compressed Hermite-Simpson collocation (fourth order in the state)."""

    name = "hermite_simpson"
    title = "Hermite-Simpson"
    states_per_segment = 1
    node_side: ClassVar[Literal["left", "right"]] = (
        "right"  # the interpolant is continuous at a node: either segment gives the same control
    )

    @property
    def order(self) -> float:
        return 4.0

    def points(self, mesh):
        nodes = mesh_nodes(mesh)
        mids = 0.5 * (nodes[:-1] + nodes[1:])
        control = np.empty(2 * len(mesh) + 1)
        control[0::2], control[1::2] = nodes, mids
        return nodes, control

    def control_slice(self, k):
        return slice(2 * k, 2 * k + 3)

    def control_weights(self, s):
        return [(2 * s - 1) * (s - 1), 4 * s * (1 - s), s * (2 * s - 1)]  # the quadratic through s = 0, 1/2, 1

    def transcribe(self, f, nx, nu, duration, mesh, tag, mesh_symbols=None, extra=(), symbolic=ca.SX):
        n = len(mesh)
        state_tau, control_tau = self.points(mesh)
        x = symbolic.sym(f"x_{tag}", nx, n + 1)
        u = symbolic.sym(f"u_{tag}", nu, 2 * n + 1)
        h = duration * (ca.DM(mesh).T if mesh_symbols is None else mesh_symbols.T)  # (1, n)
        f_nodes = f.map(n + 1)(x, u[:, 0::2], *extra)
        x_mid = 0.5 * (x[:, :-1] + x[:, 1:]) + ca.repmat(h, nx, 1) / 8.0 * (f_nodes[:, :-1] - f_nodes[:, 1:])
        f_mid = f.map(n)(x_mid, u[:, 1::2], *extra)
        defects = x[:, 1:] - x[:, :-1] - ca.repmat(h, nx, 1) / 6.0 * (f_nodes[:, :-1] + 4.0 * f_mid + f_nodes[:, 1:])
        return PhaseVariables(x, u, state_tau, control_tau, ca.vec(defects))


class Radau(Transcription):
    """Legendre-Gauss-Radau collocation of a given degree per segment."""

    name = "radau"
    title = "Radau"
    node_side: ClassVar[Literal["left", "right"]] = (
        "left"  # a segment's last Radau point is its end node: the node belongs to the segment it ends
    )

    def __init__(self, degree: int = 3):
        self.degree = degree
        self.tau, self.derivative = _radau_constants(degree)

    @property
    def states_per_segment(self) -> int:  # type: ignore[override]
        return self.degree

    @property
    def order(self) -> float:
        return min(MAX_ORDER, 2.0 * self.degree - 1.0)

    def cache_key(self):
        return (self.name, self.degree)

    def points(self, mesh):
        nodes = mesh_nodes(mesh)
        inner = (nodes[:-1, None] + mesh[:, None] * self.tau[None, :]).ravel()
        inner[-1] = 1.0
        return np.concatenate([[0.0], inner]), inner

    def control_slice(self, k):
        return slice(k * self.degree, (k + 1) * self.degree)

    def control_weights(self, s):
        pts, d = self.tau, self.degree
        out = []
        for j in range(d):
            w = 1.0
            for m in range(d):
                if m != j:
                    w = w * (s - pts[m]) / (pts[j] - pts[m])
            out.append(w)
        return out

    def transcribe(self, f, nx, nu, duration, mesh, tag, mesh_symbols=None, extra=(), symbolic=ca.SX):
        n, d = len(mesh), self.degree
        state_tau, control_tau = self.points(mesh)
        x = symbolic.sym(f"x_{tag}", nx, n * d + 1)
        u = symbolic.sym(f"u_{tag}", nu, n * d)
        f_col = f.map(n * d)(x[:, 1:], u, *extra)
        dmat = ca.DM(self.derivative[:, 1:])  # (d+1, d)
        fractions = mesh if mesh_symbols is None else mesh_symbols
        defects = []
        for k in range(n):
            xk = x[:, k * d : k * d + d + 1]
            defects.append(ca.mtimes(xk, dmat) - duration * fractions[k] * f_col[:, k * d : (k + 1) * d])
        return PhaseVariables(x, u, state_tau, control_tau, ca.vec(ca.horzcat(*defects)))


@lru_cache(maxsize=None)
def _radau_constants(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """The Radau points of ``degree`` and the derivative matrix on [0, points], computed once per degree
    (a solve makes its transcription dozens of times) and read-only, since every instance shares them."""
    tau = radau_points(degree)
    derivative = lagrange_derivative_matrix(np.concatenate([[0.0], tau]))
    tau.setflags(write=False)
    derivative.setflags(write=False)
    return tau, derivative


TRANSCRIPTIONS: dict[str, type[Transcription]] = {"hermite_simpson": HermiteSimpson, "radau": Radau}
"""The transcriptions by the names problems (``solver.transcription``) and plans (``interpolation``) give them."""


def make_transcription(name: str, radau_degree: int = 3) -> Transcription:
    """The transcription strategy called ``name`` (``radau_degree`` for the degree-taking ones)."""
    cls = TRANSCRIPTIONS.get(name)
    if cls is None:
        raise ValueError(f"transcription = {name!r}; allowed: {', '.join(TRANSCRIPTIONS)}")
    return cls(radau_degree)


def interpolate_controls(
    transcription: Transcription, mesh: np.ndarray, controls: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """Controls (nu, len(tau)) at normalized times ``tau``, by the transcription's own interpolant."""
    return transcription.grid(mesh).interpolate_controls(controls, tau)
