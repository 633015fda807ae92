"""Checkpoint folders of Monte Carlo ensembles, keyed by everything that determines the ensemble.

A checkpoint folder holds a manifest (``manifest.json``: the ensemble's inputs and their content
hash) and one file per finished chunk. The inputs are the plan's JSON content
(:func:`esail_opt.nav.io.plan_to_dict`, hashed), the wind record's source and a hash of its density
and speed arrays, the mode, runs, seed, maximum voltage, margin, number of chunks, re-plan
threshold, target body and the esail_opt version. A rerun with the same inputs resumes from the
chunks already there; a folder written for other inputs is refused (:class:`DataError` naming the
folder and what differs), never silently reused, and nothing in it is deleted.

A chunk file records the hash of its ensemble, its chunk number and its start hours; a chunk file
that is not valid JSON, lacks a key, has lists of the wrong length or another hash is not trusted:
it is flown again (and a warning logged).

One run at a time holds a checkpoint folder: opening it takes an exclusive lock on ``.lock``
(released when the run ends, however it ends), so a second run started on the same folder, with
the same inputs or other ones, is refused while the first one runs.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
from pathlib import Path

import numpy as np

import esail_opt
from esail_opt.errors import DataError
from esail_opt.io_atomic import write_text_atomic
from esail_opt.nav.io import plan_to_dict
from esail_opt.nav.plan import NavigationPlan
from esail_opt.wind.omni import WindRecord

MANIFEST = "manifest.json"
LOCK = ".lock"
MAX_SHOWN = 3  # differing inputs a refusal names (the first ones, by path)
FORMAT = 1
# the per-spacecraft lists every chunk result carries: the start hours, the closest approach, and the
# voltage use (passive and active flights) or the guidance's statistics (the closed loop)
CLOSEST_APPROACH_KEYS = (
    "start_hours",
    "distance_km",
    "relative_speed_m_s",
    "escape_ratio",
    "time_days",
    "final_distance_km",
    "min_distance_km",
)
VOLTAGE_KEYS = ("fraction_at_max_voltage", "fraction_at_zero_voltage", "mean_voltage_fraction")
CLOSED_LOOP_KEYS = VOLTAGE_KEYS + (
    "mean_command_fraction_of_cap",
    "max_cone_angle_deg",
    "cone_limit_deg",
    "replans",
    "replan_failures",
)
REQUIRED_KEYS = CLOSEST_APPROACH_KEYS
log = logging.getLogger(__name__)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if dataclasses.is_dataclass(o) and not isinstance(o, type):
        return dataclasses.asdict(o)
    raise TypeError(f"cannot hash {type(o).__name__}")


def _sha256_json(data) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), default=_json_default)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def wind_hash(record: WindRecord) -> str:
    """SHA256 of a record's hourly density and speed (float64 bytes, the values the flights use)."""
    h = hashlib.sha256()
    for a in (record.density_m3, record.speed_m_s):
        a = np.ascontiguousarray(a, dtype=np.float64)
        h.update(str(a.size).encode() + b":")
        h.update(a.tobytes())
    return h.hexdigest()


def ensemble_inputs(
    plan: NavigationPlan,
    record: WindRecord,
    *,
    mode: str,
    runs: int,
    seed: int,
    max_voltage_v: float,
    margin: float | None,
    chunks: int,
    replan_threshold_km: float,
    body,
) -> dict:
    """Everything that determines an ensemble, as plain JSON values (the manifest's ``inputs``)."""
    return {
        "plan_sha256": _sha256_json(plan_to_dict(plan)),
        "wind_source": record.source,
        "wind_hours": len(record),
        "wind_sha256": wind_hash(record),
        "mode": mode,
        "runs": int(runs),
        "seed": int(seed),
        "max_voltage_v": float(max_voltage_v),
        "margin": None if margin is None else float(margin),  # None: the sail is sized otherwise (the inputs' sizing)
        "chunks": int(chunks),
        "replan_threshold_km": float(replan_threshold_km),
        "target_body": json.loads(json.dumps(body, default=_json_default)),
        "esail_opt_version": esail_opt.__version__,
    }


def differences(old, new, path: str = "") -> list[str]:
    """The inputs that differ, innermost first, as ``path: old != new`` with short values."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in list(new) + [k for k in old if k not in new]:
            where = f"{path}.{key}" if path else str(key)
            if key not in old:
                out.append(f"{where}: (absent) != {_short(new[key])}")
            elif key not in new:
                out.append(f"{where}: {_short(old[key])} != (absent)")
            else:
                out += differences(old[key], new[key], where)
        return out
    return [] if old == new else [f"{path}: {_short(old)} != {_short(new)}"]


def _short(value, limit: int = 72) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def inputs_hash(inputs: dict) -> str:
    """The content hash of an ensemble's inputs."""
    return _sha256_json(inputs)


class Checkpoint:
    """A checkpoint folder for one ensemble: opened (or created) for its inputs, then read and written by chunk.

    ``check`` (result, chunk number, expected) -> reason or None judges a chunk's result; the default
    is the ensembles' (per-spacecraft lists, their start hours). Sweeps give their own.
    """

    def __init__(self, directory: str | Path, inputs: dict, check=None):
        self.directory = Path(directory)
        self.inputs = inputs
        self.hash = inputs_hash(inputs)
        self.check = check
        self._lock: int | None = None
        self._open()

    def _claim(self) -> None:
        """Hold the folder's lock for as long as this object lives; DataError when another run holds it."""
        import fcntl
        import os

        fd = os.open(self.directory / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(fd, 64).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise DataError(
                f"checkpoint {self.directory}: in use by another run (process {holder}); wait for it "
                "to end, or use another checkpoint folder"
            ) from None
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        self._lock = fd

    def close(self) -> None:
        """Release the folder (also done when the object is collected or the process ends)."""
        if self._lock is not None:
            import os

            os.close(self._lock)
            self._lock = None

    def __del__(self):
        self.close()

    def _open(self) -> None:
        d = self.directory
        if d.exists() and not d.is_dir():
            raise DataError(f"checkpoint {d}: exists and is not a folder; give a folder for the chunk files")
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise DataError(f"checkpoint {d}: cannot create the folder ({exc.strerror or exc})") from None
        self._claim()
        manifest = d / MANIFEST
        advice = f"use another checkpoint folder, or delete {d} to start afresh"
        if not manifest.exists():
            old = sorted(p.name for p in d.glob("chunk_*.json"))
            if old:
                raise DataError(
                    f"checkpoint {d}: holds chunk files ({old[0]}, ...) but no {MANIFEST}, so their "
                    f"inputs are unknown (an older esail_opt wrote them?); {advice}"
                )
            write_text_atomic(
                manifest,
                json.dumps({"format": FORMAT, "sha256": self.hash, "inputs": self.inputs}, indent=1, sort_keys=True),
            )
            return
        try:
            saved = json.loads(manifest.read_text(encoding="utf-8"))
            saved_inputs = saved["inputs"]
            if not isinstance(saved_inputs, dict):
                raise TypeError("inputs is not an object")
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
            raise DataError(f"checkpoint {d}: {MANIFEST} is unreadable ({exc}); {advice}") from None
        if saved.get("sha256") == self.hash and saved_inputs == self.inputs:
            return
        diffs = differences(saved_inputs, self.inputs)
        shown = "; ".join(diffs[:MAX_SHOWN]) + (
            f"; and {len(diffs) - MAX_SHOWN} more" if len(diffs) > MAX_SHOWN else ""
        )
        what = "sweep" if self.inputs.get("kind") == "sweep" else "ensemble"
        self.close()
        raise DataError(
            f"checkpoint {d}: written for another {what}: {shown or 'its hash differs'} (the folder's "
            f"value first, this run's second); {advice}"
        )

    def chunk_path(self, i: int, name: str | None = None) -> Path:
        if name is not None:  # a named result beside the chunks (a sweep's passes after its chains)
            return self.directory / f"{name}.json"
        if self.check is not None:
            return self.directory / f"chunk_{i:04d}.json"
        n, mode, seed = self.inputs["chunks"], self.inputs["mode"], self.inputs["seed"]
        return self.directory / f"chunk_{i:04d}_of_{n:04d}_seed{seed}_{mode}.json"

    def load(self, i: int, start_hours: np.ndarray | list, name: str | None = None) -> dict | None:
        """The result of chunk ``i`` if its file is there and trustworthy, else None (it is flown again)."""
        f = self.chunk_path(i, name)
        if not f.exists():
            return None
        try:
            data = json.loads(f.read_text(encoding="utf-8"))
            problem = self._problem(data, i, np.asarray(start_hours))
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            problem = f"not readable JSON ({exc})"
        if problem:
            log.warning("checkpoint %s: %s %s; flying chunk %d again", self.directory, f.name, problem, i)
            return None
        return data["result"]

    def _problem(self, data, i: int, start_hours: np.ndarray) -> str | None:
        """Why a chunk file's content is not trusted (None when it is)."""
        if not isinstance(data, dict) or not {"sha256", "chunk", "result"} <= set(data):
            return "lacks the keys sha256, chunk, result"
        if data["sha256"] != self.hash:
            return f"was written for another ensemble (sha256 {str(data['sha256'])[:12]}... != {self.hash[:12]}...)"
        if data["chunk"] != i:
            return f"is chunk {data['chunk']!r}, not {i}"
        result = data["result"]
        if self.check is not None:
            return self.check(result, i, start_hours)
        required = CLOSEST_APPROACH_KEYS + (CLOSED_LOOP_KEYS if self.inputs["mode"] == "replan" else VOLTAGE_KEYS)
        if not isinstance(result, dict) or not set(required) <= set(result):
            missing = sorted(set(required) - set(result)) if isinstance(result, dict) else list(required)
            return "lacks the keys " + ", ".join(missing)
        n = len(start_hours)
        for k, v in result.items():
            if not isinstance(v, list) or len(v) != n:
                return f"has {k} of length {len(v) if isinstance(v, list) else type(v).__name__}, expected {n}"
            if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
                return f"has non-numeric values in {k}"
        if [int(h) for h in result["start_hours"]] != [int(h) for h in start_hours]:
            return "has other start hours than this ensemble draws"
        return None

    def save(self, i: int, result: dict, name: str | None = None) -> Path:
        """Write chunk ``i``'s result atomically, with the ensemble's hash."""
        return write_text_atomic(
            self.chunk_path(i, name), json.dumps({"sha256": self.hash, "chunk": i, "result": result})
        )


__all__ = ["MANIFEST", "Checkpoint", "ensemble_inputs", "inputs_hash", "wind_hash"]
