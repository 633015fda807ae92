"""Progress where a terminal is not: plain lines every few seconds, nothing for a short run."""

import io

from esail_opt.nav.parallel import PlainProgress, run_chunks


def test_plain_progress_counts_units_and_ends_with_the_total():
    out = io.StringIO()
    bar = PlainProgress(18, "sweep points", "point", stream=out, interval_s=0.0)
    for n in (10, 8):
        bar.update(n)
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("esail-opt: sweep points 10/18 point (56 %)")
    assert lines[-1].startswith("esail-opt: sweep points 18/18 point (100 %)")


def test_a_run_shorter_than_the_interval_prints_nothing():
    out = io.StringIO()
    bar = PlainProgress(4, "ensemble", "spacecraft", stream=out, interval_s=3600.0)
    bar.update(4)
    bar.close()
    assert out.getvalue() == ""


def test_run_chunks_reports_the_weight_of_each_task(capsys):
    results = {}
    run_chunks(
        lambda x: x * 2,
        [(i, (i,)) for i in range(3)],
        results.__setitem__,
        workers=1,
        progress=True,
        desc="ensemble",
        sizes={0: 5, 1: 5, 2: 2},
        unit="spacecraft",
    )
    assert results == {0: 0, 1: 2, 2: 4}
    assert capsys.readouterr().err == ""  # under a second: no line (pytest's stderr is not a terminal)
