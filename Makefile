# The two commands of the README: `make demo` (the main job) and `make test` (the test suite).
# Each creates .venv on first use and installs esail_opt into it; only Python 3.11+ and pip are needed.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= out
# pytest-xdist workers for the test targets: one per core (`make test TEST_WORKERS=0` runs in one process)
TEST_WORKERS ?= auto

.PHONY: demo test test-all bench docs notebooks lint clean

# (setuptools' notice that an editable install was made is the one warning silenced here; the package
# is byte-compiled as pip does for a regular install: an editable one is not, and where
# PYTHONDONTWRITEBYTECODE is set every command would compile its modules again, 0.07 s each)
# `make demo` installs the package and its core dependencies only; the test targets add the test extras.
$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e .
	$(BIN)/python -m compileall -q esail_opt > /dev/null
	touch $@

$(BIN)/.installed-test: $(BIN)/.installed
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

demo: $(BIN)/.installed
	$(BIN)/esail-opt summary --out $(OUT)/physics
	$(BIN)/esail-opt run earth_mars --out $(OUT)/earth_mars

test: $(BIN)/.installed-test
	$(BIN)/python -m pytest -m "not slow" -q -n $(TEST_WORKERS) --durations=15

test-all: $(BIN)/.installed-test
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS)

$(BIN)/.installed-bench: $(BIN)/.installed-test
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e ".[test,bench]"
	touch $@

# the peers: rockit from the bench extra; ASSET from ESAIL_ASSET_PYTHON (a venv with asset-asrl) when set
bench: $(BIN)/.installed-bench
	$(BIN)/python benchmarks/speed.py
	$(BIN)/python benchmarks/run.py

# the documentation site: docs/_build/html/index.html; every warning is an error (broken links and
# references among them), and the notebooks and the gallery are executed (cached between builds)
$(BIN)/.installed-docs: $(BIN)/.installed
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e ".[docs]"
	touch $@

docs: $(BIN)/.installed-docs
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html
	@echo "docs: docs/_build/html/index.html"

# execute every notebook: copies in out/notebooks/ are run in place (the sources stay as they are)
$(BIN)/.installed-notebook: $(BIN)/.installed
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e ".[notebook]"
	touch $@

notebooks: $(BIN)/.installed-notebook
	mkdir -p $(OUT)/notebooks
	cp notebooks/*.ipynb $(OUT)/notebooks/
	cd $(OUT)/notebooks && for nb in *.ipynb; do $(CURDIR)/$(BIN)/jupyter execute --inplace "$$nb" || exit 1; done
	@echo "notebooks: executed in $(OUT)/notebooks/"

# ruff (lint and format, [tool.ruff] of pyproject.toml) and mypy (types, [tool.mypy]); CI runs it
$(BIN)/.installed-lint: $(BIN)/.installed
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -e ".[lint]"
	touch $@

lint: $(BIN)/.installed-lint
	$(BIN)/ruff check
	$(BIN)/ruff format --check
	$(BIN)/mypy

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache docs/_build
