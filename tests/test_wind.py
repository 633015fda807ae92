"""Solar wind: the embedded OMNI2 record, the OMNI2 reader on real data, gap handling, corrupt files, the
calibrated synthetic wind."""

import hashlib
import json
import shutil
import subprocess
import sys
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from esail_opt.errors import DataError
from esail_opt.wind.omni import EMBEDDED_SHA256, embedded_omni, embedded_omni_path, omni_dir, read_omni
from esail_opt.wind.statistics import autocorrelation, e_folding_hours, wind_statistics
from esail_opt.wind.synthetic import SyntheticWind, nominal_wind

OMNI = omni_dir()
needs_omni = pytest.mark.skipif(OMNI is None, reason="set ESAIL_OMNI_DIR to the OMNI2 data folder (CI does)")


ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def omni_record():
    """The OMNI2 1999-2018 record shipped with esail_opt (identical to the files' record, see below)."""
    return embedded_omni()


@pytest.fixture(scope="module")
def files_record():
    return read_omni(OMNI)


def test_embedded_record_has_all_20_years(omni_record):
    assert len(omni_record) == 175_320  # 1999-2018, hourly (docs/readings.md; the omni README)
    assert omni_record.start == datetime(1999, 1, 1)
    assert np.all(np.diff(omni_record.hours) == 1.0)
    assert 0.98 < omni_record.complete.mean() < 1.0
    assert np.isfinite(omni_record.speed_m_s).mean() == pytest.approx(0.999, abs=5e-4)  # omni README: 99.9 %
    assert np.isfinite(omni_record.density_m3).mean() == pytest.approx(0.990, abs=5e-4)  # 99.0 %
    assert omni_record.source == "OMNI2 1999-2018 (embedded)"
    stacked = embedded_omni(gaps="stack")
    assert len(stacked) == int(omni_record.complete.sum()) and "embedded" in stacked.source


def test_embedded_provenance_matches_the_file():
    path = embedded_omni_path()
    prov = json.loads((path.parent / "omni2_1999_2018.json").read_text())
    assert prov["sha256"] == EMBEDDED_SHA256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert prov["years"] == [1999, 2018] and prov["hours"] == 175_320
    assert sorted(prov["source_files_sha256"]) == [f"omni2_{y}.dat" for y in range(1999, 2019)]
    assert path.stat().st_size < 3_000_000


def test_tampered_or_missing_embedded_file_is_refused(tmp_path):
    copy = tmp_path / "omni2_1999_2018.npz"
    shutil.copyfile(embedded_omni_path(), copy)
    assert len(embedded_omni(path=copy)) == 175_320  # an exact copy loads
    data = bytearray(copy.read_bytes())
    data[len(data) // 2] ^= 0x01
    copy.write_bytes(bytes(data))
    actual = hashlib.sha256(bytes(data)).hexdigest()
    with pytest.raises(
        DataError,
        match=rf"omni2_1999_2018\.npz: checksum mismatch, sha256 {actual}, "
        rf"expected {EMBEDDED_SHA256}",
    ):
        embedded_omni(path=copy)
    with pytest.raises(DataError, match=rf"gone\.npz: the embedded OMNI2 record is missing .*{EMBEDDED_SHA256}"):
        embedded_omni(path=tmp_path / "gone.npz")


@needs_omni
def test_embedded_record_equals_the_files_record(omni_record, files_record):
    assert omni_record.start == files_record.start
    for name in ("hours", "density_m3", "speed_m_s", "temperature_k"):
        a, b = getattr(omni_record, name), getattr(files_record, name)
        assert np.array_equal(np.isnan(a), np.isnan(b)), name
        assert np.array_equal(a, b, equal_nan=True), name
        assert a.tobytes() == b.tobytes(), name  # bit for bit
    a, b = embedded_omni(gaps="stack"), read_omni(OMNI, gaps="stack")
    assert np.array_equal(a.density_m3, b.density_m3) and np.array_equal(a.speed_m_s, b.speed_m_s)


@needs_omni
def test_derivation_script_reproduces_the_shipped_file(tmp_path):
    out = tmp_path / "omni2_1999_2018.npz"
    run = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "derive_omni_record.py"), str(OMNI), str(out)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert hashlib.sha256(out.read_bytes()).hexdigest() == EMBEDDED_SHA256
    shipped = embedded_omni_path().parent / "omni2_1999_2018.json"
    assert out.with_suffix(".json").read_bytes() == shipped.read_bytes()


def test_omni_statistics_match_the_reference_facts(omni_record):
    # docs/readings.md: speed mean 434.8, median 412 km/s; density mean 6.05, median 4.70 cm^-3;
    # corr(ln V, ln N) about -0.49; e-folding about 57 h (speed) and 27 h (ln density).
    s = wind_statistics(omni_record)
    assert s["speed_mean_km_s"] == pytest.approx(434.8, abs=0.5)
    assert s["speed_median_km_s"] == pytest.approx(412.0, abs=1.0)
    assert s["density_mean_cm3"] == pytest.approx(6.05, abs=0.02)
    assert s["density_median_cm3"] == pytest.approx(4.70, abs=0.02)
    assert s["corr_log_speed_log_density"] == pytest.approx(-0.49, abs=0.01)
    assert s["speed_efold_hours"] == pytest.approx(57.0, rel=0.05)
    assert s["log_density_efold_hours"] == pytest.approx(27.0, rel=0.05)
    assert s["speed_acf_27d"] > 0.3  # the 27-day recurrence is visible


def test_gaps_are_stacked_or_bridged(omni_record):
    stacked = omni_record.stacked()
    assert len(stacked) == int(omni_record.complete.sum())
    assert np.all(np.isfinite(stacked.density_m3)) and np.all(np.isfinite(stacked.speed_m_s))
    bridged = omni_record.bridged()
    assert len(bridged) == len(omni_record) and np.all(np.isfinite(bridged.density_m3))
    ok = omni_record.complete
    np.testing.assert_array_equal(bridged.speed_m_s[ok], omni_record.speed_m_s[ok])


def test_synthetic_wind_matches_the_omni_record_within_10_percent(omni_record):
    observed = wind_statistics(omni_record)
    synthetic = wind_statistics(SyntheticWind.calibrate(omni_record).sample(len(omni_record), seed=1))
    keys = [
        "speed_mean_km_s",
        "density_mean_cm3",
        "log_speed_std",
        "log_density_std",
        "speed_std_km_s",
        "corr_log_speed_log_density",
        "speed_efold_hours",
        "log_density_efold_hours",
        "speed_acf_27d",
        "log_density_acf_27d",
    ]
    print(f"\n{'statistic':30s} {'OMNI':>10s} {'synthetic':>10s}")  # shown with pytest -s or -rP
    for k in keys + ["density_std_cm3"]:
        print(f"{k:30s} {observed[k]:10.4f} {synthetic[k]:10.4f}")
    for k in keys:
        assert synthetic[k] == pytest.approx(observed[k], rel=0.10), k


def test_synthetic_wind_is_seeded_and_reproducible():
    a = SyntheticWind().sample(5000, seed=42)
    b = SyntheticWind().sample(5000, seed=42)
    c = SyntheticWind().sample(5000, seed=43)
    np.testing.assert_array_equal(a.speed_m_s, b.speed_m_s)
    assert not np.array_equal(a.speed_m_s, c.speed_m_s)


def test_synthetic_defaults_give_their_own_memory_and_recurrence():
    w = SyntheticWind()
    s = wind_statistics(w.sample(400_000, seed=7))
    assert s["speed_efold_hours"] == pytest.approx(w.speed_efold_hours, rel=0.1)
    assert s["speed_acf_27d"] == pytest.approx(w.speed_recurrence, abs=0.05)
    assert s["corr_log_speed_log_density"] == pytest.approx(w.correlation, abs=0.03)


def test_e_folding_of_an_ar1_series():
    rng = np.random.default_rng(0)
    phi = np.exp(-1.0 / 30.0)
    x = np.zeros(200_000)
    e = rng.standard_normal(x.size)
    for i in range(1, x.size):
        x[i] = phi * x[i - 1] + e[i]
    assert e_folding_hours(autocorrelation(x, 200)) == pytest.approx(30.0, rel=0.05)


def test_corrupt_and_missing_files_raise_data_error(tmp_path):
    bad = tmp_path / "omni2_2001.dat"
    bad.write_text("1999   1  0 2258 garbage\n")
    with pytest.raises(DataError, match=r"omni2_2001\.dat: line 1 has \d+ characters"):
        read_omni(bad)
    good_line = "1999   1  0" + " " * 112 + "   5.3  409." + " " * 192
    bad.write_text(good_line + "\n" + "1999   1 xx" + good_line[11:] + "\n")
    with pytest.raises(DataError, match=r"line 2 is not an OMNI2 record"):
        read_omni(bad)
    with pytest.raises(DataError, match="no omni2_"):
        read_omni(tmp_path / "empty") if (tmp_path / "empty").mkdir() is None else None
    with pytest.raises(DataError, match="not found"):
        read_omni(tmp_path / "omni2_1900.dat")
    with pytest.raises(DataError, match=r"nowhere: folder does not exist; expected a folder of .*omni2_YYYY\.dat"):
        read_omni(tmp_path / "nowhere")


def test_fill_values_are_missing(tmp_path):
    line = "1999   1  0" + " " * 112 + " 999.9 9999." + " " * 192
    ok = "1999   1  1" + " " * 112 + "   5.3  409." + " " * 192
    f = tmp_path / "omni2_1999.dat"
    f.write_text(line + "\n" + ok + "\n")
    r = read_omni(f)
    assert np.isnan(r.density_m3[0]) and np.isnan(r.speed_m_s[0])
    assert r.density_m3[1] == pytest.approx(5.3e6) and r.speed_m_s[1] == pytest.approx(409e3)
    assert len(r.stacked()) == 1


def test_nominal_wind_is_constant():
    w = nominal_wind(10)
    assert np.all(w.density_m3 == 3.4e6) and np.all(w.speed_m_s == 421e3)


# --- the strict reader, rule by rule (records synthesized with NASA's widths, or real lines when
# $ESAIL_OMNI_DIR is set) ---------------------------------------------------------------------------

# the OMNI2 record, (count, kind, width, decimals): NASA's Fortran format, omni2_format.txt
_OMNI_FORMAT = [
    (2, "I", 4, 0),
    (1, "I", 3, 0),
    (1, "I", 5, 0),
    (2, "I", 3, 0),
    (2, "I", 4, 0),
    (14, "F", 6, 1),
    (1, "F", 9, 0),
    (1, "F", 6, 1),
    (1, "F", 6, 0),
    (2, "F", 6, 1),
    (1, "F", 6, 3),
    (1, "F", 6, 2),
    (1, "F", 9, 0),
    (1, "F", 6, 1),
    (1, "F", 6, 0),
    (2, "F", 6, 1),
    (1, "F", 6, 3),
    (2, "F", 7, 2),
    (1, "F", 6, 1),
    (1, "I", 3, 0),
    (1, "I", 4, 0),
    (1, "I", 6, 0),
    (1, "I", 5, 0),
    (1, "F", 10, 2),
    (5, "F", 9, 2),
    (1, "I", 3, 0),
    (1, "I", 4, 0),
    (2, "F", 6, 1),
    (2, "I", 6, 0),
    (1, "F", 5, 1),
]


def omni_line(
    year: int, doy: int, hour: int, temperature: float = 80000.0, density: float = 5.3, speed: float = 409.0
) -> str:
    """One 327-character OMNI2 record: the given time and values, every other field at its fill (all nines)."""
    widths = [(k, w, d) for n, k, w, d in _OMNI_FORMAT for _ in range(n)]
    values = {0: year, 1: doy, 2: hour, 22: temperature, 23: density, 24: speed}
    out = []
    for i, (kind, w, d) in enumerate(widths):
        if i in values:
            v = values[i]
            out.append(f"{int(v):{w}d}" if kind == "I" else f"{v:{w}.{d}f}" + ("." if d == 0 else ""))
        else:
            nines = "9" * (w - 1 - (d + 1 if kind == "F" else 0))
            out.append((f" {nines}." + "9" * d).rjust(w) if kind == "F" else f" {nines}".rjust(w))
    line = "".join(o[-w:] if len(o) > w else o for o, (_, w, _) in zip(out, widths))
    assert len(line) == 327, len(line)
    return line


def omni_lines(n: int = 48, year: int = 2000) -> list[str]:
    """``n`` hourly records from January 1 of ``year``: real ones from omni2_2000.dat when available."""
    if OMNI is not None and year == 2000 and (OMNI / "omni2_2000.dat").exists():
        with (OMNI / "omni2_2000.dat").open() as fh:
            return [next(fh).rstrip("\n") for _ in range(n)]
    return [omni_line(year, 1 + i // 24, i % 24, 80000.0 + 100 * i, 4.0 + 0.1 * (i % 7), 380.0 + i) for i in range(n)]


def write_omni(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n")
    return path


def test_synthesized_record_reads_back():
    lines = omni_lines(48, 1999)
    assert lines[0][:11] == "1999   1  0" and lines[0][114:135] == "   80000.   4.0  380."


def test_valid_file_reads(tmp_path):
    r = read_omni(write_omni(tmp_path / "omni2_2000.dat", omni_lines()))
    assert len(r) == 48 and r.start == datetime(2000, 1, 1) and np.all(np.diff(r.hours) == 1)
    assert np.all(r.speed_m_s > 0) and np.all(r.density_m3 > 0)


def test_windows_line_endings_are_read(tmp_path):
    f = tmp_path / "omni2_2000.dat"
    f.write_bytes(("\r\n".join(omni_lines()) + "\r\n").encode())
    assert len(read_omni(f)) == 48


@pytest.mark.parametrize("cut", [-6, 6])
def test_a_missing_or_added_column_is_refused_with_file_line_and_lengths(tmp_path, cut):
    lines = omni_lines()
    lines[5] = lines[5][:30] + lines[5][36:] if cut < 0 else lines[5][:30] + lines[5][30:36] * 2 + lines[5][36:]
    f = write_omni(tmp_path / "omni2_2000.dat", lines)
    n = 327 + cut
    with pytest.raises(DataError, match=rf"omni2_2000\.dat: line 6 has {n} characters; an OMNI2 record has 327"):
        read_omni(f)


@pytest.mark.parametrize(
    "field, a, b, text, message",
    [
        ("year", 0, 4, "2_00", r"line 3 is not an OMNI2 record: year '2_00' \(characters 1-4\) is not a Fortran I4"),
        ("hour", 8, 11, " 1a", r"line 3 is not an OMNI2 record: hour ' 1a' \(characters 9-11\) is not a Fortran I3"),
        ("speed", 129, 135, "   nan", r"speed '   nan' \(characters 130-135\) is not a Fortran F6.0 number"),
        ("speed", 129, 135, " 4.1e2", r"speed ' 4\.1e2' .* is not a Fortran F6\.0 number"),
        ("density", 123, 129, "  5.31", r"density '  5\.31' .* is not a Fortran F6\.1 number"),
        ("density", 123, 129, "      ", r"density '      ' .* is not a Fortran F6\.1 number"),
        ("speed", 129, 135, " \u0664\u0660\u0669.".encode("utf-8").decode("latin-1")[:6], r"not printable ASCII"),
    ],
)
def test_fields_must_be_numbers_of_their_fortran_format(tmp_path, field, a, b, text, message):
    lines = omni_lines()
    lines[2] = lines[2][:a] + text + lines[2][b:]
    f = tmp_path / "omni2_2000.dat"
    f.write_bytes(("\n".join(lines) + "\n").encode("latin-1"))
    with pytest.raises(DataError, match=message):
        read_omni(f)


@pytest.mark.parametrize(
    "time, message",
    [
        ((2000, 367, 0), r"line 1: day of year 367 out of range for 2000; allowed 1-366"),
        ((1999, 366, 0), r"line 1: day of year 366 out of range for 1999; allowed 1-365"),
        ((2000, 0, 0), r"day of year 0 out of range for 2000"),
        ((2000, 1, 24), r"line 1: hour 24 out of range; allowed 0-23"),
        ((1900, 1, 0), r"line 1: year 1900 out of range; allowed 1960-2100"),
    ],
)
def test_time_fields_must_be_in_range(tmp_path, time, message):
    f = write_omni(tmp_path / "omni2.dat", [omni_line(*time)] + omni_lines(3)[1:])
    with pytest.raises(DataError, match=message):
        read_omni(f)


def test_a_day_366_of_a_leap_year_is_read(tmp_path):
    r = read_omni(write_omni(tmp_path / "omni2_2000.dat", [omni_line(2000, 366, 23), omni_line(2000, 1, 0)]))
    assert r.hours[-1] == 365 * 24 + 23


def test_records_of_another_year_than_the_file_name_are_refused(tmp_path):
    f = write_omni(tmp_path / "omni2_2001.dat", omni_lines(4, 2001) + [omni_line(2002, 1, 0)])
    with pytest.raises(DataError, match=r"omni2_2001\.dat: line 5: year 2002, but the file is named for year 2001"):
        read_omni(f)


def test_near_fill_values_are_missing(tmp_path):
    lines = omni_lines(4, 1999)
    lines[0] = omni_line(1999, 1, 0, 9_950_000.0, 999.8, 9998.0)
    lines[1] = omni_line(1999, 1, 1, 9_999_999.0, 990.0, 9900.0)  # the threshold itself: 0.99 x fill
    r = read_omni(write_omni(tmp_path / "omni2_1999.dat", lines))
    assert (
        np.all(np.isnan(r.speed_m_s[:2]))
        and np.all(np.isnan(r.density_m3[:2]))
        and np.all(np.isnan(r.temperature_k[:2]))
    )
    assert np.all(np.isfinite(r.speed_m_s[2:])) and len(r.stacked()) == 2


@pytest.mark.parametrize(
    "values, message",
    [
        ({"speed": 3500.0}, r"speed 3500\. km/s is neither data nor fill; allowed 50-3000 km/s, or the fill 9999\."),
        ({"speed": 2.0}, r"speed 2\. km/s is neither data nor fill; allowed 50-3000"),
        ({"speed": -400.0}, r"speed -400\. km/s is neither data nor fill"),
        (
            {"density": 989.9},
            (
                r"density 989\.9 cm\^-3 is neither data nor fill; allowed 0\.1-500 cm\^-3, or the fill "
                r"999\.9 \(values >= 990\.0 cm\^-3 count as missing\)"
            ),
        ),
        ({"density": 0.0}, r"density 0\.0 cm\^-3 is neither data nor fill"),
        ({"density": -5.0}, r"density -5\.0 cm\^-3"),
        ({"temperature": -100.0}, r"temperature -100\. K is neither data nor fill"),
    ],
)
def test_impossible_values_that_are_not_fill_are_errors(tmp_path, values, message):
    lines = omni_lines(4, 1999)
    lines[1] = omni_line(1999, 1, 1, **values)
    with pytest.raises(DataError, match=r"omni2_1999\.dat: line 2: " + message):
        read_omni(write_omni(tmp_path / "omni2_1999.dat", lines))


@pytest.mark.parametrize("fill, what", [({"speed": 9999.0}, "speed"), ({"density": 999.9}, "density")])
def test_a_year_without_valid_speed_or_density_is_named(tmp_path, fill, what):
    write_omni(tmp_path / "omni2_1999.dat", omni_lines(4, 1999))
    write_omni(tmp_path / "omni2_2001.dat", [omni_line(2001, 1, h, **fill) for h in range(5)])
    with pytest.raises(
        DataError,
        match=rf"omni2_2001\.dat: year 2001 has no hour with a valid {what} "
        r"\(all 5 records are fill\)",
    ):
        read_omni(tmp_path)


def test_a_year_without_any_hour_of_both_is_named(tmp_path):
    f = write_omni(
        tmp_path / "omni2_2001.dat", [omni_line(2001, 1, 0, speed=9999.0), omni_line(2001, 1, 1, density=999.9)]
    )
    with pytest.raises(DataError, match=r"omni2_2001\.dat: year 2001 has no hour with a valid speed and density"):
        read_omni(f, gaps="stack")


def test_an_empty_record_cannot_be_stacked_or_bridged():
    from esail_opt.wind.omni import WindRecord

    nan = np.full(3, np.nan)
    rec = WindRecord(datetime(2000, 1, 1), np.arange(3.0), nan, np.full(3, 4e5), "empty test")
    with pytest.raises(DataError, match="wind record empty test: no hour with both density and speed"):
        rec.stacked()
    with pytest.raises(DataError, match="empty test: too few valid density_m3 values"):
        rec.bridged()


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", r"omni2_2000\.dat: no OMNI2 records \(empty file\)"),
        (b"\n  \n", r"no OMNI2 records"),
        (bytes(range(256)) * 4, r"omni2_2000\.dat: line 1, column 1: byte 0x00 is not printable ASCII"),
        ("2000   1  0 \u00e9t\u00e9".encode("latin-1"), r"line 1, column 13: byte 0xe9 is not printable ASCII"),
        ("2000   1  0 \u00e9t\u00e9".encode("utf-8"), r"line 1, column 13: byte 0xc3 is not printable ASCII"),
    ],
)
def test_empty_binary_and_non_ascii_files_are_refused(tmp_path, content, message):
    f = tmp_path / "omni2_2000.dat"
    f.write_bytes(content)
    with pytest.raises(DataError, match=message):
        read_omni(f)


def test_unreadable_entries_and_empty_lists_are_refused(tmp_path):
    (tmp_path / "omni2_2000.dat").mkdir()
    with pytest.raises(DataError, match=r"omni2_2000\.dat: cannot be read"):
        read_omni(tmp_path)
    with pytest.raises(DataError, match="no OMNI files given"):
        read_omni([])
    with pytest.raises(DataError, match=r"gaps = 'fill'; allowed: keep, stack, bridge"):
        read_omni(tmp_path, gaps="fill")
    with pytest.raises(ValueError):  # a DataError is also a ValueError, as before
        embedded_omni(gaps="fill")


def test_duplicate_hours_across_files_name_both_places(tmp_path):
    write_omni(tmp_path / "omni2_2000.dat", omni_lines(4))
    write_omni(tmp_path / "omni2_2000_copy.dat", omni_lines(4)[2:])
    with pytest.raises(
        DataError,
        match=r"omni2_2000\.dat: line 3 and .*omni2_2000_copy\.dat: line 1 are both "
        r"year 2000, day 1, hour 2; each hour must appear once",
    ):
        read_omni(tmp_path)
