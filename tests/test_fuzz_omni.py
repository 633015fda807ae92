"""Fuzzing the OMNI2 reader: a small valid file, randomly corrupted, gives a valid record or a DataError.

Every corrupted input must end in one of two ways: a :class:`WindRecord` whose values are finite and
positive where they are not NaN, or a :class:`DataError`; never another exception and never a hang.
The inputs are deterministic (``derandomize=True``); the count of inputs and how they ended is printed
(shown with ``pytest -s``).
"""

import collections
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from esail_opt.errors import DataError
from esail_opt.wind.omni import WindRecord, read_omni

# NASA's record, (count, kind, width, decimals) from omni2_format.txt: 327 characters
_FORMAT = [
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
WIDTHS = [(k, w, d) for n, k, w, d in _FORMAT for _ in range(n)]
STARTS = np.concatenate([[0], np.cumsum([w for _, w, _ in WIDTHS])]).tolist()
READ = {0: "year", 1: "doy", 2: "hour", 22: "temperature", 23: "density", 24: "speed"}
NEAR_FILL = {
    22: ["9999999.", "9950000.", "9899999."],
    23: ["999.9", "999.8", "990.0", "989.9"],
    24: ["9999.", "9998.", "9900.", "9899."],
}
OUT_OF_RANGE = {
    0: ["1900", "2200", "  -1"],
    1: [" 367", "   0", " 366", " -12"],
    2: [" 24", " -1", " 99"],
    22: ["     -10.", "       0."],
    23: [" 600.0", "   0.0", "  -1.0"],
    24: ["    2.", " 3500.", " -400."],
}


def record(i: int) -> str:
    values = {0: 2001, 1: 1 + i // 24, 2: i % 24, 22: 60000.0 + 500 * i, 23: 3.0 + 0.1 * (i % 9), 24: 350.0 + 2 * i}
    out = []
    for j, (kind, w, d) in enumerate(WIDTHS):
        v = values.get(j)
        if v is None:
            text = " " + "9" * (w - 1 - (d + 1 if kind == "F" else 0)) + ("." + "9" * d if kind == "F" else "")
        else:
            text = f"{int(v):{w}d}" if kind == "I" else f"{v:{w}.{d}f}" + ("." if d == 0 else "")
        out.append(text.rjust(w)[-w:])
    line = "".join(out)
    assert len(line) == 327
    return line


VALID = [record(i) for i in range(48)]


@st.composite
def corruption(draw):
    """(description, file bytes): the valid 48-hour file after one to three random corruptions."""
    lines = list(VALID)
    kinds = []
    whole = draw(st.sampled_from(["lines"] * 8 + ["empty", "binary", "non-utf8"]))
    if whole == "empty":
        return "empty", b""
    if whole == "binary":
        return "binary", draw(st.binary(min_size=1, max_size=2000))
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(
            st.sampled_from(
                [
                    "truncate",
                    "extend",
                    "delete column",
                    "duplicate column",
                    "random bytes",
                    "random digits",
                    "near fill",
                    "out of range",
                    "swap lines",
                    "delete line",
                    "duplicate line",
                    "non-utf8",
                ]
            )
        )
        kinds.append(kind)
        k = draw(st.integers(0, len(lines) - 1))
        line = lines[k]
        if not line and kind not in ("swap lines", "delete line", "duplicate line"):
            kind = "extend"
        if kind == "truncate":
            lines[k] = line[: draw(st.integers(0, len(line) - 1))]
        elif kind == "extend":
            lines[k] = line + draw(st.text(st.sampled_from(" 0123456789.-"), min_size=1, max_size=12))
        elif kind in ("delete column", "duplicate column"):
            j = draw(st.integers(0, len(WIDTHS) - 1))
            a, b = STARTS[j], STARTS[j + 1]
            lines[k] = line[:a] + line[b:] if kind == "delete column" else line[:b] + line[a:b] + line[b:]
        elif kind in ("random bytes", "random digits"):
            pos = draw(st.integers(0, max(0, len(line) - 1)))
            alphabet = (
                st.characters(min_codepoint=0, max_codepoint=0x2FF)
                if kind == "random bytes"
                else st.sampled_from("0123456789 .-+")
            )
            new = draw(st.text(alphabet, min_size=1, max_size=6))
            lines[k] = line[:pos] + new + line[pos + len(new) :]
        elif kind in ("near fill", "out of range"):
            j = draw(st.sampled_from(sorted(NEAR_FILL if kind == "near fill" else OUT_OF_RANGE)))
            text = draw(st.sampled_from((NEAR_FILL if kind == "near fill" else OUT_OF_RANGE)[j]))
            a, b = STARTS[j], STARTS[j + 1]
            lines[k] = line[:a] + text.rjust(b - a) + line[b:]
        elif kind == "swap lines":
            m = draw(st.integers(0, len(lines) - 1))
            lines[k], lines[m] = lines[m], lines[k]
        elif kind == "delete line" and len(lines) > 1:
            del lines[k]
        elif kind == "duplicate line":
            lines.insert(k, line)
    data = ("\n".join(lines) + "\n").encode("utf-8", errors="surrogatepass")
    if "non-utf8" in kinds or whole == "non-utf8":
        pos = draw(st.integers(0, len(data) - 1))
        data = data[:pos] + draw(st.sampled_from([b"\xff", b"\xc3\x28", b"\x80\x80", b"\xe9"])) + data[pos:]
        kinds.append("non-utf8")
    return "+".join(sorted(set(kinds))), data


OUTCOMES: collections.Counter = collections.Counter()
EXAMPLES = 300


def check_record(r: WindRecord) -> None:
    assert isinstance(r, WindRecord) and len(r) >= 1
    for a in (r.density_m3, r.speed_m_s, r.temperature_k):
        ok = ~np.isnan(a)
        assert np.all(np.isfinite(a[ok])) and np.all(a[ok] > 0)
    assert np.all(np.diff(r.hours) > 0) and r.hours[0] == 0
    s = r.stacked()  # a record that reads also stacks
    assert len(s) >= 1 and np.all(np.isfinite(s.speed_m_s)) and np.all(np.isfinite(s.density_m3))
    assert np.all(s.speed_m_s >= 50e3) and np.all(s.speed_m_s <= 3000e3) and np.all(s.density_m3 <= 500e6)


@settings(
    derandomize=True,
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(case=corruption())
def test_corrupted_files_give_a_valid_record_or_a_data_error(tmp_path, case):
    kinds, data = case
    f = tmp_path / "omni2_2001.dat"
    f.write_bytes(data)
    try:
        r = read_omni(f)
    except DataError as exc:
        assert str(f) in str(exc)  # every message names the file
        outcome = "DataError"
    else:
        check_record(r)
        outcome = "valid"
    OUTCOMES[outcome] += 1
    for kind in kinds.split("+"):
        OUTCOMES[kind, outcome] += 1


def test_the_valid_file_reads(tmp_path):
    f = tmp_path / "omni2_2001.dat"
    f.write_text("\n".join(VALID) + "\n")
    r = read_omni(f)
    assert len(r) == 48 and math.isclose(r.speed_m_s[0], 350e3)


def test_report_fuzz_outcomes():
    """Print how the fuzzed inputs ended (run after the fuzz test, in file order)."""
    if not OUTCOMES:
        pytest.skip("the fuzz test did not run")
    total = OUTCOMES["valid"] + OUTCOMES["DataError"]
    print(
        f"\nOMNI2 fuzz: {total} inputs tried: {OUTCOMES['valid']} valid WindRecord, {OUTCOMES['DataError']} "
        "DataError, 0 other exceptions"
    )
    print(f"  {'corruption (in how many inputs)':34s} {'valid':>6s} {'DataError':>10s}")
    for kind in sorted({k[0] for k in OUTCOMES if isinstance(k, tuple)}):
        print(f"  {kind:34s} {OUTCOMES[kind, 'valid']:6d} {OUTCOMES[kind, 'DataError']:10d}")
    assert total >= 100
