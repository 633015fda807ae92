"""Monte Carlo ensembles: one plan flown from many start dates of a wind record, with arrival statistics.

Start hours are drawn at random (seeded) from the record; the spacecraft are flown in chunks, each
chunk vectorized (:func:`esail_opt.nav.flight.fly_ensemble`). Chunks run on the local cores (a
process pool) by default, or unchanged on a Dask distributed cluster (``scheduler`` = an address,
or "dask-local" to start a local cluster; an address that does not answer within
:data:`esail_opt.nav.parallel.SCHEDULER_TIMEOUT_S` is an :class:`EsailError`). With a checkpoint directory every finished
chunk is saved at once, and a rerun with the same inputs skips the chunks already there; the folder
is keyed by the ensemble's inputs (:mod:`esail_opt.nav.checkpoint`), so a folder written for another
plan, wind, runs, voltage, margin ... is refused rather than reused, and a corrupt chunk is flown again.

``mode`` is "passive", "active" (:mod:`esail_opt.nav.flight`) or "replan" (:mod:`esail_opt.nav.replan`,
one spacecraft at a time, since each re-plan is an optimization).

Arrivals are judged by :mod:`esail_opt.nav.arrival` (closest approach, T&J 2009 Table 2 classes).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from esail_opt.errors import EsailError, PhysicalRangeError
from esail_opt.io_atomic import write_text_atomic
from esail_opt.nav.arrival import MARS_RADIUS_M, TargetBody, classify, closest_approach, target_track
from esail_opt.nav.checkpoint import Checkpoint, ensemble_inputs
from esail_opt.nav.flight import fly_ensemble, reference_flight
from esail_opt.nav.parallel import run_chunks
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.wind.omni import WindRecord

REPLAN_SPARE_HOURS = 120 * 24



def _run_chunk(plan, sail, mode, density, speed, reference, start_hours, body, replan_threshold_km=1e5) -> dict:
    if mode == "replan":  # one by one: every re-plan is an optimization
        from esail_opt.nav.replan import fly_with_replanning

        rows: dict[str, list] = {"start_hours": [int(h) for h in start_hours], "replans": []}
        for j in range(density.shape[1]):
            r = fly_with_replanning(plan, sail, density[:, j], speed[:, j], threshold_km=replan_threshold_km)
            ca_ = closest_approach(r.flight, target_track(plan, r.flight.times_s), body)
            for key, v in ca_.items():
                rows.setdefault(key, []).append(float(v[0]))
            rows["replans"].append(len([x for x in r.replans if x[2] is not None]))
        return rows
    flight = fly_ensemble(plan, sail, density, speed, mode, reference, start_hours)
    ca_ = closest_approach(flight, target_track(plan, flight.times_s), body)
    return {"start_hours": [int(h) for h in start_hours], **{k: [float(x) for x in v] for k, v in ca_.items()}}


@dataclass
class EnsembleResult:
    mode: str
    runs: int
    seed: int
    wind: str
    max_voltage_kv: float
    margin: float
    members: dict  # arrays per spacecraft (lists)

    @property
    def classes(self) -> dict:
        return classify(np.array(self.members["escape_ratio"]), np.array(self.members["relative_speed_m_s"]))

    def summary(self) -> dict:
        d = np.array(self.members["distance_km"])
        v = np.array(self.members["relative_speed_m_s"])
        return {
            "mode": self.mode, "runs": self.runs, "seed": self.seed, "wind": self.wind,
            "max_voltage_kv": self.max_voltage_kv, "margin": self.margin,
            "classes": self.classes,
            "median_distance_km": float(np.median(d)), "median_distance_mars_radii": float(np.median(d) / (MARS_RADIUS_M / 1e3)),
            "median_relative_speed_m_s": float(np.median(v)),
            "fraction_within_70_mars_radii": float(np.mean(d < 70 * MARS_RADIUS_M / 1e3)),
        }

    def save(self, directory: str | Path) -> tuple[Path, Path]:
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        j = write_text_atomic(d / "ensemble.json", json.dumps({"summary": self.summary(), "members": self.members}, indent=1))
        keys = list(self.members)
        rows = [",".join(keys)] + [",".join(repr(self.members[k][i]) for k in keys) for i in range(self.runs)]
        c = write_text_atomic(d / "ensemble.csv", "\n".join(rows) + "\n")
        return j, c


def run_ensemble(plan: NavigationPlan, record: WindRecord, runs: int = 100, mode: str = "active", seed: int = 0,
                 max_voltage_v: float = 40e3, margin: float = 0.4, chunks: int | None = None,
                 scheduler: str | None = None, workers: int | None = None, checkpoint: str | Path | None = None,
                 body: TargetBody = TargetBody(), progress: bool = False,
                 replan_threshold_km: float = 1e5) -> EnsembleResult:
    """Fly ``runs`` spacecraft from random start hours of ``record`` (gaps must be stacked or bridged).

    Parameters
    ----------
    checkpoint
        A folder for the finished chunks, keyed by the ensemble's inputs (:mod:`esail_opt.nav.checkpoint`):
        a rerun with the same inputs resumes; a folder of another ensemble is refused.
    scheduler
        A Dask scheduler address (reached within :data:`esail_opt.nav.parallel.SCHEDULER_TIMEOUT_S`), or "dask-local".

    Raises
    ------
    EsailError
        A gappy or too short record, bad ``runs`` or ``chunks`` (:class:`PhysicalRangeError`), a checkpoint
        folder of another ensemble (:class:`DataError`), an unreachable scheduler.
    """
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise PhysicalRangeError(f"runs = {runs!r}; allowed: a whole number >= 1")
    if not np.all(np.isfinite(record.density_m3)) or not np.all(np.isfinite(record.speed_m_s)):
        raise EsailError(f"wind record {record.source}: has gaps; stack or bridge them first (read_omni(..., gaps='stack'))")
    sail = SailInWind.for_acceleration(plan.sail["characteristic_acceleration_m_s2"], max_voltage_v, margin)
    # every mode draws its start hours alike (so modes compare spacecraft by spacecraft), leaving room
    # for a re-planned arrival up to REPLAN_SPARE_HOURS later than the plan's
    n_hours = int(math.ceil(plan.t_end_s / 3600.0 - 1e-9)) + REPLAN_SPARE_HOURS
    if len(record) <= n_hours:
        raise EsailError(f"wind record {record.source}: {len(record)} hours, but the plan needs {n_hours}")
    rng = np.random.default_rng(seed)
    starts = rng.integers(0, len(record) - n_hours, runs)
    reference = reference_flight(plan, sail).states[:, 6, 0]
    workers = workers or os.cpu_count() or 1
    chunks = chunks or max(1, min(runs, workers))
    if isinstance(chunks, bool) or not isinstance(chunks, (int, np.integer)) or not 1 <= chunks <= runs:
        raise PhysicalRangeError(f"chunks = {chunks!r}; allowed: a whole number from 1 to runs ({runs})")
    parts = np.array_split(np.arange(runs), chunks)
    ckpt = None
    if checkpoint:
        ckpt = Checkpoint(checkpoint, ensemble_inputs(plan, record, mode=mode, runs=runs, seed=seed,
                                                      max_voltage_v=max_voltage_v, margin=margin, chunks=chunks,
                                                      replan_threshold_km=replan_threshold_km, body=body))
    results: dict[int, dict] = {}
    todo = []
    for i, idx in enumerate(parts):
        saved = ckpt.load(i, starts[idx]) if ckpt else None
        if saved is not None:
            results[i] = saved
        else:
            todo.append((i, idx))

    def args_of(idx):
        s = starts[idx]
        dens = np.stack([record.density_m3[h:h + n_hours] for h in s], axis=1)
        spd = np.stack([record.speed_m_s[h:h + n_hours] for h in s], axis=1)
        return (plan, sail, mode, dens, spd, reference, s, body, replan_threshold_km)

    def done(i, res):
        results[i] = res
        if ckpt:
            ckpt.save(i, res)

    def scatter(client, a):  # the wind arrays travel as data, not in the task graph
        a = list(a)
        a[3], a[4] = client.scatter(a[3]), client.scatter(a[4])
        return a

    run_chunks(_run_chunk, [(i, args_of(idx)) for i, idx in todo], done,
               workers=workers, scheduler=scheduler, progress=progress, desc="ensemble chunks", prepare=scatter)
    members: dict[str, list] = {}
    for i in range(chunks):
        for k, v in results[i].items():
            members.setdefault(k, []).extend(v)
    return EnsembleResult(mode, runs, seed, record.source, max_voltage_v / 1e3, margin, members)


__all__ = ["run_ensemble", "EnsembleResult"]
