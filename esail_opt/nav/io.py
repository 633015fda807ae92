"""Plan files: JSON (schema-versioned, validated on load), CSV (one row per node), CCSDS OEM.

All writers are atomic (:mod:`esail_opt.io_atomic`): an interrupted export never leaves a
half-written file where a good one was. Readers refuse, with a PlanError that names the file and
field, anything they cannot read exactly: a missing field, a wrong type, NaN, non-increasing times,
an unknown model, or a plan written under another schema version (no silent migration exists yet:
schema 1 is the first).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import tempfile
from dataclasses import asdict, fields
from pathlib import Path

import numpy as np

from esail_opt.errors import PlanError
from esail_opt.io_atomic import write_text_atomic
from esail_opt.nav.plan import PLAN_SCHEMA_VERSION, NavigationPlan, PlanSegment
from esail_opt.units import DAY_S

CSV_COLUMNS = (
    "time_s",
    "time_days",
    "segment",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "throttle",
    "cone_angle_deg",
    "clock_angle_deg",
)


# --- JSON --------------------------------------------------------------------------------------------


def plan_to_dict(plan: NavigationPlan) -> dict:
    d = asdict(plan)
    d["segments"] = [asdict(s) for s in plan.segments]
    return d


def save_plan(plan: NavigationPlan, path: str | Path) -> Path:
    """Write the plan as JSON, atomically."""
    text = json.dumps(plan_to_dict(plan), indent=1, allow_nan=False, default=_json_default)
    return write_text_atomic(path, text)


ZIP_MAGIC = b"PK\x03\x04"  # the first bytes of a zip file, such as a NumPy .npz archive
MAX_PLAN_BYTES = 512 * 1024 * 1024  # a plan file larger than this is refused unread
_SEGMENT_REQUIRED = ("kind", "t_start_s", "t_end_s")
_SEGMENT_ARRAYS = ("mesh", "control_tau", "controls")  # JSON lists held as tuples
_PLAN_ARRAYS = ("control_layout", "departure_state", "nominal_times_s", "nominal_states")


def load_plan(path: str | Path) -> NavigationPlan:
    """Read and validate a JSON plan; PlanError names the file and the field at fault.

    The file must be UTF-8 JSON of at most ``MAX_PLAN_BYTES`` (512 MiB) holding finite numbers
    only; the plan it holds is validated as :class:`~esail_opt.nav.plan.NavigationPlan` validates
    (see :mod:`esail_opt.nav.plan` for every rule and cap).
    """
    path = Path(path)
    try:
        if path.is_dir():
            inside = path / "plan.json"
            hint = f"; the plan of that solve is {inside}" if inside.is_file() else ""
            raise PlanError(f"{path}: is a directory, not a plan file{hint}")
        size = path.stat().st_size
        if size > MAX_PLAN_BYTES:
            raise PlanError(f"{path}: {size} bytes; a plan file holds at most MAX_PLAN_BYTES = {MAX_PLAN_BYTES} bytes")
        raw = path.read_bytes()
    except FileNotFoundError as exc:
        raise PlanError(f"{path}: plan file not found") from exc
    except OSError as exc:
        raise PlanError(f"{path}: cannot read the plan file ({exc.strerror or exc})") from exc
    if raw[:4] == ZIP_MAGIC:
        raise PlanError(
            f"{path}: a NumPy archive (a solution's arrays, solution.npz), not a JSON plan; "
            f"pass the plan.json written beside it"
        )
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_refuse_constant)
    except UnicodeDecodeError as exc:
        raise PlanError(
            f"{path}: not a JSON plan: the file is not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from exc
    except json.JSONDecodeError as exc:
        raise PlanError(f"{path}: not a JSON plan ({exc})") from exc
    except RecursionError as exc:
        raise PlanError(f"{path}: not a JSON plan: nested too deeply") from exc
    except ValueError as exc:
        raise PlanError(f"{path}: {exc}") from exc
    return plan_from_dict(data, str(path))


def _refuse_constant(name: str):
    raise ValueError(f"the plan contains {name}; plans hold finite numbers only")


def _tuple(value):
    """Lists (and lists of lists) as tuples; anything else as it is, for the validation to name."""
    if isinstance(value, list):
        return tuple(_tuple(v) if isinstance(v, list) else v for v in value)
    return value


def plan_from_dict(data: dict, source: str = "plan") -> NavigationPlan:
    """The validated NavigationPlan of a plan's JSON object (PlanError names ``source`` and the field)."""
    if not isinstance(data, dict):
        raise PlanError(f"{source}: a plan is a JSON object, got {type(data).__name__}")
    if "schema_version" not in data and {"schema", "summary"} <= set(data):
        raise PlanError(
            f"{source}: a solution file (what esail-opt solve --out writes as solution.json), not a "
            "navigation plan; pass the plan.json written beside it"
        )
    version = data.get("schema_version")
    if version != PLAN_SCHEMA_VERSION or isinstance(version, bool) or not isinstance(version, int):
        raise PlanError(
            f"{source}: field 'schema_version' = {version!r}; this esail_opt reads schema "
            f"{PLAN_SCHEMA_VERSION} and knows no migration from {version!r}"
        )
    names = {f.name for f in fields(NavigationPlan)}
    required = names - {"frame", "attitude_frame", "schema_version", "esail_opt_version", "metadata"}
    for key in sorted(required):
        if key not in data:
            raise PlanError(f"{source}: required field '{key}' is missing")
    unknown = set(data) - names
    if unknown:
        raise PlanError(f"{source}: unknown field(s) {sorted(unknown)}; allowed: {sorted(names)}")
    seg_fields = [f.name for f in fields(PlanSegment)]
    if not isinstance(data["segments"], list):
        raise PlanError(
            f"{source}: field 'segments' = {type(data['segments']).__name__} is invalid; a list of segments"
        )
    segments = []
    for i, s in enumerate(data["segments"]):
        if not isinstance(s, dict):
            raise PlanError(
                f"{source}: field 'segments[{i}]' = {type(s).__name__} is invalid; an object with "
                f"{', '.join(_SEGMENT_REQUIRED)}"
            )
        for key in _SEGMENT_REQUIRED:
            if key not in s:
                raise PlanError(
                    f"{source}: required field 'segments[{i}].{key}' is missing; a segment needs "
                    f"{', '.join(_SEGMENT_REQUIRED)}"
                )
        extra = set(s) - set(seg_fields)
        if extra:
            raise PlanError(f"{source}: unknown field(s) {sorted(extra)} in 'segments[{i}]'; allowed: {seg_fields}")
        segments.append(PlanSegment(**{k: _tuple(v) if k in _SEGMENT_ARRAYS else v for k, v in s.items()}))
    kwargs = {k: _tuple(v) if k in _PLAN_ARRAYS else v for k, v in data.items()}
    kwargs["segments"] = tuple(segments)
    try:
        plan = NavigationPlan(**kwargs)  # validates
    except PlanError as exc:
        message = str(exc)
        raise PlanError(f"{source}:{message[5:]}" if message.startswith("plan:") else f"{source}: {message}") from exc
    return plan


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"cannot write {type(o).__name__} to a plan")


# --- CSV ---------------------------------------------------------------------------------------------


def _segment_index(plan: NavigationPlan, t: float) -> int:
    for i, s in enumerate(plan.segments):
        if t <= s.t_end_s * (1 + 1e-15):
            return i
    return len(plan.segments) - 1


def _refuse_source(path: str | Path, source: str | Path | None) -> None:
    """PlanError when the export target ``path`` is the plan file ``source`` (it would be lost)."""
    if source is None:
        return
    target, src = Path(path), Path(source)
    same = target.resolve() == src.resolve()
    if not same and target.exists() and src.exists():
        same = os.path.samefile(target, src)
    if same:
        raise PlanError(f"{path}: the export target is the plan file {source}; choose another output path")


SAFE_NAME_MAX = 64  # characters of a name written into an OEM header
_SAFE_NAME = re.compile(r"[^A-Za-z0-9_.+\-]")


def safe_name(name: object, default: str = "UNNAMED") -> str:
    """``name`` reduced to a header-safe token: ASCII letters, digits and ``_ . + -`` (others become
    ``_``, control characters included), at most ``SAFE_NAME_MAX`` characters; ``default`` if empty."""
    text = _SAFE_NAME.sub("_", str(name)).strip("_")[:SAFE_NAME_MAX]
    return text or default


def export_csv(plan: NavigationPlan, path: str | Path, source: str | Path | None = None) -> Path:
    """One row per nominal node: the state and the control there; units in the column names.

    The file carries no free text: the header is :data:`CSV_COLUMNS`, the segment column
    ``index:kind``. The controls are the plan's interpolant at the node, as the replay flies it
    (:func:`esail_opt.nav.controls.throttle_cone_clock`: throttle, cone and clock angles; empty
    angles on a coast). The tether voltage is not a plan quantity (it is the navigation's answer to
    the wind flown), so it is not here. With ``source`` (the plan's file), a ``path`` naming that
    file is refused.
    """
    from esail_opt.nav.controls import controls_at, throttle_cone_clock

    _refuse_source(path, source)
    t, x = plan.nominal()
    segments = [_segment_index(plan, ti) for ti in t]
    u, _ = controls_at(plan, np.clip(t, 0.0, plan.t_end_s))
    on = np.array([plan.segments[k].kind == "thrust" for k in segments])  # a switching node: the arc it starts
    throttle, cone, clock = throttle_cone_clock(plan, u, on)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for i in range(t.size):
        seg = segments[i]
        angles = ["" if not math.isfinite(a) else repr(float(a)) for a in (cone[i], clock[i])]
        w.writerow(
            [
                repr(float(t[i])),
                repr(float(t[i] / DAY_S)),
                f"{seg}:{plan.segments[seg].kind}",
                *(repr(float(v)) for v in x[:, i]),
                repr(float(throttle[i])),
                *angles,
            ]
        )
    return write_text_atomic(path, buf.getvalue())


def read_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and states (6, n) of a CSV export."""
    path = Path(path)
    with path.open() as fh:
        rows = list(csv.reader(fh))
    if not rows or tuple(rows[0]) != CSV_COLUMNS:
        raise PlanError(f"{path}: header {rows[0] if rows else []} is not the esail_opt CSV header {list(CSV_COLUMNS)}")
    try:
        t = np.array([float(r[0]) for r in rows[1:]])
        x = np.array([[float(v) for v in r[3:9]] for r in rows[1:]]).T
    except (ValueError, IndexError) as exc:
        raise PlanError(f"{path}: malformed row ({exc})") from exc
    if np.any(~np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise PlanError(f"{path}: column 'time_s' must be finite and non-decreasing")
    return t, x


# --- CCSDS OEM ------------------------------------------------------------------------------------------


def _require_oem() -> None:
    try:
        import oem  # noqa: F401
    except ImportError as exc:
        from esail_opt.errors import EsailError

        raise EsailError("CCSDS OEM files need the 'oem' package: pip install 'esail_opt[oem]'") from exc


def export_oem(
    plan: NavigationPlan, path: str | Path, object_name: str = "ESAIL", source: str | Path | None = None
) -> Path:
    """The nominal trajectory as a CCSDS OEM 2.0 (KVN) message, one segment per plan segment.

    Written with the ``oem`` library; frame ECLIPJ2000 centred on the Sun, TDB, km and km/s.
    Repeated node times at the segment boundaries start the next OEM segment. The library writes
    into a uniquely named temporary file beside ``path`` (removed whatever happens), and the text
    is then renamed over ``path`` atomically, so concurrent exports to one target do not race.
    ``OBJECT_NAME`` and ``OBJECT_ID`` (the plan's problem name) pass through :func:`safe_name`, so
    no name can add keys or lines to the header. With ``source`` (the plan's file), a ``path``
    naming that file is refused.
    """
    import warnings

    _refuse_source(path, source)
    _require_oem()
    from astropy.time import Time
    from oem import OrbitEphemerisMessage
    from oem.components import EphemerisSegment, HeaderSection, MetaDataSection

    t, x = plan.nominal()
    header = HeaderSection({"CCSDS_OEM_VERS": "2.0", "CREATION_DATE": Time.now().isot, "ORIGINATOR": "esail_opt"})
    oem_segments = []
    for seg in plan.segments:
        mask = (t >= seg.t_start_s * (1 - 1e-15)) & (t <= seg.t_end_s * (1 + 1e-15))
        idx = np.flatnonzero(mask)  # a boundary node opens the next OEM segment too
        if idx.size < 2:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            epochs = tuple(Time(plan.epoch_jd, t[j] / DAY_S, format="jd", scale="tdb") for j in idx)
        meta = MetaDataSection(
            {
                "OBJECT_NAME": safe_name(object_name, "ESAIL"),
                "OBJECT_ID": safe_name(plan.problem),
                "CENTER_NAME": "SUN",
                "REF_FRAME": "ECLIPJ2000",
                "TIME_SYSTEM": "TDB",
                "START_TIME": epochs[0].isot,
                "STOP_TIME": epochs[-1].isot,
            }
        )
        cols = tuple(tuple(float(v) / 1e3 for v in x[r, idx]) for r in range(6))
        oem_segments.append(EphemerisSegment(meta, (epochs, *cols)))
    if not oem_segments:
        raise PlanError(f"{path}: the plan has no segment with two nominal nodes or more; an OEM needs states to list")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, build = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".oem-build", dir=path.parent)
    os.close(fd)
    try:
        try:
            message = OrbitEphemerisMessage(header, oem_segments)
            message.save_as(build, file_format="kvn")
        except (ValueError, TypeError, KeyError, IndexError) as exc:  # the library's refusals of odd inputs
            raise PlanError(
                f"{path}: the oem library refused the plan's nominal states "
                f"(fields 'nominal_times_s', 'nominal_states'): {exc}"
            ) from exc
        text = Path(build).read_text(encoding="utf-8")
    finally:
        if os.path.exists(build):
            os.unlink(build)
    return write_text_atomic(path, text)


def read_oem(path: str | Path, epoch_jd: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s after ``epoch_jd``) and states (6, n; m, m/s) of an OEM file, through the oem library."""
    _require_oem()
    from oem import OrbitEphemerisMessage

    try:
        message = OrbitEphemerisMessage.open(path)
    except Exception as exc:  # the library raises several types on malformed input
        raise PlanError(f"{path}: not a readable CCSDS OEM ({exc})") from exc
    ts, xs = [], []
    for seg in message.segments:
        for st in seg.states:
            ts.append((st.epoch.jd1 - epoch_jd + st.epoch.jd2) * DAY_S)
            xs.append(np.concatenate([np.asarray(st.position) * 1e3, np.asarray(st.velocity) * 1e3]))
    if not ts or not all(math.isfinite(v) for v in ts):
        raise PlanError(f"{path}: no finite states")
    return np.array(ts), np.array(xs).T
