"""Closed-loop guidance: the rest of the transfer re-solved from the estimated state, to a fixed arrival.

The plan's span [0, T_f] is cut into guidance segments (a day each, :data:`SEGMENT_DAYS`, and
:data:`ENDGAME_SEGMENT_HOURS` in the last :data:`ENDGAME_DAYS` days), on each of which the spacecraft
holds one thrust-vector command w (cone model, RTN, in units of the plan's a_c (r0/r)^k: the
voltage sets |w|, the attitude its direction). The plan's own commands, averaged over each segment,
are the reference; flown in the design wind (RK4, :data:`SUBSTEPS` steps a segment) they give the
reference trajectory X_j, and along it the sensitivities of the arrival state to the state at each
boundary (P_j = dX_N/dX_j) and to each segment's command (B_j = dX_N/dw_j), all built once per plan
with CasADi and shared by every spacecraft.

A re-solve at boundary j, from the estimated state x, is the fixed-arrival-date rendezvous
linearized about the reference: the commands w_i = W_i + d_i (i >= j) of least sum h_i |d_i|^2
whose predicted arrival P_j (x - X_j) + sum_i B_i d_i + (X_N - target) is the target, within the
law's limits (|w| <= cap, within the cone about the Sun line; a coast of the plan stays a coast).
Written in each command's own frame the limits are bounds, and the problem is solved through its
dual, six multipliers per spacecraft, by a semi-smooth Newton method (:meth:`Guidance.resolve`),
warm-started from the last re-solve's multipliers and vectorized over the ensemble: cheap enough
to be repeated every day. Since the truth is re-measured at every decision, the linearization
error of one re-solve is corrected by the next, and the horizon shrinks to the last hours. A
re-solve whose commands still predict a miss above the acceptance (:data:`ACCEPT_KM`,
:data:`ACCEPT_M_S`) has not reached it and is counted; the spacecraft keeps its current commands
unless the new ones predict a smaller miss.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, rk4_step
from esail_opt.astro.sail_dynamics import sail_rhs
from esail_opt.errors import PlanError
from esail_opt.nav.controls import controls_at, law_from_plan
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.target import target_track
from esail_opt.physics.laws import info_of
from esail_opt.physics.sail_thrust import SailThrust
from esail_opt.units import DAY_S

SEGMENT_DAYS = 1.0
ENDGAME_DAYS = 3.0
ENDGAME_SEGMENT_HOURS = 6.0
SUBSTEPS = 2
NEWTON_ITERATIONS = 25
NEWTON_TOLERANCE = 1e-4  # of the acceptance: 34 m and 0.05 mm/s
LINE_SEARCH_HALVINGS = 10
ACCEPT_KM = 339.0  # predicted arrival miss a re-solve must reach (position) ...
ACCEPT_M_S = 0.5  # ... and velocity


def miss_size(miss: np.ndarray) -> np.ndarray:
    """A miss (6, n, canonical) as one number per spacecraft: each part over its acceptance."""
    km = np.linalg.norm(miss[:3], axis=0) * CANONICAL.length_m / 1e3
    m_s = np.linalg.norm(miss[3:], axis=0) * CANONICAL.speed_m_s
    return km / ACCEPT_KM + m_s / ACCEPT_M_S


def guidance_grid(t_end_s: float, segment_days: float = SEGMENT_DAYS, endgame_days: float = ENDGAME_DAYS,
                  endgame_segment_hours: float = ENDGAME_SEGMENT_HOURS) -> np.ndarray:
    """Segment boundaries (s after the plan epoch): daily, then every few hours in the end game, ending at T_f."""
    t_end_game = max(0.0, t_end_s - endgame_days * DAY_S)
    cruise = np.arange(0.0, t_end_game, segment_days * DAY_S)
    late = t_end_s - endgame_segment_hours * 3600.0 * np.arange(int(endgame_days * 24 / endgame_segment_hours), 0, -1)
    late = late[late > (cruise[-1] if cruise.size else 0.0) + 3600.0]
    return np.concatenate([cruise, late, [t_end_s]])


def _step(thrust: SailThrust, substeps: int) -> ca.Function:
    """Design-wind RK4 over one segment: (x [canonical], w [RTN], h [TU]) -> x_next, dx_next/dx, dx_next/dw."""
    x, w, h = ca.SX.sym("x", 6), ca.SX.sym("w", 3), ca.SX.sym("h")

    def f(y):
        return sail_rhs(thrust, y, w)[0]

    y, dt = x, h / substeps
    for _ in range(substeps):
        y = rk4_step(f, y, dt)
    return ca.Function("guidance_step", [x, w, h], [y, ca.jacobian(y, x), ca.jacobian(y, w)])


@dataclass
class Guidance:
    """The reference and its sensitivities (canonical units inside), built once per plan."""

    grid_s: np.ndarray  # (N + 1,) boundaries
    reference_commands: np.ndarray  # (3, N) w per segment
    reference_states: np.ndarray  # (6, N + 1) canonical
    to_arrival_from_state: np.ndarray  # (N + 1, 6, 6) P_j
    to_arrival_from_command: np.ndarray  # (N, 6, 3) B_j
    gram: np.ndarray  # (N + 1, 6, 6) M_j = sum_{i >= j} E_i E_i^T / h_i over the allowed components
    reference_miss: np.ndarray  # (6,) X_N - target (canonical)
    target_si: np.ndarray  # (6,) the target at T_f
    cap: float  # |w| <= cap
    cos_cone: float
    thrust: SailThrust
    frames: np.ndarray  # (N, 3, 3) columns: along w, along the cone angle, around the Sun line
    lower: np.ndarray  # (3, N) bounds of the correction in that frame
    upper: np.ndarray
    allowed: np.ndarray  # (3, N) the components each segment may use (1 or 0)
    to_arrival_from_frame: np.ndarray  # (N, 6, 3) E_i = B_i frame_i

    @property
    def n_segments(self) -> int:
        return self.grid_s.size - 1

    @property
    def durations_tu(self) -> np.ndarray:
        return np.diff(self.grid_s) / CANONICAL.time_s

    def predicted_miss(self, j: int, dx: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Predicted arrival minus target (6, n) from boundary j: state deviation dx (6, n), corrections d (3, N, n)."""
        return (self.reference_miss[:, None] + self.to_arrival_from_state[j] @ dx
                + np.einsum("kab,bkn->an", self.to_arrival_from_command[j:], d[:, j:]))

    def project(self, w: np.ndarray) -> np.ndarray:
        """Nearest command within the limits (3, ..., n): within the cone about +R, |w| <= cap."""
        side = np.sqrt(w[1] ** 2 + w[2] ** 2)
        tan = math.sqrt(max(1.0 - self.cos_cone**2, 0.0)) / self.cos_cone
        out = w.copy()
        outside = side > tan * w[0] + 1e-15  # also every command with a sunward component
        # projection on the cone's surface along the (R, side) plane
        ux, uy = self.cos_cone, math.sqrt(1.0 - self.cos_cone**2)
        along = np.maximum(w[0] * ux + side * uy, 0.0)
        scale = np.where(side > 0, along * uy / np.maximum(side, 1e-300), 0.0)
        out[0] = np.where(outside, along * ux, w[0])
        out[1] = np.where(outside, w[1] * scale, w[1])
        out[2] = np.where(outside, w[2] * scale, w[2])
        norm = np.sqrt(np.sum(out**2, axis=0))
        return out * np.minimum(1.0, self.cap / np.maximum(norm, 1e-300))

    def resolve(self, j: int, dx: np.ndarray, d: np.ndarray, warm: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Re-solve from boundary j: new corrections (3, N, n), their predicted miss (6, n), the multipliers (6, n).

        Each segment's correction e is written in the frame of its reference command (along w, along
        the cone angle, around the Sun line: :attr:`frames`), where the law's limits are bounds to
        first order (:attr:`lower`, :attr:`upper`: |w| in [0, cap], the cone angle in [0, its
        maximum]; a coast stays a coast). The problem, least sum h_i |e_i|^2 with the predicted
        miss zero and e within its bounds, is solved through its dual: for multipliers lam of the
        six arrival conditions the best e_i is clip(E_i^T lam / h_i) (E_i = B_i frame_i), and lam
        solves the six piecewise-linear equations miss(lam) = 0 by a semi-smooth Newton method
        (Jacobian: the sum of E_i D_i E_i^T / h_i, D_i the components not at a bound) with step
        halving, from the unbounded solution or from the multipliers of the last re-solve (``warm``),
        whichever misses less. The commands are then projected on the exact limits.
        Where the limits make the miss unreachable, the smallest miss found is returned.
        """
        k = self.n_segments - j
        weight = np.repeat(1.0 / self.durations_tu[j:], 3)[:, None]  # (3k, 1): 1 / h_i per component
        E = self.to_arrival_from_frame[j:].transpose(1, 0, 2).reshape(6, 3 * k)  # columns: segment-major
        lo = self.lower[:, j:].T.reshape(-1, 1)
        hi = self.upper[:, j:].T.reshape(-1, 1)
        base = self.reference_miss[:, None] + self.to_arrival_from_state[j] @ dx
        n = dx.shape[1]

        def solve_for(lam, cols):
            free = (E.T @ lam) * weight
            e = np.clip(free, lo, hi)
            return e, (free > lo) & (free < hi), base[:, cols] + E @ e

        lam = -np.linalg.pinv(self.gram[j], rcond=1e-12, hermitian=True) @ base
        everyone = np.arange(n)
        e, free, miss = solve_for(lam, everyone)
        size = miss_size(miss)
        if warm is not None:
            e_w, free_w, miss_w = solve_for(warm, everyone)
            size_w = miss_size(miss_w)
            use = size_w < size
            lam, e = np.where(use, warm, lam), np.where(use, e_w, e)
            free, miss, size = np.where(use, free_w, free), np.where(use, miss_w, miss), np.where(use, size_w, size)
        for _ in range(NEWTON_ITERATIONS):
            todo = np.flatnonzero(size > NEWTON_TOLERANCE)  # only the spacecraft not yet converged
            if todo.size == 0:
                break
            J = (E[None] * (free[:, todo] * weight).T[:, None, :]) @ E.T  # (n, 6, 6): sum over the free components
            step = -np.einsum("nab,bn->an", np.linalg.pinv(J, rcond=1e-12, hermitian=True), miss[:, todo])
            alpha = np.ones(todo.size)
            for _ in range(LINE_SEARCH_HALVINGS):  # halve the step where it does not shrink the miss
                e_t, free_t, miss_t = solve_for(lam[:, todo] + alpha * step, todo)
                size_t = miss_size(miss_t)
                better = size_t < size[todo]
                if better.all():
                    break
                alpha = np.where(better, alpha, 0.5 * alpha)
            if not better.any():
                break
            sel = todo[better]
            lam[:, sel] = lam[:, sel] + alpha[better] * step[:, better]
            e[:, sel], free[:, sel], miss[:, sel], size[sel] = e_t[:, better], free_t[:, better], miss_t[:, better], size_t[better]
        e = e.reshape(k, 3, n).transpose(1, 0, 2)
        W = self.reference_commands[:, j:, None]
        w = self.project(W + np.einsum("kab,bkn->akn", self.frames[j:], e))
        new = d.copy()
        new[:, j:] = w - W
        return new, base + np.einsum("kab,bkn->an", self.to_arrival_from_command[j:], w - W), lam

    def acceptable(self, miss: np.ndarray) -> np.ndarray:
        """Whether a predicted miss (6, n, canonical) is within the acceptance of a re-solve."""
        km = np.linalg.norm(miss[:3], axis=0) * CANONICAL.length_m / 1e3
        m_s = np.linalg.norm(miss[3:], axis=0) * CANONICAL.speed_m_s
        return (km <= ACCEPT_KM) & (m_s <= ACCEPT_M_S)


def build_guidance(plan: NavigationPlan, cap: float, grid_s: np.ndarray | None = None, substeps: int = SUBSTEPS) -> Guidance:
    """Reference commands, trajectory and sensitivities of ``plan`` (a cone-model plan) for commands |w| <= ``cap``."""
    law = law_from_plan(plan)
    if not info_of(law).guidance:
        from esail_opt.physics.laws import LAWS

        able = ", ".join(name for name, info in LAWS.items() if info.guidance)
        raise PlanError(f"closed-loop guidance cannot re-solve the controls of law {plan.sail['law']!r}; it flies plans "
                        f"of: {able}")
    if not (math.isfinite(cap) and cap > 0):
        raise PlanError(f"guidance command cap = {cap!r}; allowed: a positive number (the thrust ratio at V0)")
    thrust = SailThrust(law, 3)
    grid = guidance_grid(plan.t_end_s) if grid_s is None else np.asarray(grid_s, dtype=float)
    n = grid.size - 1
    commands = np.zeros((3, n))
    for i in range(n):  # the plan's command averaged over the segment (a coast inside counts as zero)
        ts = np.linspace(grid[i], grid[i + 1], 25)
        u, _ = controls_at(plan, ts)
        commands[: u.shape[0], i] = np.trapezoid(u, ts, axis=1) / (grid[i + 1] - grid[i])
    h = np.diff(grid) / CANONICAL.time_s
    step = _step(thrust, substeps)
    x = np.concatenate([np.asarray(plan.departure_state[:3]) / CANONICAL.length_m,
                        np.asarray(plan.departure_state[3:]) / CANONICAL.speed_m_s])
    states = np.empty((6, n + 1))
    states[:, 0] = x
    A = np.empty((n, 6, 6))
    G = np.empty((n, 6, 3))
    for i in range(n):
        y, a, g = step(states[:, i], commands[:, i], h[i])
        states[:, i + 1] = np.asarray(y).ravel()
        A[i], G[i] = np.asarray(a), np.asarray(g)
    P = np.empty((n + 1, 6, 6))
    B = np.empty((n, 6, 3))
    P[n] = np.eye(6)
    for i in range(n - 1, -1, -1):
        B[i] = P[i + 1] @ G[i]
        P[i] = P[i + 1] @ A[i]
    target = target_track(plan, np.array([plan.t_end_s]))[:, 0]
    target_c = np.concatenate([target[:3] / CANONICAL.length_m, target[3:] / CANONICAL.speed_m_s])
    frames, lower, upper, allowed = command_frames(commands, float(cap), law.max_cone_angle_rad)
    E_all = np.einsum("kab,kbc->kac", B, frames)
    E = E_all * allowed.T[:, None, :]
    per_segment = np.einsum("kab,kcb->kac", E, E) / h[:, None, None]
    gram = np.concatenate([np.cumsum(per_segment[::-1], axis=0)[::-1], np.zeros((1, 6, 6))], axis=0)
    return Guidance(grid, commands, states, P, B, gram, states[:, n] - target_c, target, float(cap),
                    math.cos(law.max_cone_angle_rad), thrust, frames, lower, upper, allowed, E_all)


def command_frames(commands: np.ndarray, cap: float, cone_rad: float) -> tuple[np.ndarray, ...]:
    """Per segment the frame of its command (along w, the cone angle alpha, the azimuth beta) and the bounds there.

    A command w = rho (cos a, sin a cos b, sin a sin b): a correction e in this frame changes rho
    by e_1, the cone angle by e_2 / rho, the azimuth freely (e_3); rho in [0, cap] and a in [0, the
    cone's half-angle] give the bounds (to first order). A coast (rho = 0) stays a coast.
    """
    n = commands.shape[1]
    rho = np.linalg.norm(commands, axis=0)
    thrusting = rho > 1e-9
    a = np.where(thrusting, np.arctan2(np.hypot(commands[1], commands[2]), commands[0]), 0.0)
    b = np.where(thrusting, np.arctan2(commands[2], commands[1]), 0.0)
    along = np.stack([np.cos(a), np.sin(a) * np.cos(b), np.sin(a) * np.sin(b)])
    tilt = np.stack([-np.sin(a), np.cos(a) * np.cos(b), np.cos(a) * np.sin(b)])
    around = np.stack([np.zeros(n), -np.sin(b), np.cos(b)])
    frames = np.stack([along, tilt, around], axis=1).transpose(2, 0, 1)  # (N, 3 components, 3 columns)
    a = np.minimum(a, cone_rad)
    lower = np.stack([-rho, -rho * a, np.where(thrusting, -np.inf, 0.0)])
    upper = np.stack([cap - rho, rho * (cone_rad - a), np.where(thrusting, np.inf, 0.0)])
    allowed = np.repeat(thrusting[None].astype(float), 3, axis=0)
    return frames, lower, upper, allowed


__all__ = ["Guidance", "build_guidance", "command_frames", "guidance_grid", "miss_size"]
