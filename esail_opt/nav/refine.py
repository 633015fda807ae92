"""Mesh refinement by replay: re-solve on finer meshes until the replayed arrival miss is small enough.

Each round replays the plan with the validating propagator; while the position miss exceeds the
tolerance the number of segments grows by half and the problem is re-solved from the previous
solution (warm start). The history of every round is kept, so the caller can say what was reached
even when the tolerance was not.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from esail_opt.nav.plan import NavigationPlan, plan_from_solution
from esail_opt.nav.propagate import ReplayResult, replay


@dataclass
class RefinementOutcome:
    solution: object
    plan: NavigationPlan
    replay: ReplayResult
    reached: bool
    tolerance_km: float
    history: list = field(default_factory=list)  # (segments, miss_km, miss_m_s, solve_seconds)

    def message(self) -> str:
        segs, miss = self.history[-1][0], self.history[-1][1]
        if self.reached:
            return f"replayed miss {miss:.3f} km <= {self.tolerance_km:g} km with {segs} segments ({len(self.history)} round(s))"
        return (f"could not reach a replayed miss of {self.tolerance_km:g} km: best {miss:.3f} km with {segs} segments "
                f"after {len(self.history)} rounds")


def solve_to_replay_tolerance(problem, tolerance_km: float, max_rounds: int = 6, max_segments: int = 400) -> RefinementOutcome:
    """Solve, replay, refine until the replayed position miss is below ``tolerance_km``."""
    from esail_opt.ocp.solve import solve

    solution = solve(problem)
    history = []
    while True:
        plan = plan_from_solution(solution)
        result = replay(plan)
        segments = problem.solver.segments
        history.append((segments, result.miss_position_km, result.miss_velocity_m_s, solution.wall_seconds))
        if result.miss_position_km <= tolerance_km or len(history) >= max_rounds or segments >= max_segments:
            return RefinementOutcome(solution, plan, result, result.miss_position_km <= tolerance_km, tolerance_km, history)
        problem = problem.with_overrides([f"solver.segments={min(max_segments, int(segments * 1.5) + 1)}"])
        solution = solve(problem, warm_start=solution)
