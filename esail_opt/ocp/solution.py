"""The Solution of a transfer: states, controls, times, arcs and solver statistics; save and load.

States are stored in canonical units (au, TU) with their layout named by ``frame`` (planar polar
(r, theta, v_r, v_theta) or Cartesian (x, y, z, v_x, v_y, v_z)); the summary and accessors give SI
and days. A Solution only exists for a converged solve.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from esail_opt import __version__
from esail_opt.astro.dynamics import CANONICAL
from esail_opt.errors import EsailError
from esail_opt.ocp.cutoff import BALLISTIC
from esail_opt.ocp.endpoints.base import EndpointKind
from esail_opt.ocp.problem import Problem

SOLUTION_SCHEMA = 1


@dataclass
class SolvedPhase:
    kind: str
    t_start_days: float
    t_end_days: float
    mesh: np.ndarray
    state_tau: np.ndarray
    control_tau: np.ndarray
    states: np.ndarray
    controls: np.ndarray

    @property
    def state_times_days(self) -> np.ndarray:
        return self.t_start_days + (self.t_end_days - self.t_start_days) * self.state_tau

    @property
    def control_times_days(self) -> np.ndarray:
        return self.t_start_days + (self.t_end_days - self.t_start_days) * self.control_tau


def _cutoff_report(model, departure_jd: float, day: float, state) -> dict:
    """The summary keys of a sail cut-off at ``day`` (days after departure), in the state there."""
    from esail_opt.astro.ephemeris import iso_from_jd

    r = float(np.linalg.norm(model.to_cartesian(np.asarray(state, dtype=float)[:, None])[:3, 0]))
    return {
        "sail_cutoff_day": day,
        "sail_cutoff_date": iso_from_jd(departure_jd + day)[:10],
        "sail_cutoff_sun_distance_au": r,
    }


@dataclass
class Solution:
    """A converged minimum-time transfer."""

    problem: Problem
    frame: str
    law: str
    transcription: str
    radau_degree: int
    epoch_jd: float
    departure_offset_days: float
    phases: list[SolvedPhase]
    iterations: int
    build_seconds: float
    solve_seconds: float
    wall_seconds: float
    max_violation: float
    ipopt_status: str
    status: str = "solved"
    coordinates: str = "polar"
    extra: dict = field(default_factory=dict)
    # IPOPT's multipliers (lam_x, lam_g) of the final NLP, for a warm start of the duals (in memory only)
    multipliers: tuple | None = field(default=None, repr=False, compare=False)

    @classmethod
    def from_result(
        cls, problem, model, result, transcription, epoch_jd, iterations, build_seconds, solve_seconds, wall_seconds
    ):
        tu = CANONICAL.time_days
        total = sum(p.duration for p in result.phases)
        kept = [p for p in result.phases if p.duration > 1e-9 * total]  # drop phases that collapsed to an instant
        phases, t = [], 0.0
        extra = {}
        for p in kept:
            if p.kind == BALLISTIC:  # the sail cut-off: flown, planned and replayed as a coast
                extra.update(_cutoff_report(model, epoch_jd + result.t_dep * tu, t * tu, p.states[:, 0]))
            phases.append(
                SolvedPhase(
                    "coast" if p.kind == BALLISTIC else p.kind,
                    t * tu,
                    (t + p.duration) * tu,
                    p.mesh,
                    p.state_tau,
                    p.control_tau,
                    p.states,
                    p.controls,
                )
            )
            t += p.duration
        return cls(
            problem=problem,
            frame=problem.frame,
            law=problem.sail.law,
            transcription=transcription.name,
            radau_degree=getattr(transcription, "degree", 0),
            epoch_jd=epoch_jd,
            departure_offset_days=result.t_dep * tu,
            phases=phases,
            iterations=iterations,
            build_seconds=build_seconds,
            solve_seconds=solve_seconds,
            wall_seconds=wall_seconds,
            max_violation=result.max_violation,
            ipopt_status=result.status,
            coordinates=model.coordinates,
            multipliers=result.multipliers if len(kept) == len(result.phases) else None,
            extra=extra,
        )

    # --- derived quantities -------------------------------------------------------------------------
    @property
    def tf_days(self) -> float:
        return self.phases[-1].t_end_days

    @property
    def coast_arcs_days(self) -> list[list[float]]:
        return [[p.t_start_days, p.t_end_days] for p in self.phases if p.kind == "coast"]

    @property
    def nodes(self) -> int:
        """Number of state points over all phases (shared phase boundaries counted once)."""
        return sum(p.states.shape[1] for p in self.phases) - (len(self.phases) - 1)

    @property
    def departure_jd(self) -> float:
        return self.epoch_jd + self.departure_offset_days

    def cartesian(self, states: np.ndarray) -> np.ndarray:
        """Cartesian heliocentric ecliptic states (canonical) of states in this solution's coordinates."""
        from esail_opt.astro.dynamics import polar_to_cartesian
        from esail_opt.astro.equinoctial import mee_to_cartesian

        if self.coordinates == "polar":
            return polar_to_cartesian(states)
        if self.coordinates == "mee":
            return mee_to_cartesian(states)
        return np.asarray(states, dtype=float)

    def states_si(self) -> tuple[np.ndarray, np.ndarray]:
        """All state points: (times in days, Cartesian states: positions in m, velocities in m/s)."""
        t = np.concatenate([p.state_times_days for p in self.phases])
        x = self.cartesian(np.hstack([p.states for p in self.phases]))
        x[0:3] *= CANONICAL.length_m
        x[3:6] *= CANONICAL.speed_m_s
        return t, x

    def sun_distance_au(self) -> tuple[np.ndarray, np.ndarray]:
        t = np.concatenate([p.state_times_days for p in self.phases])
        x = self.cartesian(np.hstack([p.states for p in self.phases]))
        return t, np.linalg.norm(x[0:3], axis=0)

    def summary(self) -> dict:
        """The JSON summary (keys of ``solution.json``)."""
        return {
            "status": self.status,
            "problem": self.problem.name,
            "tf_days": self.tf_days,
            "coast_arcs_days": self.coast_arcs_days,
            "coast_days": [b - a for a, b in self.coast_arcs_days],
            "phases": [p.kind for p in self.phases],
            "departure_jd": self.departure_jd,
            **self.calendar_dates(),
            "iterations": self.iterations,
            "build_seconds": self.build_seconds,
            "solve_seconds": self.solve_seconds,
            "wall_seconds": self.wall_seconds,
            "max_constraint_violation": self.max_violation,
            "ipopt_status": self.ipopt_status,
            "nodes": self.nodes,
            "transcription": self.transcription,
            "law": self.law,
            "frame": self.frame,
            "coordinates": self.coordinates,
            "esail_opt_version": __version__,
            **self.endpoint_report(),
            **self.extra,
        }

    def calendar_dates(self) -> dict:
        """ISO departure and arrival dates (``departure_date``, ``arrival_date``) of a dated problem (a
        departure date or a moving target); none for a problem whose times are not dates (circle to circle)."""
        if not self.problem.is_dated:
            return {}
        from esail_opt.astro.ephemeris import iso_from_jd

        return {
            "departure_date": iso_from_jd(self.departure_jd)[:16],
            "arrival_date": iso_from_jd(self.departure_jd + self.tf_days)[:16],
        }

    def endpoint_report(self) -> dict:
        """What the departure and arrival kinds report of this transfer (a flyby: ``arrival_v_inf_km_s``)."""
        tu = CANONICAL.time_days
        first, last = self.phases[0], self.phases[-1]
        ends = {
            "departure": (first.states[:, :1], self.departure_offset_days / tu),
            "arrival": (last.states[:, -1:], (self.departure_offset_days + self.tf_days) / tu),
        }
        out = {}
        for role, (state, t_tu) in ends.items():
            if self.problem.endpoint_class(role).report is EndpointKind.report:
                continue  # a kind with nothing to report (its instance would build an ephemeris for nothing)
            out.update(self.problem.endpoint(role).report(self.cartesian(state)[:, 0], t_tu))
        return out

    def _arcs_tu(self):
        tu = CANONICAL.time_days
        return [(p.kind, p.state_times_days / tu, p.states, p.control_times_days / tu, p.controls) for p in self.phases]

    def as_guess(self, model):
        """A warm-start guess (for any mesh) from this solution, in the model's control layout."""
        from esail_opt.ocp.guess import guess_from_arcs

        tu = CANONICAL.time_days
        return guess_from_arcs(
            self._arcs_tu(),
            model.nu(model.problem.coasting.allowed),
            self.tf_days / tu,
            self.departure_offset_days / tu,
        )

    def as_guess_planar(self):
        """States and controls of a planar solution against time (TU), for 3-D guesses built on it."""
        from esail_opt.ocp.guess import guess_from_arcs

        nu = max(p.controls.shape[0] for p in self.phases)
        return guess_from_arcs(self._arcs_tu(), nu, self.tf_days / CANONICAL.time_days, 0.0)

    # --- persistence ----------------------------------------------------------------------------------
    def _meta(self) -> dict:
        return {
            "schema": SOLUTION_SCHEMA,
            "summary": self.summary(),
            "problem": self.problem.to_dict(),
            "epoch_jd": self.epoch_jd,
            "departure_offset_days": self.departure_offset_days,
            "radau_degree": self.radau_degree,
            "phases": [
                {"kind": p.kind, "t_start_days": p.t_start_days, "t_end_days": p.t_end_days} for p in self.phases
            ],
        }

    def _arrays(self) -> dict:
        return {
            f"p{i}_{name}": getattr(p, name)
            for i, p in enumerate(self.phases)
            for name in ("mesh", "state_tau", "control_tau", "states", "controls")
        }

    def to_dict(self) -> dict:
        """The solution as plain JSON values (every number exact: floats round-trip through their repr)."""
        return {
            "meta": json.loads(json.dumps(self._meta(), default=_json_default)),
            "arrays": {
                k: {"shape": list(np.shape(v)), "data": np.ravel(v).tolist()} for k, v in self._arrays().items()
            },
        }

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>") -> "Solution":
        """The solution of :meth:`to_dict` (EsailError naming ``source`` when it is not one)."""
        try:
            arrays = {
                k: np.asarray(v["data"], dtype=float).reshape([int(n) for n in v["shape"]])
                for k, v in data["arrays"].items()
            }
            return cls._from_saved(Path(source), data["meta"], arrays)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            raise EsailError(f"{source}: not a saved solution ({type(exc).__name__}: {exc})") from None

    def save(self, directory: str | Path) -> Path:
        """Write ``solution.json`` (summary, problem, phase layout) and ``solution.npz`` (arrays)."""
        from esail_opt.io_atomic import write_bytes_atomic, write_text_atomic

        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        meta = self._meta()
        arrays = self._arrays()
        import io

        buf = io.BytesIO()
        np.savez(buf, **arrays)
        write_bytes_atomic(d / "solution.npz", buf.getvalue())
        path = write_text_atomic(d / "solution.json", json.dumps(meta, indent=2, default=_json_default))
        return path

    @classmethod
    def load(cls, directory: str | Path) -> "Solution":
        """Read a solution saved by :meth:`save`; EsailError naming the file when it is missing, damaged or foreign."""
        import zipfile

        d = Path(directory)
        if not d.is_dir():
            what = "is a file" if d.exists() else "does not exist"
            raise EsailError(
                f"{d}: {what}; a warm start is the folder an earlier `esail-opt solve --out` wrote "
                "(solution.json and solution.npz)"
            )
        for name in ("solution.json", "solution.npz"):
            if not (d / name).is_file():
                raise EsailError(
                    f"{d}: {name} is missing; a saved solution is solution.json and solution.npz "
                    "(written by esail-opt solve --out)"
                )
        try:
            meta = json.loads((d / "solution.json").read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise EsailError(f"{d / 'solution.json'}: not a saved solution ({type(exc).__name__}: {exc})") from None
        try:
            with np.load(d / "solution.npz", allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in npz.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
            raise EsailError(
                f"{d / 'solution.npz'}: damaged or not a saved solution's arrays ({type(exc).__name__}: "
                f"{exc or 'empty or truncated'}); save it again with esail-opt solve --out"
            ) from None
        if not isinstance(meta, dict) or meta.get("schema") != SOLUTION_SCHEMA:
            schema = meta.get("schema") if isinstance(meta, dict) else None
            raise EsailError(f"{d / 'solution.json'}: schema = {schema!r}; this version reads {SOLUTION_SCHEMA}")
        try:
            return cls._from_saved(d, meta, arrays)
        except KeyError as exc:
            raise EsailError(
                f"{d}: the saved solution lacks {exc.args[0]!r} (solution.json or solution.npz); "
                "save it again with esail-opt solve --out"
            ) from None
        except (TypeError, ValueError, IndexError, AttributeError) as exc:
            raise EsailError(
                f"{d}: the saved solution is malformed ({type(exc).__name__}: {exc}); "
                "save it again with esail-opt solve --out"
            ) from None
        except EsailError as exc:
            raise EsailError(f"{d}: the saved solution's problem is not valid here: {exc}") from None

    @classmethod
    def _from_saved(cls, d: Path, meta: dict, arrays) -> "Solution":
        s = meta["summary"]
        if not isinstance(meta["phases"], list) or not meta["phases"]:
            raise ValueError(f"phases = {meta['phases']!r:.60}: a solution has at least one phase")
        if any(
            not isinstance(ph, dict) or ph.get("kind") not in ("thrust", "coast", "relaxed") for ph in meta["phases"]
        ):
            raise ValueError("a phase is not an object of kind thrust, coast or relaxed")
        phases = [
            SolvedPhase(
                ph["kind"],
                ph["t_start_days"],
                ph["t_end_days"],
                *(arrays[f"p{i}_{n}"] for n in ("mesh", "state_tau", "control_tau", "states", "controls")),
            )
            for i, ph in enumerate(meta["phases"])
        ]
        problem = Problem.from_dict(meta["problem"], source=str(d / "solution.json"))
        nx = 4 if s["frame"] == "planar" else 6
        t_prev = 0.0
        for i, ph in enumerate(phases):
            arrays_ok = all(
                np.issubdtype(np.asarray(a).dtype, np.number) and np.all(np.isfinite(a))
                for a in (ph.mesh, ph.state_tau, ph.control_tau, ph.states, ph.controls)
            )
            shapes_ok = (
                ph.states.ndim == 2
                and ph.states.shape == (nx, ph.state_tau.size)
                and ph.controls.ndim == 2
                and ph.controls.shape[1] == ph.control_tau.size
            )
            times_ok = abs(ph.t_start_days - t_prev) < 1e-6 and ph.t_end_days > ph.t_start_days
            if not (arrays_ok and shapes_ok and times_ok):
                raise ValueError(
                    f"phase {i} ({ph.kind}) has arrays of shapes {ph.states.shape} (states), "
                    f"{ph.controls.shape} (controls) or times that do not fit a {s['frame']} solution"
                )
            t_prev = ph.t_end_days
        return cls(
            problem,
            s["frame"],
            s["law"],
            s["transcription"],
            meta["radau_degree"],
            meta["epoch_jd"],
            meta["departure_offset_days"],
            phases,
            s["iterations"],
            s["build_seconds"],
            s["solve_seconds"],
            s["wall_seconds"],
            s["max_constraint_violation"],
            s["ipopt_status"],
            coordinates=s.get("coordinates", "polar" if s["frame"] == "planar" else "cartesian"),
        )


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(type(o))
