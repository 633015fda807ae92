"""Monte Carlo ensembles: one plan flown from many start dates of a wind record, with arrival statistics.

Start hours are drawn at random (seeded) from the record; the spacecraft are flown in chunks, each
chunk vectorized (:func:`esail_opt.nav.flight.fly_ensemble`). Locally, a compiled flight runs in
this process, its spacecraft shared out among threads on the cores (chunks of at most
:data:`THREADED_CHUNK`); the closed loop and the interpreted flight run their chunks in a process
pool. Chunks run unchanged on a Dask distributed cluster (``scheduler`` = an address,
or "dask-local" to start a local cluster; an address that does not answer within
:data:`esail_opt.nav.parallel.SCHEDULER_TIMEOUT_S` is an :class:`EsailError`). With a checkpoint directory every finished
chunk is saved at once, and a rerun with the same inputs skips the chunks already there; the folder
is keyed by the ensemble's inputs (:mod:`esail_opt.nav.checkpoint`), so a folder written for another
plan, wind, runs, voltage, margin ... is refused rather than reused, and a corrupt chunk is flown again.

``mode`` is "passive", "active", one of the named readings of Eq. (8) and their extended flights
(:data:`esail_opt.nav.flight.MODES`: "active-speed-gain", "active-orbital-speed", "...-extended") or
"replan" (:mod:`esail_opt.nav.closed_loop`: onboard navigation and the rest of the transfer re-solved from
the estimated state, to a rendezvous on the plan's arrival date).
"active" is :data:`ACTIVE_DEFAULT` (see there for why).

Arrivals are judged by :mod:`esail_opt.nav.arrival` (closest approach, T&J 2009 Table 2 classes).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from esail_opt.errors import EsailError, PhysicalRangeError
from esail_opt.io_atomic import write_text_atomic
from esail_opt.nav.arrival import MARS, MARS_RADIUS_M, TargetBody, classify, closest_approach, target_track
from esail_opt.nav.checkpoint import VOLTAGE_KEYS, Checkpoint, ensemble_inputs
from esail_opt.nav.flight import MODES, fly_ensemble, mode_spec, reference_flight, reference_speed
from esail_opt.nav.flight_kernel import compiler
from esail_opt.nav.parallel import run_chunks
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sail_in_wind import SailInWind
from esail_opt.wind.omni import WindRecord

REPLAN_SPARE_HOURS = 120 * 24
THREADED_CHUNK = 500  # spacecraft per chunk of a local compiled ensemble (its state history: ~400 MB)
ACTIVE_DEFAULT = "active-speed-gain-extended"
"""What ``mode="active"`` flies: Eq. (8) read as the accelerometer-integrated propulsive speed gain
against the plan's (reading a), the flight going on past the plan's arrival date, coasting, for 60
days while the closest approach is sought (c).

Why (``benchmarks/table2_readings.py``: 100 launches, seed 1, embedded OMNI2 1999-2018, margin 0.4):
this is the reading closest to the paper's Table 2 at both voltages (sum over A-E of |ours - paper|:
36 at 40 kV and 114 at 10 kV, against 42 and 118 when the flight stops at the arrival date); its F row
(18) is also the nearest to the paper's 16. Stopping or going on changes only a few spacecraft: going
on searches a superset of times, so each closest approach can only improve. The text's "the arrival
date according to the optimal orbit design" concerns the plan, which is unchanged (the voltage rule
acts on the plan's thrust arcs only); it says nothing of when the search for the closest approach ends.

The literal reading (b), the magnitude of the heliocentric velocity against the optimal orbit's,
sends every spacecraft past Mars at thousands of m/s (class A, about 2e4 Mars radii away): on an
outward spiral the orbital speed falls as the orbit rises, so a spacecraft behind the plan (lower)
is faster than the optimal orbit and the rule throttles it down, which keeps it lower still (and a
spacecraft ahead is throttled up): the feedback has the wrong sign. It holds the voltage at 0 half
the thrust time (mean V / V0 0.28 against 0.60) and the spacecraft never rise to Mars's orbit. The speed gain (a) is what an
accelerometer integrates (gravity acts on the proof mass too) and grows monotonically with the thrust
delivered, so the rule is stabilizing. Neither reading reaches the paper's accuracy: at 40 kV 34 % of
ours end within 10 Mars radii at under 20 m/s (paper: 85 %), 98 % within 70 at under 80 m/s (100 %);
at 10 kV the voltage sits at V0 73 % of the thrust time (no authority left) and 64 spacecraft miss
(class A; paper: 7).
"""


def _run_chunk(plan, sail, mode, density, speed, reference, start_hours, body, replan_threshold_km=1e4,
               seeds=None, threads=None) -> dict:
    if mode == "replan":  # closed loop: every spacecraft its own navigation noise and commands
        from esail_opt.nav.closed_loop import GuidanceSettings, fly_closed_loop

        r = fly_closed_loop(plan, sail, density, speed, seeds, GuidanceSettings(threshold_km=replan_threshold_km),
                            start_hours=start_hours)
        ca_ = closest_approach(r.flight, target_track(plan, r.flight.times_s), body)
        ca_.update(r.use)
        rows = {"start_hours": [int(h) for h in start_hours], **{k: [float(x) for x in v] for k, v in ca_.items()}}
        rows["replans"] = [int(x) for x in r.replans]
        rows["replan_failures"] = [int(x) for x in r.replan_failures]
        return rows
    flight = fly_ensemble(plan, sail, density, speed, mode, reference, start_hours, threads)
    ca_ = closest_approach(flight, target_track(plan, flight.times_s), body)
    ca_.update(flight.voltage_use())
    return {"start_hours": [int(h) for h in start_hours], **{k: [float(x) for x in v] for k, v in ca_.items()}}


def _fraction_within(d_km: np.ndarray, v_m_s: np.ndarray, radii: float, speed_m_s: float) -> float:
    return float(np.mean((d_km < radii * MARS_RADIUS_M / 1e3) & (v_m_s < speed_m_s)))


@dataclass
class EnsembleResult:
    mode: str
    runs: int
    seed: int
    wind: str
    max_voltage_kv: float
    margin: float
    members: dict  # arrays per spacecraft (lists)
    wall_seconds: float = 0.0
    flight_mode: str | None = None  # the mode flown ("active" resolves to ACTIVE_DEFAULT)

    @property
    def classes(self) -> dict:
        return classify(np.array(self.members["escape_ratio"]), np.array(self.members["relative_speed_m_s"]))

    def summary(self) -> dict:
        d = np.array(self.members["distance_km"])
        v = np.array(self.members["relative_speed_m_s"])
        rm = MARS_RADIUS_M / 1e3
        dmin = np.array(self.members.get("min_distance_km", d))
        replans = self.members.get("replans")
        failures = self.members.get("replan_failures")
        out = {
            "mode": self.mode, "flight_mode": self.flight_mode or self.mode, "runs": self.runs, "seed": self.seed,
            "wind": self.wind, "max_voltage_kv": self.max_voltage_kv, "margin": self.margin,
            "classes": self.classes,
            "median_distance_km": float(np.median(d)), "median_distance_mars_radii": float(np.median(d) / rm),
            "median_relative_speed_m_s": float(np.median(v)),
            "fraction_within_70_mars_radii": float(np.mean(d < 70 * rm)),
            "fraction_within_1_mars_radius_under_5_m_s": _fraction_within(d, v, 1, 5.0),
            "fraction_within_10_mars_radii_under_20_m_s": _fraction_within(d, v, 10, 20.0),
            "fraction_within_70_mars_radii_under_80_m_s": _fraction_within(d, v, 70, 80.0),
            "median_min_distance_mars_radii": float(np.median(dmin) / rm),
            "fraction_min_distance_within_10_mars_radii": float(np.mean(dmin < 10 * rm)),
            "replans": int(np.sum(replans)) if replans is not None else 0,
            "replan_failures": int(np.sum(failures)) if failures is not None else 0,
            "wall_seconds": float(self.wall_seconds),
        }
        for k in VOLTAGE_KEYS:  # over the thrusting time, averaged over the spacecraft (None: not recorded)
            out[k] = float(np.mean(self.members[k])) if k in self.members else None
        if "max_cone_angle_deg" in self.members:  # the closed loop's attitude against the law's limit
            out["mean_command_fraction_of_cap"] = float(np.mean(self.members["mean_command_fraction_of_cap"]))
            out["max_cone_angle_deg"] = float(np.max(self.members["max_cone_angle_deg"]))
            out["cone_limit_deg"] = float(self.members["cone_limit_deg"][0])
        return out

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
                 body: TargetBody = MARS, progress: bool = False,
                 replan_threshold_km: float = 1e4) -> EnsembleResult:
    """Fly ``runs`` spacecraft from random start hours of ``record`` (gaps must be stacked or bridged).

    Parameters
    ----------
    checkpoint
        A folder for the finished chunks, keyed by the ensemble's inputs (:mod:`esail_opt.nav.checkpoint`):
        a rerun with the same inputs resumes; a folder of another ensemble is refused.
    replan_threshold_km
        ``mode="replan"``: re-solve when the predicted arrival miss passes this (besides a 14-day cadence
        and every boundary of the last 20 days; :class:`esail_opt.nav.closed_loop.GuidanceSettings`).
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
    t_wall = time.perf_counter()
    if mode != "replan" and mode not in MODES:
        raise EsailError(f"navigation mode = {mode!r}; allowed: {', '.join(MODES + ('replan',))}")
    flight_mode = ACTIVE_DEFAULT if mode == "active" else mode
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
    spec = mode_spec(flight_mode) if flight_mode != "replan" else None
    reference = reference_speed(reference_flight(plan, sail), spec.reading if spec and spec.active else "speed-gain")
    workers = workers or os.cpu_count() or 1
    # the compiled flight shares its spacecraft out among threads itself: locally it runs in this
    # process, in chunks of at most THREADED_CHUNK spacecraft (memory), with no process pool to start
    threaded = scheduler is None and mode != "replan" and compiler() is not None
    by_memory = math.ceil(runs / THREADED_CHUNK) if mode != "replan" else 1
    chunks = chunks or (by_memory if threaded else max(by_memory, min(runs, workers)))
    if isinstance(chunks, bool) or not isinstance(chunks, (int, np.integer)) or not 1 <= chunks <= runs:
        raise PhysicalRangeError(f"chunks = {chunks!r}; allowed: a whole number from 1 to runs ({runs})")
    parts = np.array_split(np.arange(runs), chunks)
    ckpt = None
    if checkpoint:
        inputs = ensemble_inputs(plan, record, mode=mode, runs=runs, seed=seed, max_voltage_v=max_voltage_v,
                                 margin=margin, chunks=chunks, replan_threshold_km=replan_threshold_km, body=body)
        inputs["flight_mode"] = flight_mode  # what "active" means may change between versions
        ckpt = Checkpoint(checkpoint, inputs)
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
        return (plan, sail, flight_mode, dens, spd, reference, s, body, replan_threshold_km,
                [[int(seed), int(i)] for i in idx], workers if threaded else 1)  # a pool or Dask worker: one thread

    def done(i, res):
        results[i] = res
        if ckpt:
            ckpt.save(i, res)

    def scatter(client, a):  # the wind arrays travel as data, not in the task graph
        a = list(a)
        a[3], a[4] = client.scatter(a[3]), client.scatter(a[4])
        return a

    try:
        run_chunks(_run_chunk, [(i, args_of(idx)) for i, idx in todo], done, workers=1 if threaded else workers,
                   scheduler=scheduler, progress=progress, desc="ensemble chunks", prepare=scatter)
    finally:
        if ckpt:
            ckpt.close()  # the folder is free for the next run
    members: dict[str, list] = {}
    for i in range(chunks):
        for k, v in results[i].items():
            members.setdefault(k, []).extend(v)
    return EnsembleResult(mode, runs, seed, record.source, max_voltage_v / 1e3, margin, members,
                          time.perf_counter() - t_wall, flight_mode)


__all__ = ["run_ensemble", "EnsembleResult"]
