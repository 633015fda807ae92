"""Execute every notebook in notebooks/ and check that no cell raises.

Each notebook runs in a fresh kernel started from *this* interpreter (the venv's python, via a
temporary kernelspec whose argv is ``sys.executable``), with ``MPLBACKEND=Agg`` and a temporary
working directory. A probe cell prepended in memory checks the kernel's ``sys.executable``. New
notebooks are picked up by the glob. The physics tour also publishes its key numbers as JSON in its
last cell; they are checked here against the values the papers print (or, where the papers are
inconsistent, the values of ``docs/readings.md``), in addition to the notebook's own asserts.
"""

from __future__ import annotations

import importlib.util
import json
import os
import sys
from pathlib import Path
from typing import Any

import pytest

# the notebook stack is looked up, not imported, when the tests are collected: importing nbformat
# builds its JSON-schema validators (seconds), which every pytest-xdist worker would pay for
NOTEBOOK_STACK = ("nbformat", "nbclient", "jupyter_client", "ipykernel")
missing = [name for name in NOTEBOOK_STACK if importlib.util.find_spec(name) is None]
pytestmark = pytest.mark.skipif(bool(missing), reason=f"the notebook stack is not installed: {', '.join(missing)}")

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))
KERNEL_NAME = "esail-opt-test-python"
PROBE_TAG = "executable probe: "
TIMEOUT_S = 600


@pytest.fixture(scope="module")
def kernel_spec_manager(tmp_path_factory) -> Any:
    """A kernelspec directory holding one kernel that runs ipykernel under ``sys.executable``."""
    from jupyter_client.kernelspec import KernelSpecManager

    kernels = tmp_path_factory.mktemp("kernels")
    spec_dir = kernels / KERNEL_NAME
    spec_dir.mkdir()
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": f"Python ({sys.executable})",
        "language": "python",
    }
    (spec_dir / "kernel.json").write_text(json.dumps(spec))
    ksm = KernelSpecManager(kernel_dirs=[str(kernels)], ensure_native_kernel=False)
    assert ksm.get_kernel_spec(KERNEL_NAME).argv[0] == sys.executable
    return ksm


def execute_notebook(path: Path, cwd: Path, ksm: Any):
    """Execute the notebook at ``path`` in ``cwd``; return the executed notebook (probe cell removed)."""
    import jupyter_client
    import nbclient
    import nbformat

    nb = nbformat.read(path, as_version=4)
    probe = nbformat.v4.new_code_cell(f"import sys\nprint({PROBE_TAG!r} + sys.executable)")
    nb.cells.insert(0, probe)
    km = jupyter_client.KernelManager(kernel_name=KERNEL_NAME, kernel_spec_manager=ksm)
    km.start_kernel(cwd=str(cwd), env=dict(os.environ))
    try:
        client = nbclient.NotebookClient(
            nb,
            km=km,
            timeout=TIMEOUT_S,
            allow_errors=False,
            resources={"metadata": {"path": str(cwd)}},
        )
        client.execute()
    finally:
        km.shutdown_kernel(now=True)
    probe_out = "".join(o.get("text", "") for o in nb.cells[0].outputs if o.output_type == "stream")
    assert probe_out.strip() == PROBE_TAG + sys.executable, probe_out
    nb.cells.pop(0)
    return nb


def cell_errors(nb) -> list[str]:
    return [
        f"cell {i}: {o.get('ename')}: {o.get('evalue')}"
        for i, cell in enumerate(nb.cells)
        if cell.cell_type == "code"
        for o in cell.get("outputs", [])
        if o.output_type == "error"
    ]


# 40 s and more (observed_wind: 78 s in CI): in `make test-all` (and CI, which also executes them in `make docs`)
SLOW_NOTEBOOKS = {"transfers", "trade_studies", "observed_wind"}


@pytest.mark.notebook
@pytest.mark.parametrize(
    "path",
    [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW_NOTEBOOKS else p for p in NOTEBOOKS],
    ids=[p.stem for p in NOTEBOOKS],
)
def test_notebook_executes(path, tmp_path, monkeypatch, kernel_spec_manager):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = execute_notebook(path, tmp_path, kernel_spec_manager)
    assert not cell_errors(nb)
    assert all(c.get("execution_count") for c in nb.cells if c.cell_type == "code" and c.source.strip())
    if path.stem == "physics_tour":
        check_physics_tour_numbers(nb)


def check_physics_tour_numbers(nb) -> None:
    """The key numbers the physics tour publishes (JSON in its last cell) match the papers."""
    outputs = [o for o in nb.cells[-1].outputs if "application/json" in o.get("data", {})]
    assert outputs, "the last cell of physics_tour.ipynb publishes no application/json output"
    key = outputs[-1]["data"]["application/json"]
    approx = pytest.approx
    # T&J 2017 Figs. 3-4: root tensions "1.5 grams" (1.53 gf by shooting) and "5 grams"
    assert key["root_tension_125min_gf"] == approx(1.53, rel=0.02)
    assert key["root_tension_70min_gf"] == approx(5.0, rel=0.02)
    # T&J 2017 Sec. 4.2: transverse thrust of the flat sail peaks at 1/4 of N xi L v
    assert key["max_transverse_k0"] == approx(0.25, abs=1e-3)
    # T&J 2017 Table 1, row a (first order 0.1275 plus the printed second-order term 0.026 * 0.15)
    assert key["amplitude_45deg_us015"] == approx(0.15 * (1.0 - 0.15 + 0.026), abs=1e-3)
    # Bassetto et al. (2019): sigma(20 kV), spin window for L = 2 km, x_t max at 10 rph, M at 40 rph
    assert key["sigma_20kv"] == approx(9.3e-13, rel=0.01)
    assert key["spin_window_2km_rph"] == approx([5.63, 45.74], abs=0.02)
    assert 8.5 < key["x_t_max_10rph_km"] < 9.5
    assert key["M_2km_40rph"] == approx(0.0053, abs=2e-4)
    # T&J 2009 Sec. 4: printed payload fractions 0.82, 0.80, 0.76, 0.70 (solved here for 0.5 mm/s^2)
    eta = key["payload_fraction_solved"]
    assert eta["10 kV"] == approx(0.82, abs=0.002)
    for kv, printed in (("20 kV", 0.80), ("30 kV", 0.76), ("40 kV", 0.70)):
        assert eta[kv] == approx(printed, abs=0.02)
    # T&J 2017 Eq. (44): flat-sail thrust cone at most 19.47 deg, at pitch 54.74 deg
    assert key["flat_max_cone_deg"] == approx(19.47, abs=0.01)
    assert key["flat_pitch_at_max_deg"] == approx(54.74, abs=0.02)
