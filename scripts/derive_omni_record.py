"""Derive the compact OMNI2 record shipped as ``esail_opt/data/omni2_1999_2018.npz`` (and its provenance).

Reads NASA/GSFC OMNI2 hourly files (``omni2_YYYY.dat``) with esail_opt's own reader, checks that the
hours are contiguous from January 1 of the first year, and stores the flow speed (km/s), the proton
density (0.1 cm^-3) and the proton temperature (K) as the exact integers the files print, the missing
values (fill, or not positive) as the maximum of each array's dtype. The ``.npz`` is written
deterministically (entries in a fixed order, timestamps 1980-01-01, deflate level 9), so running the
script again on the same files gives a byte-identical file (with the same zlib). A JSON provenance
file is written beside it (same name, ``.json``), with the SHA256 of every source file (checked
against ``SHA256SUMS`` when one is found) and of the ``.npz``.

Usage::

    python scripts/derive_omni_record.py /work/shared/omni/data esail_opt/data/omni2_1999_2018.npz

Then set ``EMBEDDED_SHA256`` in ``esail_opt/wind/omni.py`` to the printed checksum if it changed.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import sys
import zipfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's esail_opt, not an installed one

from esail_opt.errors import DataError  # noqa: E402
from esail_opt.wind.omni import EMBEDDED_ARRAYS, MISSING, read_omni_counts  # noqa: E402

ZIP_DATE_TIME = (1980, 1, 1, 0, 0, 0)
COMPRESS_LEVEL = 9


def sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read_sums(path: Path) -> dict[str, str]:
    """File name -> SHA256 from a ``sha256sum``-style list."""
    sums = {}
    for line in path.read_text().splitlines():
        if line.strip():
            digest, name = line.split(maxsplit=1)
            sums[name.lstrip("*").strip()] = digest.lower()
    return sums


def pack(counts: np.ndarray, dtype) -> np.ndarray:
    """int64 counts (MISSING where missing) as ``dtype``, missing as the dtype's maximum."""
    top = np.iinfo(dtype).max
    ok = counts != MISSING
    if np.any(counts[ok] < 0) or np.any(counts[ok] >= top):
        raise DataError(f"values outside 0..{top - 1}: cannot store them as {np.dtype(dtype)}")
    out = counts.astype(dtype)
    out[~ok] = top
    return out


def write_npz_deterministic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """An ``np.load``-able .npz whose bytes depend only on ``arrays`` (fixed order, timestamps, compression)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        for name, a in arrays.items():
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(a, order="C"), allow_pickle=False)
            info = zipfile.ZipInfo(name + ".npy", date_time=ZIP_DATE_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            info.external_attr = 0o644 << 16
            zf.writestr(info, member.getvalue(), compress_type=zipfile.ZIP_DEFLATED, compresslevel=COMPRESS_LEVEL)
    path.write_bytes(buf.getvalue())


def derive(input_dir: Path, output: Path, sums_file: Path | None) -> dict:
    """Write the record and its provenance; return the provenance."""
    c = read_omni_counts(input_dir)
    n = c.hours.size
    if c.start.month != 1 or c.start.day != 1 or c.start.hour != 0:
        raise DataError(f"{input_dir}: first record at {c.start:%Y-%m-%dT%H}; expected January 1, hour 0")
    if not np.array_equal(c.hours, np.arange(n, dtype=float)):
        gap = int(np.flatnonzero(np.diff(c.hours) != 1.0)[0])
        raise DataError(
            f"{input_dir}: hours not contiguous after hour {c.hours[gap]:.0f} "
            f"(next {c.hours[gap + 1]:.0f}); the record stores only its start"
        )
    years = sorted({int(f.name[6:10]) for f in c.files})
    expected = read_sums(sums_file) if sums_file is not None else {}
    source_sums = {}
    for f in c.files:
        digest = sha256_file(f)
        if f.name in expected and expected[f.name] != digest:
            raise DataError(f"{f}: sha256 {digest}, expected {expected[f.name]} from {sums_file}")
        source_sums[f.name] = digest
    arrays = {"start": np.array(c.start.isoformat())}
    for name, (field, dtype) in EMBEDDED_ARRAYS.items():
        arrays[name] = pack(c.counts[field], dtype)
    output.parent.mkdir(parents=True, exist_ok=True)
    write_npz_deterministic(output, arrays)
    present = {field: float(np.mean(c.counts[field] != MISSING)) for field in ("speed", "density", "temperature")}
    provenance = {
        "file": output.name,
        "sha256": sha256_file(output),
        "source": "NASA/GSFC OMNI2 hourly merged solar wind at 1 AU (low_res_omni, omni2_YYYY.dat), "
        "from NASA's Space Physics Data Facility (SPDF, https://spdf.gsfc.nasa.gov/pub/data/omni/"
        "low_res_omni/) / OMNIWeb (https://omniweb.gsfc.nasa.gov/)",
        "years": [years[0], years[-1]],
        "start": c.start.isoformat(),
        "hours": n,
        "cadence": "hourly, contiguous from start (hour i is start + i hours, the start of its averaging hour)",
        "arrays": {
            "start": "ISO 8601 string of the first hour",
            "speed_km_s": "uint16, flow speed in km/s (OMNI2 word 25, bytes 129-135, F6.0, fill 9999.)",
            "density_0p1_cm3": "uint16, proton density in 0.1 cm^-3 (OMNI2 word 24, bytes 123-129, F6.1, fill 999.9)",
            "temperature_k": "uint32, proton temperature in K (OMNI2 word 23, bytes 114-123, F9.0, fill 9999999.)",
        },
        "missing": "a value at or above its fill, or not positive, is stored as the dtype's maximum "
        "(65535 for uint16, 4294967295 for uint32); the values are otherwise exactly as printed",
        "fraction_present": present,
        "derivation": "scripts/derive_omni_record.py (deterministic zip: timestamps 1980-01-01, deflate level 9)",
        "source_files_sha256": source_sums,
        "source_sha256_checked_against": sums_file.name if sums_file is not None else None,
    }
    output.with_suffix(".json").write_text(json.dumps(provenance, indent=2) + "\n")
    return provenance


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("input", type=Path, help="folder of OMNI2 hourly files omni2_YYYY.dat")
    parser.add_argument("output", type=Path, help="the .npz to write (the provenance .json goes beside it)")
    parser.add_argument(
        "--sums",
        type=Path,
        help="SHA256SUMS of the source files (default: SHA256SUMS in the input folder or its parent, if there is one)",
    )
    args = parser.parse_args(argv)
    sums = args.sums
    if sums is None:
        sums = next((p for p in (args.input / "SHA256SUMS", args.input.parent / "SHA256SUMS") if p.is_file()), None)
    try:
        prov = derive(args.input, args.output, sums)
    except DataError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.output}: {prov['hours']} hours from {prov['start']}, sha256 {prov['sha256']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
