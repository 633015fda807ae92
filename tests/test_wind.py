"""Solar wind: OMNI2 reader on real data, gap handling, corrupt files, the calibrated synthetic wind."""

import numpy as np
import pytest

from esail_opt.errors import DataError
from esail_opt.wind.omni import omni_dir, read_omni
from esail_opt.wind.statistics import autocorrelation, e_folding_hours, wind_statistics
from esail_opt.wind.synthetic import SyntheticWind, nominal_wind

OMNI = omni_dir()
needs_omni = pytest.mark.skipif(OMNI is None, reason="set ESAIL_OMNI_DIR to the OMNI2 data folder (CI does)")


@pytest.fixture(scope="module")
def omni_record():
    return read_omni(OMNI)


@needs_omni
def test_reader_handles_all_20_years(omni_record):
    assert len(omni_record) == 175_320  # 1999-2018, hourly (REFERENCE / omni README)
    assert omni_record.start.year == 1999
    assert np.all(np.diff(omni_record.hours) == 1.0)
    assert 0.98 < omni_record.complete.mean() < 1.0


@needs_omni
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


@needs_omni
def test_gaps_are_stacked_or_bridged(omni_record):
    stacked = omni_record.stacked()
    assert len(stacked) == int(omni_record.complete.sum())
    assert np.all(np.isfinite(stacked.density_m3)) and np.all(np.isfinite(stacked.speed_m_s))
    bridged = omni_record.bridged()
    assert len(bridged) == len(omni_record) and np.all(np.isfinite(bridged.density_m3))
    ok = omni_record.complete
    np.testing.assert_array_equal(bridged.speed_m_s[ok], omni_record.speed_m_s[ok])


@needs_omni
def test_synthetic_wind_matches_the_omni_record_within_10_percent(omni_record, capsys):
    observed = wind_statistics(omni_record)
    synthetic = wind_statistics(SyntheticWind.calibrate(omni_record).sample(len(omni_record), seed=1))
    keys = ["speed_mean_km_s", "density_mean_cm3", "log_speed_std", "log_density_std", "speed_std_km_s",
            "corr_log_speed_log_density", "speed_efold_hours", "log_density_efold_hours", "speed_acf_27d", "log_density_acf_27d"]
    with capsys.disabled():
        print(f"\n{'statistic':30s} {'OMNI':>10s} {'synthetic':>10s}")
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
