VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# the newest versions pyproject.toml allows, no constraints: catches a breaking release early
VENV_LATEST := .venv-latest

.PHONY: run test test-heavy test-latest test-latest-smoke lock lint bench bench-compare docs clean

# installs the pinned versions of constraints.txt (make lock regenerates it)
$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fcrm reproduce --out out/

test: $(STAMP)
	bash scripts/ensure-chromium.sh
	$(PY) -m pytest -n 2 -m "not heavy"

# the long numerical checks that make test leaves out (CI runs them after make test)
test-heavy: $(STAMP)
	$(PY) -m pytest -n 2 -m heavy

# a fresh venv each time, so "latest" means today's releases, not last month's;
# LATEST_TESTS picks a subset (CI runs the dependency-facing tests only, to stay in its time)
LATEST_TESTS ?=
# the tests that touch each dependency's API: typer/click, pydantic, import-linter, xarray/zarr,
# dask.distributed, scipy/numba kernels, matplotlib
LATEST_SMOKE := tests/test_cli_errors.py tests/test_architecture.py tests/test_config.py \
	tests/test_sweep_store.py tests/test_sweep_dask.py tests/test_readme.py tests/test_rom.py \
	tests/test_results_conventions.py
test-latest:
	rm -rf $(VENV_LATEST)
	python3 -m venv $(VENV_LATEST)
	$(VENV_LATEST)/bin/python -m pip install -q --upgrade pip
	$(VENV_LATEST)/bin/python -m pip install -q -e '.[test]'
	$(VENV_LATEST)/bin/fcrm --version
	bash scripts/ensure-chromium.sh
	$(VENV_LATEST)/bin/python -m pytest -n 2 $(LATEST_TESTS)

test-latest-smoke:
	$(MAKE) test-latest LATEST_TESTS="$(LATEST_SMOKE)"

# constraints.txt from a fresh venv with every extra installed (scripts/lock.sh)
lock:
	bash scripts/lock.sh

# the documentation site (offline, warnings are errors) with the quick report: docs/_build/html
docs: $(STAMP)
	$(PY) -m pip install -q -c constraints.txt -e '.[docs]'
	rm -rf docs/_build docs/auto_examples
	$(PY) -m sphinx -W --keep-going -b html docs docs/_build/html
	$(VENV)/bin/fcrm reproduce --quick --out docs/_build/html/report

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests bench
	$(VENV)/bin/lint-imports

bench: $(STAMP)
	$(PY) bench/simulate.py
	$(PY) bench/floquet.py
	$(PY) bench/floquet_ceiling.py
	$(PY) bench/continuation.py
	$(PY) bench/exact.py
	$(PY) bench/sweep.py

# this tree against a baseline commit, in one run (BASE=REV; default: bench/compare.py's)
bench-compare: $(STAMP)
	$(PY) bench/compare.py $(if $(BASE),--base $(BASE))

clean:
	rm -rf $(VENV) $(VENV_LATEST) out
