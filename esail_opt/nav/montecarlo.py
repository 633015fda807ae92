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

``mode`` is one of the navigation modes of :mod:`esail_opt.nav.modes`: "passive", "active" (its
options: the reading of Eq. (8) and the days flown on past the arrival) or "closed-loop"
(:mod:`esail_opt.nav.closed_loop`: onboard navigation and the rest of the transfer re-solved from the
estimated state; "replan" is its older name). The sail is sized by :mod:`esail_opt.nav.sizing`
(default: 40 % over the design wind, T&J 2009's 40 kV active sail).

Arrivals are judged by :mod:`esail_opt.nav.arrival` (closest approach, T&J 2009 Table 2 classes) in
the target's own radius and escape speed (:func:`esail_opt.nav.arrival.arrival_body`: a planet's, or a
radius the user sets for a small body or an orbit).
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
from esail_opt.nav.arrival import TargetBody, arrival_body, classify, closest_approach, target_track
from esail_opt.nav.checkpoint import VOLTAGE_KEYS, Checkpoint, ensemble_inputs
from esail_opt.nav.flight import fly_ensemble, reference_flight, reference_speed
from esail_opt.nav.flight_kernel import compiler
from esail_opt.nav.modes import ResolvedMode, resolve_mode
from esail_opt.nav.parallel import run_chunks
from esail_opt.nav.plan import NavigationPlan
from esail_opt.nav.sizing import DEFAULT_SIZING, Sizing, sizing_summary
from esail_opt.nav.target import target_class
from esail_opt.nav.truth import TruthModel
from esail_opt.wind.omni import WindRecord

REPLAN_SPARE_HOURS = 120 * 24
THREADED_CHUNK = 500  # spacecraft per chunk of a local compiled ensemble (its state history: ~400 MB)
ACTIVE_DEFAULT = "active-speed-gain-extended"
"""What ``mode="active"`` flies by default: Eq. (8) read as the accelerometer-integrated propulsive speed gain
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


def _run_chunk(
    plan,
    sail,
    resolved: ResolvedMode,
    density,
    speed,
    reference,
    start_hours,
    body,
    seeds=None,
    threads=None,
    closed_loop=None,
) -> dict:
    """Fly one chunk of spacecraft; per spacecraft, the closest approach and what the mode did (plain lists)."""
    if resolved.mode.closed_loop:  # every spacecraft its own navigation noise, pointing errors and commands
        from esail_opt.nav.closed_loop import fly_closed_loop

        settings, navigation, truth, available = closed_loop
        r = fly_closed_loop(
            plan,
            sail,
            density,
            speed,
            seeds,
            settings,
            navigation,
            start_hours=start_hours,
            record_available=available,
            truth=truth,
            body=body,
        )
        ca_ = closest_approach(r.flight, target_track(plan, r.flight.times_s), body)
        ca_.update(r.use)
        rows = {"start_hours": [int(h) for h in start_hours], **{k: [float(x) for x in v] for k, v in ca_.items()}}
        rows["replans"] = [int(x) for x in r.replans]
        rows["replan_failures"] = [int(x) for x in r.replan_failures]
        return rows
    flight = fly_ensemble(
        plan,
        sail,
        density,
        speed,
        resolved.flight_mode,
        reference,
        start_hours,
        threads,
        extend_days=resolved.extend_days,
    )
    ca_ = closest_approach(flight, target_track(plan, flight.times_s), body)
    ca_.update(flight.voltage_use())
    return {"start_hours": [int(h) for h in start_hours], **{k: [float(x) for x in v] for k, v in ca_.items()}}


def _fraction_within(d_km: np.ndarray, v_m_s: np.ndarray, radius_km: float, radii: float, speed_m_s: float) -> float:
    return float(np.mean((d_km < radii * radius_km) & (v_m_s < speed_m_s)))


# the classic keys of Mars plans, kept beside the target's own (T&J 2009 count in Mars radii)
_MARS_KEYS = {
    "fraction_within_1_target_radius_under_5_m_s": "fraction_within_1_mars_radius_under_5_m_s",
    "fraction_within_10_target_radii_under_20_m_s": "fraction_within_10_mars_radii_under_20_m_s",
    "fraction_within_70_target_radii_under_80_m_s": "fraction_within_70_mars_radii_under_80_m_s",
    "fraction_within_70_target_radii": "fraction_within_70_mars_radii",
    "median_distance_target_radii": "median_distance_mars_radii",
    "median_min_distance_target_radii": "median_min_distance_mars_radii",
    "fraction_min_distance_within_10_target_radii": "fraction_min_distance_within_10_mars_radii",
}


@dataclass
class EnsembleResult:
    """An ensemble's spacecraft (``members``: lists per spacecraft) and what was flown."""

    mode: str
    runs: int
    seed: int
    wind: str
    max_voltage_kv: float
    margin: float | None  # the design-wind margin of the sail flown (see ``sizing`` for how it was chosen)
    members: dict  # arrays per spacecraft (lists)
    wall_seconds: float = 0.0
    flight_mode: str | None = None  # the flight's name ("active" resolves to ACTIVE_DEFAULT)
    body: TargetBody | None = None  # the target the arrivals are counted at (None: read as Mars, old results)
    sizing: dict | None = None  # how the sail was sized, and its payload fraction and margins
    settings: dict | None = None  # the mode's options; for the closed loop, its truth, navigation and guidance

    @property
    def classes(self) -> dict:
        ratio = self.members.get("escape_ratio")
        return classify(None if ratio is None else np.array(ratio), np.array(self.members["relative_speed_m_s"]))

    @property
    def target(self) -> TargetBody:
        if self.body is not None:
            return self.body
        from esail_opt.nav.arrival import MARS

        return MARS

    def summary(self) -> dict:
        """The ensemble's statistics, in the target's radius (``target_radius_km``) and, for Mars, in Mars radii too."""
        d = np.array(self.members["distance_km"])
        v = np.array(self.members["relative_speed_m_s"])
        body = self.target
        rk = body.radius_m / 1e3
        dmin = np.array(self.members.get("min_distance_km", d))
        replans = self.members.get("replans")
        failures = self.members.get("replan_failures")
        out = {
            "mode": self.mode,
            "flight_mode": self.flight_mode or self.mode,
            "runs": self.runs,
            "seed": self.seed,
            "wind": self.wind,
            "max_voltage_kv": self.max_voltage_kv,
            "margin": self.margin,
            "sizing": self.sizing,
            "settings": self.settings,
            "target_body": body.name,
            "target_radius_km": rk,
            "classes": self.classes,
            "median_distance_km": float(np.median(d)),
            "median_distance_target_radii": float(np.median(d) / rk),
            "median_relative_speed_m_s": float(np.median(v)),
            "fraction_within_70_target_radii": float(np.mean(d < 70 * rk)),
            "fraction_within_1_target_radius_under_5_m_s": _fraction_within(d, v, rk, 1, 5.0),
            "fraction_within_10_target_radii_under_20_m_s": _fraction_within(d, v, rk, 10, 20.0),
            "fraction_within_70_target_radii_under_80_m_s": _fraction_within(d, v, rk, 70, 80.0),
            "median_min_distance_target_radii": float(np.median(dmin) / rk),
            "fraction_min_distance_within_10_target_radii": float(np.mean(dmin < 10 * rk)),
            "replans": int(np.sum(replans)) if replans is not None else 0,
            "replan_failures": int(np.sum(failures)) if failures is not None else 0,
            "wall_seconds": float(self.wall_seconds),
        }
        if body.name == "Mars":
            out.update({mars: out[generic] for generic, mars in _MARS_KEYS.items()})
        delay = self.members.get("arrival_delay_days")
        if delay is not None:  # the closed loop's arrival dates against the plan's
            delay = np.array(delay)
            out["median_arrival_delay_days"] = float(np.median(delay))
            out["max_arrival_delay_days"] = float(np.max(delay))
            out["fraction_arriving_late"] = float(np.mean(delay > 0))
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
        j = write_text_atomic(
            d / "ensemble.json", json.dumps({"summary": self.summary(), "members": self.members}, indent=1)
        )
        keys = list(self.members)
        rows = [",".join(keys)] + [",".join(repr(self.members[k][i]) for k in keys) for i in range(self.runs)]
        c = write_text_atomic(d / "ensemble.csv", "\n".join(rows) + "\n")
        return j, c


def run_ensemble(
    plan: NavigationPlan,
    record: WindRecord,
    runs: int = 100,
    mode: str = "active",
    seed: int = 0,
    max_voltage_v: float = 40e3,
    margin: float | None = None,
    chunks: int | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    checkpoint: str | Path | None = None,
    body: TargetBody | None = None,
    progress: bool = False,
    replan_threshold_km: float = 1e4,
    *,
    reading: str | None = None,
    extend_days: float | None = None,
    sizing: Sizing | None = None,
    truth: TruthModel | None = None,
    navigation=None,
    guidance=None,
    target_radius_m: float | None = None,
) -> EnsembleResult:
    """Fly ``runs`` spacecraft from random start hours of ``record`` (gaps must be stacked or bridged).

    Parameters
    ----------
    mode, reading, extend_days
        The navigation mode and its options (:func:`esail_opt.nav.modes.resolve_mode`; the names of
        earlier versions, "replan", "active-orbital-speed-extended", ..., are accepted).
    margin, sizing
        The sail: ``sizing`` (:class:`esail_opt.nav.sizing.Sizing`), or ``margin`` over the design
        wind (the same as ``Sizing("design-margin", margin)``); default 0.4 over the design wind.
    truth, navigation, guidance
        Closed loop only: how the spacecraft differs from the guidance's model
        (:class:`~esail_opt.nav.truth.TruthModel`, default its stated realistic errors), the onboard
        navigation (:class:`~esail_opt.nav.navigation_model.NavigationModel`) and the guidance's
        settings (:class:`~esail_opt.nav.closed_loop.GuidanceSettings`; default: the threshold
        ``replan_threshold_km``).
    body, target_radius_m
        The target the arrivals are counted at: default the plan's (:func:`~esail_opt.nav.arrival.arrival_body`),
        whose radius ``target_radius_m`` may replace (a small body or an orbit: 10,000 km unless set).
    checkpoint
        A folder for the finished chunks, keyed by the ensemble's inputs (:mod:`esail_opt.nav.checkpoint`):
        a rerun with the same inputs resumes; a folder of another ensemble is refused.
    replan_threshold_km
        Closed loop: re-solve when the predicted arrival miss passes this (besides a 14-day cadence
        and every boundary of the last 20 days).
    scheduler
        A Dask scheduler address (reached within :data:`esail_opt.nav.parallel.SCHEDULER_TIMEOUT_S`), or "dask-local".

    Raises
    ------
    EsailError
        A gappy or too short record, bad ``runs`` or ``chunks``, a mode or option out of range, a sail
        the voltage cannot size (:class:`PhysicalRangeError`), a checkpoint folder of another ensemble
        (:class:`DataError`), an unreachable scheduler.
    """
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise PhysicalRangeError(f"runs = {runs!r}; allowed: a whole number >= 1")
    t_wall = time.perf_counter()
    resolved = resolve_mode(mode, reading, extend_days)
    closed = resolved.mode.closed_loop
    if not closed and any(x is not None for x in (truth, navigation, guidance)):
        raise PhysicalRangeError(
            f"navigation mode {resolved.name!r}: truth, navigation and guidance settings are "
            "options of the closed loop (mode 'closed-loop')"
        )
    if margin is not None and sizing is not None:
        raise PhysicalRangeError(f"give the sail's margin ({margin!r}) or its sizing ({sizing.label}), not both")
    sizing = sizing or (DEFAULT_SIZING if margin is None else Sizing("design-margin", margin))
    if not target_class(plan.target).rendezvous_statistics:
        raise EsailError(
            f"plan target kind {plan.target['kind']!r}: the ensembles grade rendezvous arrivals (distance "
            "and relative speed at the target); a flyby's or an escape's statistics (the miss at closest "
            "approach, the asymptotic speed) are not built yet"
        )
    if not np.all(np.isfinite(record.density_m3)) or not np.all(np.isfinite(record.speed_m_s)):
        raise EsailError(
            f"wind record {record.source}: has gaps; stack or bridge them first (read_omni(..., gaps='stack'))"
        )
    sail = sizing.sail(
        plan.sail["characteristic_acceleration_m_s2"],
        max_voltage_v,
        record.density_m3,
        record.speed_m_s,
        active=resolved.name != "passive",
    )
    sized = {"rule": sizing.label, **sizing_summary(sail, record.density_m3, record.speed_m_s)}
    margin = sizing.number if sizing.kind == "design-margin" else sized["design_margin"]
    body = body or arrival_body(plan, target_radius_m)
    closed_loop = None
    settings = resolved.as_dict()
    if closed:
        from esail_opt.nav.closed_loop import GuidanceSettings
        from esail_opt.nav.navigation_model import NavigationModel

        guidance = guidance or GuidanceSettings(threshold_km=replan_threshold_km)
        navigation = navigation or NavigationModel()
        truth = truth or TruthModel()
        available = sail.thrust_ratio(max_voltage_v, record.density_m3, record.speed_m_s)
        closed_loop = (guidance, navigation, truth, available)
        settings.update(truth=_plain(truth), navigation=_plain(navigation), guidance=_plain(guidance))
    # every mode draws its start hours alike (so modes compare spacecraft by spacecraft), leaving room
    # for a delayed arrival or a flight past the arrival of up to REPLAN_SPARE_HOURS
    n_hours = int(math.ceil(plan.t_end_s / 3600.0 - 1e-9)) + REPLAN_SPARE_HOURS
    if len(record) <= n_hours:
        raise EsailError(f"wind record {record.source}: {len(record)} hours, but the plan needs {n_hours}")
    rng = np.random.default_rng(seed)
    starts = rng.integers(0, len(record) - n_hours, runs)
    reference = None if closed else reference_speed(reference_flight(plan, sail), resolved.reading or "speed-gain")
    workers = workers or os.cpu_count() or 1
    # the compiled flight shares its spacecraft out among threads itself: locally it runs in this
    # process, in chunks of at most THREADED_CHUNK spacecraft (memory), with no process pool to start
    threaded = scheduler is None and not closed and compiler() is not None
    by_memory = math.ceil(runs / THREADED_CHUNK) if not closed else 1
    chunks = chunks or (by_memory if threaded else max(by_memory, min(runs, workers)))
    if isinstance(chunks, bool) or not isinstance(chunks, (int, np.integer)) or not 1 <= chunks <= runs:
        raise PhysicalRangeError(f"chunks = {chunks!r}; allowed: a whole number from 1 to runs ({runs})")
    parts = np.array_split(np.arange(runs), chunks)
    ckpt = None
    if checkpoint:
        inputs = ensemble_inputs(
            plan,
            record,
            mode=resolved.name,
            runs=runs,
            seed=seed,
            max_voltage_v=max_voltage_v,
            margin=margin if sizing.kind == "design-margin" else None,
            chunks=chunks,
            replan_threshold_km=replan_threshold_km,
            body=body,
        )
        inputs.update(flight_mode=resolved.flight_mode, settings=settings, sizing=sized)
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
        dens = np.stack([record.density_m3[h : h + n_hours] for h in s], axis=1)
        spd = np.stack([record.speed_m_s[h : h + n_hours] for h in s], axis=1)
        return (
            plan,
            sail,
            resolved,
            dens,
            spd,
            reference,
            s,
            body,
            [[int(seed), int(i)] for i in idx],
            workers if threaded else 1,
            closed_loop,
        )  # a pool or Dask worker: one thread

    def done(i, res):
        results[i] = res
        if ckpt:
            ckpt.save(i, res)

    def scatter(client, a):  # the wind arrays travel as data, not in the task graph
        a = list(a)
        a[3], a[4] = client.scatter(a[3]), client.scatter(a[4])
        return a

    try:
        run_chunks(
            _run_chunk,
            [(i, args_of(idx)) for i, idx in todo],
            done,
            workers=1 if threaded else workers,
            scheduler=scheduler,
            progress=progress,
            desc="ensemble",
            sizes={i: len(idx) for i, idx in todo},
            unit="spacecraft",
            prepare=scatter,
        )
    finally:
        if ckpt:
            ckpt.close()  # the folder is free for the next run
    members: dict[str, list] = {}
    for i in range(chunks):
        for k, v in results[i].items():
            members.setdefault(k, []).extend(v)
    return EnsembleResult(
        resolved.name,
        runs,
        seed,
        record.source,
        max_voltage_v / 1e3,
        margin,
        members,
        time.perf_counter() - t_wall,
        resolved.flight_mode,
        body,
        sized,
        settings,
    )


def _plain(settings) -> dict:
    """A frozen settings dataclass as plain JSON values."""
    from dataclasses import asdict

    return {k: (v if v is None or isinstance(v, (bool, int, str)) else float(v)) for k, v in asdict(settings).items()}


__all__ = ["run_ensemble", "EnsembleResult"]
