"""Sphinx configuration of the esail_opt documentation site (``make docs``).

The problem file and command-line reference pages are written from the code at every build
(:mod:`esail_opt.reference`), the API reference from the docstrings, and the notebooks (and the
gallery page) are executed so that their figures and numbers are those of the code being documented.
"""

from __future__ import annotations

import os
from pathlib import Path

import esail_opt
from esail_opt.reference import cli_reference, problem_file_reference

DOCS = Path(__file__).resolve().parent
GENERATED = {"reference/problem-file.md": problem_file_reference, "reference/cli.md": cli_reference}

project = "esail_opt"
author = "the esail_opt developers"
copyright = "the esail_opt developers, MIT licence"
release = version = esail_opt.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
]
exclude_patterns = ["_build", "notebooks/.ipynb_checkpoints", "**/.ipynb_checkpoints", "figures/README.md"]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}

myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# the notebooks and the gallery run at build time, in the build's own Python, and an error fails the build
nb_execution_mode = os.environ.get("ESAIL_DOCS_EXECUTE", "cache")
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
# the kernels inherit this environment: without MPLBACKEND (CI sets Agg) they draw inline, so the
# figures appear on the pages
os.environ.pop("MPLBACKEND", None)
nb_kernel_rgx_aliases = {".*": "python3"}
# the notebooks show their key figures as text and as JSON (which the tests read); the site shows the
# text, and myst-nb's notice that it has no renderer for the JSON twin is not a defect of the page
suppress_warnings = ["mystnb.unknown_mime_type"]

autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections say what each parameter is
numpydoc_show_class_members = False
numpydoc_validation_checks: set[str] = set()

html_theme = "pydata_sphinx_theme"
html_title = f"esail_opt {release}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2, "secondary_sidebar_items": ["page-toc"]}
html_static_path: list[str] = []


def _write_generated(app) -> None:
    """Write the reference pages generated from the code (only when their text changed)."""
    for name, page in GENERATED.items():
        path = DOCS / name
        text = page()
        if not path.is_file() or path.read_text() != text:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)


def setup(app):
    app.connect("builder-inited", _write_generated)
