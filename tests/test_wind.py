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
    assert len(omni_record) == 175_320  # 1999-2018, hourly (REFERENCE / omni README)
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
    with pytest.raises(DataError, match=rf"omni2_1999_2018\.npz: checksum mismatch, sha256 {actual}, "
                                        rf"expected {EMBEDDED_SHA256}"):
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
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "derive_omni_record.py"), str(OMNI), str(out)],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert hashlib.sha256(out.read_bytes()).hexdigest() == EMBEDDED_SHA256
    shipped = embedded_omni_path().parent / "omni2_1999_2018.json"
    assert out.with_suffix(".json").read_bytes() == shipped.read_bytes()


def test_omni_statistics_match_the_reference_facts(omni_record):
    # shared/REFERENCE.md: speed mean 434.8, median 412 km/s; density mean 6.05, median 4.70 cm^-3;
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
    keys = ["speed_mean_km_s", "density_mean_cm3", "log_speed_std", "log_density_std", "speed_std_km_s",
            "corr_log_speed_log_density", "speed_efold_hours", "log_density_efold_hours", "speed_acf_27d", "log_density_acf_27d"]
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
