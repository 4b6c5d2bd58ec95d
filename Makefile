# Two-command set-up: `make demo` and `make test` each create .venv if missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP_DEMO := $(VENV)/.demo-installed
STAMP_TEST := $(VENV)/.test-installed

.PHONY: demo test sweep bench lint clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP_DEMO): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e ".[plot]"
	touch $@

$(STAMP_TEST): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e ".[test,plot,dask,tables,progress,fast]"  # the optional engines are tested too
	touch $@ $(STAMP_DEMO)

demo: $(STAMP_DEMO)
	$(VENV)/bin/rigidspin demo

# -n 2: both cores of the 2-core machines this is sized for (pytest-xdist, in the test extra)
TEST_WORKERS ?= 2

test: $(STAMP_TEST)
	$(PY) -m pytest -q -m "not slow" -n $(TEST_WORKERS)

sweep: $(STAMP_TEST)
	$(PY) -m pytest -q -m slow -n $(TEST_WORKERS)

bench: $(STAMP_TEST)
	-$(PY) -m pip install --quiet -e ".[bench]"  # Basilisk, optional: skipped in the table if it fails
	$(PY) benchmarks/run_all.py
	PYTHONPATH=src $(PY) benchmarks/bench_batch.py > benchmarks/batch_results.txt  # vectorised and compiled batch kernels
	PYTHONPATH=src $(PY) benchmarks/bench_first_call.py  # first calls from an empty numba cache: first_call_results.txt
	PYTHONPATH=src $(PY) benchmarks/bench_repeated_calls.py  # one-time solves under auto: repeated_calls_results.txt
	-$(PY) -m pip install --quiet -e ".[orekit]"  # Orekit's TorqueFree as an outside peer (needs a JRE): optional
	-PYTHONPATH=src $(PY) benchmarks/bench_orekit_torquefree.py  # writes benchmarks/orekit_results.txt
	-PYTHONPATH=src $(PY) benchmarks/bench_orekit_provider.py  # rigidspin inside Orekit: orekit_provider_results.txt

lint: $(STAMP_TEST)
	$(PY) -m pip install --quiet ruff
	$(PY) -m ruff check src tests benchmarks scripts

clean:
	rm -rf $(VENV) build dist .pytest_cache

# Documentation site (optional `docs` extra; `make test` does not need it). Warnings are errors.
STAMP_DOCS := $(VENV)/.docs-installed
DOCS_ENV := NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true

$(STAMP_DOCS): pyproject.toml | $(STAMP_DEMO)
	$(PY) -m pip install --quiet -e ".[docs]"
	touch $@

.PHONY: docs docs-check
docs: $(STAMP_DOCS)
	$(DOCS_ENV) $(PY) -m mkdocs build --strict --site-dir site

# Needs Chromium (Debian: apt-get install chromium); screenshots go to site/_check/.
docs-check: docs
	$(PY) docs/check_site.py site
