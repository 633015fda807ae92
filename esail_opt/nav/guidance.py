"""Closed-loop guidance: the rest of the transfer re-solved from the estimated state, to an arrival date.

The plan's span [0, T_f] is cut into guidance segments (a day each, :data:`SEGMENT_DAYS`, and
:data:`ENDGAME_SEGMENT_HOURS` in the last :data:`ENDGAME_DAYS` days), on each of which the spacecraft
holds one thrust-vector command w (RTN, in units of the plan's a_c (r0/r)^k: the voltage sets |w|,
the attitude its direction; a sail-normal law flies w through its :class:`~esail_opt.nav.command_map.CommandMap`).
The plan's own thrust, averaged over each segment, is the reference; flown in the design wind (RK4,
:data:`SUBSTEPS` steps a segment) it gives the reference trajectory X_j, and along it the
sensitivities of the arrival state to the state at each boundary (P_j = dX_a/dX_j) and to each
segment's command (B_j = dX_a/dw_j), all built once per plan with CasADi and shared by every spacecraft.

The arrival date is free within a delay: the reference goes on past T_f for ``delay_days`` with the
spacecraft coasting with the target (the plan's arrival state is the target's), and every
:data:`DELAY_STEP_DAYS` of it is a candidate arrival date (:class:`Arrival`) with its own
sensitivities. A spacecraft aims at the plan's date; when a re-solve cannot meet it (the predicted
miss stays above the acceptance within the thrust the wind is likely to give), it aims at the next
candidate, using the segments past T_f (coasts, which may thrust) as its reserve, and reports the
delay.

A re-solve at boundary j, from the estimated state x, is the rendezvous at the arrival date t_a
linearized about the reference: the commands w_i = W_i + d_i (j <= i < a) of least sum h_i |d_i|^2
whose predicted arrival P_j (x - X_j) + sum_i B_i d_i + (X_a - target) is the target, within the
law's limits (|w| <= cap m(psi), within the largest thrust angle; a coast of the plan thrusts only
along the direction of its nearest thrust arc). Written in each command's own frame the limits are
bounds, and the problem is solved through its dual, six multipliers per spacecraft, by a semi-smooth
Newton method (:meth:`Guidance.resolve`), warm-started from the last re-solve's multipliers and
vectorized over the ensemble: cheap enough to be repeated every day. Since the truth is re-measured
at every decision, the linearization error of one re-solve is corrected by the next, and the horizon
shrinks to the last hours. A re-solve whose commands still predict a miss above the acceptance
(:data:`ACCEPT_RADII` of the target's radius and :data:`ACCEPT_M_S`) has not reached it; the
spacecraft keeps its current commands unless the new ones predict a smaller miss.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from esail_opt.astro.dynamics import CANONICAL, rk4_step
from esail_opt.astro.sail_dynamics import sail_rhs
from esail_opt.errors import PlanError
from esail_opt.nav.command_map import CommandMap, command_map, command_of
from esail_opt.nav.controls import controls_at, law_from_plan, plan_thrust
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.target import target_track
from esail_opt.physics.laws import LAWS, info_of
from esail_opt.physics.sail_thrust import SailThrust
from esail_opt.physics.vectoring import ConeModel
from esail_opt.units import DAY_S

SEGMENT_DAYS = 1.0
ENDGAME_DAYS = 3.0
ENDGAME_SEGMENT_HOURS = 6.0
SUBSTEPS = 2
AVERAGING_SAMPLES = 25  # samples of the plan's thrust per segment for the reference command
NEWTON_ITERATIONS = 25
NEWTON_TOLERANCE = 1e-4  # of the acceptance
LINE_SEARCH_HALVINGS = 10
# the step lengths the line search tries, in batches evaluated at once: the full Newton step, then its
# halvings (a batch costs one evaluation of all its lengths; most steps are taken in the first two)
LINE_SEARCH_STAGES = tuple(
    0.5 ** np.asarray(stage, dtype=float) for stage in ((0,), (1, 2, 3), tuple(range(4, LINE_SEARCH_HALVINGS)))
)
PSEUDO_INVERSE_RCOND = 1e-12  # eigenvalues of the Newton matrix below this share of its largest are dropped
ACCEPT_RADII = (
    0.1  # predicted arrival miss a re-solve must reach: this share of the target's radius (339 km at Mars) ...
)
ACCEPT_M_S = 0.5  # ... and this relative speed
DELAY_STEP_DAYS = 5.0  # the candidate arrival dates past the plan's


def guidance_grid(
    arrivals_s,
    segment_days: float = SEGMENT_DAYS,
    endgame_days: float = ENDGAME_DAYS,
    endgame_segment_hours: float = ENDGAME_SEGMENT_HOURS,
) -> np.ndarray:
    """Segment boundaries (s after the plan epoch): daily, every few hours in the last days before each arrival date.

    ``arrivals_s`` (increasing): the plan's arrival date and the later candidates; each is a boundary.
    """
    pieces, start = [], 0.0
    for arrival in np.atleast_1d(np.asarray(arrivals_s, dtype=float)):
        end_game = max(start, arrival - endgame_days * DAY_S)
        cruise = np.arange(start, end_game, segment_days * DAY_S)
        late = arrival - endgame_segment_hours * 3600.0 * np.arange(
            int(endgame_days * 24 / endgame_segment_hours), 0, -1
        )
        late = late[late > (cruise[-1] if cruise.size else start) + 3600.0]
        pieces += [cruise, late]
        start = arrival
    return np.concatenate(pieces + [[start]])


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
class Arrival:
    """A candidate arrival date: its boundary and the sensitivities of the arrival state there (canonical)."""

    index: int  # the boundary of the arrival
    delay_days: float  # after the plan's arrival date
    to_arrival_from_state: np.ndarray  # (index + 1, 6, 6) P_j
    to_arrival_from_command: np.ndarray  # (index, 6, 3) B_j
    to_arrival_from_frame: np.ndarray  # (index, 6, 3) E_j = B_j frame_j
    gram: np.ndarray  # (index + 1, 6, 6) M_j = sum_{j <= i < index} E_i E_i^T / h_i over the allowed components
    reference_miss: np.ndarray  # (6,) X_index - target there
    target_si: np.ndarray  # (6,) the target at the arrival date (m, m/s)


@dataclass
class Guidance:
    """The reference, its candidate arrival dates and their sensitivities (canonical units inside), built once per plan."""

    grid_s: np.ndarray  # (N + 1,) boundaries
    reference_commands: np.ndarray  # (3, N) w per segment (zero past the plan's arrival)
    reference_states: np.ndarray  # (6, N + 1) canonical
    arrivals: list  # [Arrival], the plan's date first
    cap: float  # |w| <= cap m(psi) (the far cap)
    commands: CommandMap  # the commands the law can give, and how it flies them
    thrust: SailThrust  # the guidance's own model: the cone model within the law's largest thrust angle
    frames: np.ndarray  # (N, 3, 3) columns: along w, along the thrust angle, around the Sun line
    lower: np.ndarray  # (3, N) bounds of the correction in that frame (with the far cap)
    upper: np.ndarray
    allowed: np.ndarray  # (3, N) the components each segment may use (1 or 0)
    segment_size: np.ndarray  # (N,) m(psi) of each segment's direction: |w| <= cap m
    accept_km: float
    accept_m_s: float = ACCEPT_M_S
    substeps: int = SUBSTEPS

    @property
    def n_segments(self) -> int:
        return self.grid_s.size - 1

    @property
    def durations_tu(self) -> np.ndarray:
        return np.diff(self.grid_s) / CANONICAL.time_s

    @property
    def reference_miss(self) -> np.ndarray:
        """The reference's miss at the plan's arrival date (6,)."""
        return self.arrivals[0].reference_miss

    def arrival_s(self, c: int) -> float:
        return float(self.grid_s[self.arrivals[c].index])

    def miss_size(self, miss: np.ndarray) -> np.ndarray:
        """A miss (6, n, canonical) as one number per spacecraft: each part over its acceptance."""
        position = np.sqrt(np.einsum("an,an->n", miss[:3], miss[:3]))
        velocity = np.sqrt(np.einsum("an,an->n", miss[3:], miss[3:]))
        return position * (CANONICAL.length_m / 1e3 / self.accept_km) + velocity * (
            CANONICAL.speed_m_s / self.accept_m_s
        )

    def acceptable(self, miss: np.ndarray) -> np.ndarray:
        """Whether a predicted miss (6, n, canonical) is within the acceptance of a re-solve."""
        km = np.linalg.norm(miss[:3], axis=0) * CANONICAL.length_m / 1e3
        m_s = np.linalg.norm(miss[3:], axis=0) * CANONICAL.speed_m_s
        return (km <= self.accept_km) & (m_s <= self.accept_m_s)

    def predicted_miss(self, j: int, dx: np.ndarray, d: np.ndarray, c: int = 0) -> np.ndarray:
        """Predicted miss (6, n) at arrival date c from boundary j: state deviation dx (6, n), corrections d (3, N, n)."""
        arr = self.arrivals[c]
        return (
            arr.reference_miss[:, None]
            + arr.to_arrival_from_state[j] @ dx
            + np.einsum("kab,bkn->an", arr.to_arrival_from_command[j:], d[:, j : arr.index])
        )

    def project(self, w: np.ndarray, cap=None) -> np.ndarray:
        """Nearest command within the law's limits (3, ..., n): within its largest thrust angle about +R, at most
        cap m(psi) long (cap default :attr:`cap`; or per segment and spacecraft, of the shape of w[0])."""
        return self.commands.project(w, self.cap if cap is None else cap)

    def resolve(
        self,
        j: int,
        dx: np.ndarray,
        d: np.ndarray,
        warm: np.ndarray | None = None,
        caps: np.ndarray | None = None,
        c: int = 0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Re-solve from boundary j to arrival date c: new corrections (3, N, n), their predicted miss (6, n), multipliers (6, n).

        Each segment's correction e is written in the frame of its reference command (along w, along
        the thrust angle, around the Sun line: :attr:`frames`), where the law's limits are bounds to
        first order (:attr:`lower`, :attr:`upper`: |w| in [0, cap m], the thrust angle in [0, its
        maximum]; a coast thrusts along its frame's first axis only). The problem, least sum
        h_i |e_i|^2 with the predicted miss zero and e within its bounds, is solved through its dual:
        for multipliers lam of the six arrival conditions the best e_i is clip(E_i^T lam / h_i)
        (E_i = B_i frame_i), and lam solves the six piecewise-linear equations miss(lam) = 0 by a
        semi-smooth Newton method (Jacobian: the sum of E_i D_i E_i^T / h_i, D_i the components not
        at a bound) with step halving, from the unbounded solution or from the multipliers of the
        last re-solve (``warm``), whichever misses less. The commands are then projected on the exact
        limits; past the arrival date they are zero (the spacecraft coasts with the target). Where
        the limits make the miss unreachable, the smallest miss found is returned.
        ``caps`` (N - j, n): the largest |w| / m of each remaining segment for each spacecraft (default
        :attr:`cap`): the thrust the wind is likely to give there.
        """
        arr = self.arrivals[c]
        a = arr.index
        if a <= j:
            raise ValueError(f"guidance: boundary {j} is not before the arrival boundary {a}")
        k = a - j
        weight = np.repeat(1.0 / self.durations_tu[j:a], 3)[:, None]  # (3k, 1): 1 / h_i per component
        E = arr.to_arrival_from_frame[j:].transpose(1, 0, 2).reshape(6, 3 * k)  # columns: segment-major
        lo = self.lower[:, j:a].T.reshape(-1, 1)
        hi = self.upper[:, j:a].T.reshape(-1, 1)
        base = arr.reference_miss[:, None] + arr.to_arrival_from_state[j] @ dx
        n = dx.shape[1]
        caps_k = None if caps is None else caps[:k]
        if caps_k is not None:  # the bound on the length of each command, per spacecraft
            hi = np.repeat(hi, n, axis=1)
            hi[0::3] = (
                caps_k * self.segment_size[j:a, None] - np.linalg.norm(self.reference_commands[:, j:a], axis=0)[:, None]
            )

        def solve_for(lam, cols):
            free = (E.T @ lam) * weight
            top = hi if hi.shape[1] == 1 else hi[:, cols]
            e = np.clip(free, lo, top)
            return e, (free > lo) & (free < top), base[:, cols] + E @ e

        outer = (E[:, None, :] * E[None, :, :]).reshape(36, 3 * k).T * weight  # (3k, 36): E_c E_c^T / h_c
        lam = -_pseudo_inverse(arr.gram[j]) @ base
        everyone = np.arange(n)
        e, free, miss = solve_for(lam, everyone)
        size = self.miss_size(miss)
        if warm is not None:
            e_w, free_w, miss_w = solve_for(warm, everyone)
            size_w = self.miss_size(miss_w)
            use = size_w < size
            lam, e = np.where(use, warm, lam), np.where(use, e_w, e)
            free, miss, size = np.where(use, free_w, free), np.where(use, miss_w, miss), np.where(use, size_w, size)
        stuck = np.zeros(n, dtype=bool)  # no step along the Newton direction shrank the miss: the same again would not
        for _ in range(NEWTON_ITERATIONS):
            todo = np.flatnonzero((size > NEWTON_TOLERANCE) & ~stuck)  # only the spacecraft not yet converged
            if todo.size == 0:
                break
            # the Newton matrix: the sum of E_c E_c^T / h_c over the free components c
            J = np.einsum("cn,cq->nq", free[:, todo], outer).reshape(todo.size, 6, 6)
            step = -np.einsum("nab,bn->an", _pseudo_inverse(J), miss[:, todo])
            # the full step first; where it does not shrink the miss, its halvings in a few batches (each
            # one evaluation), of which the longest step that does is taken
            trying = np.arange(todo.size)  # of todo: the spacecraft whose step has not yet shrunk the miss
            for alphas in LINE_SEARCH_STAGES:
                cols = np.tile(todo[trying], alphas.size)  # step-length-major
                lam_t = lam[:, cols] + np.repeat(alphas, trying.size) * np.tile(step[:, trying], alphas.size)
                e_t, free_t, miss_t = solve_for(lam_t, cols)
                size_t = self.miss_size(miss_t)
                shrinks = (size_t < size[cols]).reshape(alphas.size, trying.size)
                first = np.argmax(shrinks, axis=0)
                found = shrinks[first, np.arange(trying.size)]
                pick = first[found] * trying.size + np.flatnonzero(found)
                sel = todo[trying[found]]
                lam[:, sel] = lam_t[:, pick]
                e[:, sel], free[:, sel], miss[:, sel], size[sel] = (
                    e_t[:, pick],
                    free_t[:, pick],
                    miss_t[:, pick],
                    size_t[pick],
                )
                trying = trying[~found]
                if trying.size == 0:
                    break
            stuck[todo[trying]] = True
        e = e.reshape(k, 3, n).transpose(1, 0, 2)
        W = self.reference_commands[:, j:a, None]
        w = self.project(W + np.einsum("kab,bkn->akn", self.frames[j:a], e), caps_k if caps_k is not None else None)
        new = d.copy()
        new[:, j:a] = w - W
        new[:, a:] = -self.reference_commands[:, a:, None]  # after the arrival: coasting with the target
        return new, base + np.einsum("kab,bkn->an", arr.to_arrival_from_command[j:], w - W), lam


def _pseudo_inverse(J: np.ndarray) -> np.ndarray:
    """Moore-Penrose inverse of symmetric matrices (..., 6, 6): eigenvalues below PSEUDO_INVERSE_RCOND of the largest dropped."""
    values, vectors = np.linalg.eigh(J)
    largest = np.max(np.abs(values), axis=-1, keepdims=True)
    keep = np.abs(values) > PSEUDO_INVERSE_RCOND * largest
    inverse = np.divide(1.0, values, out=np.zeros_like(values), where=keep)
    return (vectors * inverse[..., None, :]) @ np.swapaxes(vectors, -1, -2)


def plan_pitch_rad(plan: NavigationPlan) -> float | None:
    """The largest pitch (angle of the sail normal from the Sun line) a sail-normal plan flies (None for the cone model)."""
    if plan_thrust(plan).is_thrust_vector:
        return None
    largest = 0.0
    for seg in plan.segments:
        if seg.kind != "thrust":
            continue
        n = np.asarray(seg.controls, dtype=float)[: 2 if plan.planar else 3]
        size = np.linalg.norm(n, axis=0)
        ok = size > 1e-9
        if ok.any():
            largest = max(largest, float(np.max(np.arccos(np.clip(n[0, ok] / size[ok], -1.0, 1.0)))))
    return largest


def plan_commands(plan: NavigationPlan, t_s: np.ndarray) -> np.ndarray:
    """The plan's thrust as thrust-vector commands (3, n): its acceleration (RTN) over a_c (r0/r)^k, zero in coasts."""
    thrust = plan_thrust(plan)
    u, on = controls_at(plan, t_s)
    times, states = plan.nominal()
    r = np.interp(t_s, times, np.linalg.norm(states[:3], axis=0))
    us, rs = ca.SX.sym("u", u.shape[0]), ca.SX.sym("r")
    f = ca.Function("plan_thrust", [us, rs], [thrust.acceleration_rtn(thrust.admissible(us), rs)])
    acc = np.asarray(f.map(t_s.size)(u, r[None, :]))
    acc = np.vstack([acc, np.zeros((3 - acc.shape[0], acc.shape[1]))])
    return command_of(thrust.law, acc, r) * on[None, :]


def _reference_commands(plan: NavigationPlan, grid: np.ndarray) -> np.ndarray:
    """The plan's command averaged over each segment (a coast inside counts as zero; none after the plan's arrival)."""
    n = grid.size - 1
    commands = np.zeros((3, n))
    inside = np.flatnonzero(grid[:-1] < plan.t_end_s - 1e-6)
    ts = np.linspace(grid[inside], np.minimum(grid[inside + 1], plan.t_end_s), AVERAGING_SAMPLES).T  # (m, samples)
    w = plan_commands(plan, ts.ravel()).reshape(3, *ts.shape)
    commands[:, inside] = np.trapezoid(w, ts[None], axis=2) / (grid[inside + 1] - grid[inside])
    return commands


def build_guidance(
    plan: NavigationPlan,
    cap: float,
    grid_s: np.ndarray | None = None,
    substeps: int = SUBSTEPS,
    delay_days: float = 0.0,
    accept_km: float | None = None,
    delay_step_days: float = DELAY_STEP_DAYS,
) -> Guidance:
    """Reference commands, trajectory and sensitivities of ``plan`` for commands |w| <= ``cap`` m(psi).

    ``delay_days`` > 0 extends the reference past the plan's arrival by that many days, the spacecraft
    coasting with the target, with a candidate arrival date every ``delay_step_days`` (and at the end).
    ``accept_km``: the predicted miss a re-solve must reach (default :data:`ACCEPT_RADII` of the target's
    radius, :func:`esail_opt.nav.arrival.arrival_body`).
    """
    law = law_from_plan(plan)
    if not info_of(law).guidance:
        able = ", ".join(name for name, info in LAWS.items() if info.guidance)
        raise PlanError(
            f"closed-loop guidance cannot re-solve the controls of law {plan.sail['law']!r}; it flies plans of: {able}"
        )
    if not (math.isfinite(cap) and cap > 0):
        raise PlanError(f"guidance command cap = {cap!r}; allowed: a positive number (the thrust ratio at V0)")
    if accept_km is None:
        from esail_opt.nav.arrival import arrival_body

        accept_km = ACCEPT_RADII * arrival_body(plan).radius_m / 1e3
    cmap = command_map(law, plan_pitch_rad(plan))
    model = ConeModel(
        law.characteristic_acceleration_m_s2,
        law.radial_exponent,
        cmap.max_angle_rad,
        getattr(law, "reference_distance_m", ConeModel.reference_distance_m),
    )
    thrust = SailThrust(model, 3)
    delays = np.arange(0.0, delay_days + 1e-9, delay_step_days) if delay_days > 0 else np.zeros(1)
    if delays[-1] < delay_days - 1e-9:
        delays = np.append(delays, delay_days)
    if grid_s is None:
        grid = guidance_grid(plan.t_end_s + delays * DAY_S)
    else:
        grid = np.asarray(grid_s, dtype=float)
        delays = np.zeros(1)
    indices = [int(np.argmin(np.abs(grid - (plan.t_end_s + dd * DAY_S)))) for dd in delays]
    n = grid.size - 1
    commands = _reference_commands(plan, grid)
    h = np.diff(grid) / CANONICAL.time_s
    step = _step(thrust, substeps)
    x = np.concatenate(
        [
            np.asarray(plan.departure_state[:3]) / CANONICAL.length_m,
            np.asarray(plan.departure_state[3:]) / CANONICAL.speed_m_s,
        ]
    )
    states = np.empty((6, n + 1))
    states[:, 0] = x
    A = np.empty((n, 6, 6))
    G = np.empty((n, 6, 3))
    for i in range(n):
        y, a, g = step(states[:, i], commands[:, i], h[i])
        states[:, i + 1] = np.asarray(y).ravel()
        A[i], G[i] = np.asarray(a), np.asarray(g)
    frames, lower, upper, allowed, size = command_frames(commands, float(cap), cmap)
    arrivals = []
    for delay, a_idx in zip(delays, indices):
        P = np.empty((a_idx + 1, 6, 6))
        B = np.empty((a_idx, 6, 3))
        P[a_idx] = np.eye(6)
        for i in range(a_idx - 1, -1, -1):
            B[i] = P[i + 1] @ G[i]
            P[i] = P[i + 1] @ A[i]
        target = target_track(plan, np.array([grid[a_idx]]))[:, 0]
        target_c = np.concatenate([target[:3] / CANONICAL.length_m, target[3:] / CANONICAL.speed_m_s])
        E_all = np.einsum("kab,kbc->kac", B, frames[:a_idx])
        E = E_all * allowed[:, :a_idx].T[:, None, :]
        per_segment = np.einsum("kab,kcb->kac", E, E) / h[:a_idx, None, None]
        gram = np.concatenate([np.cumsum(per_segment[::-1], axis=0)[::-1], np.zeros((1, 6, 6))], axis=0)
        arrivals.append(Arrival(a_idx, float(delay), P, B, E_all, gram, states[:, a_idx] - target_c, target))
    return Guidance(
        grid,
        commands,
        states,
        arrivals,
        float(cap),
        cmap,
        thrust,
        frames,
        lower,
        upper,
        allowed,
        size,
        float(accept_km),
    )


def command_frames(commands: np.ndarray, cap: float, cmap: CommandMap) -> tuple[np.ndarray, ...]:
    """Per segment the frame of its command (along w, the thrust angle a, the azimuth b), the bounds there, and m(a).

    A command w = rho (cos a, sin a cos b, sin a sin b): a correction e in this frame changes rho
    by e_1, the thrust angle by e_2 / rho, the azimuth freely (e_3); rho in [0, cap m(a)] and a in
    [0, the law's largest thrust angle] give the bounds (to first order). A segment of a coast
    (rho = 0) is a reserve: it may thrust, along the direction of the nearest thrusting segment, up
    to the cap (e_1 only).
    """
    n = commands.shape[1]
    rho = np.linalg.norm(commands, axis=0)
    thrusting = rho > 1e-9
    if thrusting.any():  # a coast segment borrows the direction of the nearest thrusting one
        on = np.flatnonzero(thrusting)
        nearest = on[np.argmin(np.abs(np.arange(n)[:, None] - on[None, :]), axis=1)]
        direction = commands[:, nearest]
    else:
        direction = np.vstack([np.ones(n), np.zeros((2, n))])
    cone_rad = cmap.max_angle_rad
    a = np.arctan2(np.hypot(direction[1], direction[2]), direction[0])
    b = np.arctan2(direction[2], direction[1])
    along = np.stack([np.cos(a), np.sin(a) * np.cos(b), np.sin(a) * np.sin(b)])
    tilt = np.stack([-np.sin(a), np.cos(a) * np.cos(b), np.cos(a) * np.sin(b)])
    around = np.stack([np.zeros(n), -np.sin(b), np.cos(b)])
    frames = np.stack([along, tilt, around], axis=1).transpose(2, 0, 1)  # (N, 3 components, 3 columns)
    a = np.minimum(a, cone_rad)
    size = cmap.size_at(a)
    lower = np.stack([-rho, -rho * a, np.where(thrusting, -np.inf, 0.0)])
    upper = np.stack([cap * size - rho, rho * (cone_rad - a), np.where(thrusting, np.inf, 0.0)])
    allowed = np.vstack([np.ones(n), np.repeat(thrusting[None].astype(float), 2, axis=0)])  # a coast: e_1 only
    return frames, lower, upper, allowed, size


__all__ = ["Arrival", "Guidance", "build_guidance", "command_frames", "guidance_grid", "plan_commands"]
