"""The table of a sweep: a row per grid point, the plan and the solution of every verified point.

Rows hold the swept keys and :data:`ROW_KEYS`; ``notes`` say what a pass after the chains changed
(the polish of a 2-D grid, a monotonicity repair, a causal launch window) and what failed there.
The chains, the passes and the checkpoint all read and write rows through :class:`Table`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

ROW_KEYS = (
    "index",
    "status",
    "verified",
    "tf_days",
    "departure_date",
    "arrival_date",
    "coast_arcs",
    "coast_arcs_days",
    "coast_days",
    "replay_miss_position_km",
    "replay_miss_velocity_m_s",
    "iterations",
    "seconds",
    "start",
    "error",
    "notes",
)


def row_of(outcome) -> dict:
    """The keys of a row that a verified solve (:class:`~esail_opt.nav.verify.VerifiedSolve`) fills in."""
    s = outcome.solution
    arcs = s.coast_arcs_days
    dates = {}
    if s.problem.is_dated:
        from esail_opt.astro.ephemeris import iso_from_jd

        dep = s.epoch_jd + s.departure_offset_days + 0.5 / 86400.0  # to the nearest second, not 23:59:59.99
        dates = {"departure_date": iso_from_jd(dep)[:10], "arrival_date": iso_from_jd(dep + s.tf_days)[:10]}
    r = outcome.replay
    return {
        "status": "verified" if outcome.verified else "unverified",
        "verified": outcome.verified,
        "tf_days": s.tf_days,
        **dates,
        "coast_arcs": len(arcs),
        "coast_arcs_days": arcs,
        "coast_days": sum(b - a for a, b in arcs),
        "replay_miss_position_km": r.miss_position_km if math.isfinite(r.miss_position_km) else None,
        "replay_miss_velocity_m_s": r.miss_velocity_m_s if math.isfinite(r.miss_velocity_m_s) else None,
        "iterations": s.iterations,
        "error": None if outcome.verified else outcome.message(),
    }


@dataclass
class Table:
    """Rows in grid order, with the plans (JSON) and solutions of the verified points, by grid index."""

    rows: list[dict]
    plans: dict = field(default_factory=dict)  # str(index) -> plan dict
    solutions: dict = field(default_factory=dict)  # index -> Solution

    def note(self, index: int, text: str) -> None:
        self.rows[index]["notes"] = (self.rows[index]["notes"] or []) + [text]

    def adopt(self, index: int, outcome, start: str, note: str, better: bool | None = None) -> bool:
        """Take a verified outcome for a point where it beats the row (or the row failed); says so in the notes.

        ``better``: the caller's own judgement (a causal launch window compares arrival dates, not t_f).
        """
        from esail_opt.nav.io import plan_to_dict

        row = self.rows[index]
        if better is None:
            better = not row["verified"] or outcome.solution.tf_days < row["tf_days"] - 1e-6
        if not outcome.verified or not better:
            return False
        before = row["tf_days"]
        row.update(row_of(outcome), start=start)
        self.note(
            index, f"{note}: t_f {'-' if before is None else f'{before:.6f}'} -> {outcome.solution.tf_days:.6f} d"
        )
        self.plans[str(index)] = plan_to_dict(outcome.plan)
        self.solutions[index] = outcome.solution
        return True

    def copy_point(self, index: int, source: int, start: str, note: str) -> None:
        """Give point ``index`` the verified flight of point ``source``: the same plan, departure and arrival.

        A launch-window point may always wait at its departure for a later point's date and fly that
        point's plan (its window reaches that date), so this flight is one of its own; the row's
        ``notes`` say so.
        """
        row, other = self.rows[index], self.rows[source]
        before = row["tf_days"]
        kept = {k: row[k] for k in ("index", "seconds", "notes")}
        row.update({k: v for k, v in other.items() if k in ROW_KEYS}, **kept, start=start)
        self.note(index, f"{note}: t_f {'-' if before is None else f'{before:.6f}'} -> {other['tf_days']:.6f} d")
        self.plans[str(index)] = self.plans[str(source)]
        self.solutions[index] = self.solutions[source]
