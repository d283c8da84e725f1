VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fcrm reproduce --out out/

test: $(STAMP)
	bash scripts/ensure-chromium.sh
	$(PY) -m pytest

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

clean:
	rm -rf $(VENV) out
