# flexpkm — set-up, tests, report and benchmarks.  Two commands do all the set-up on a
# fresh machine: `make report` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip --disable-pip-version-check -q
export MPLBACKEND := Agg
# Small dense eigen-solves dominate; threaded BLAS only oversubscribes a 2-core machine.
export OPENBLAS_NUM_THREADS := 1
export OMP_NUM_THREADS := 1

.PHONY: all venv install install-test report test lint typecheck pytest bench clean

all: test

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	@touch $@

venv: $(VENV)/.created

$(VENV)/.installed: $(VENV)/.created pyproject.toml
	$(PIP) install -e .
	@touch $@

install: $(VENV)/.installed

$(VENV)/.installed-test: $(VENV)/.installed pyproject.toml
	$(PIP) install -e '.[test]'
	@touch $@

install-test: $(VENV)/.installed-test

report: install
	$(VENV)/bin/flexpkm report --out report

lint: install-test
	$(VENV)/bin/ruff check src tests benchmarks examples
	$(VENV)/bin/ruff format --check src tests benchmarks examples
	$(VENV)/bin/lint-imports

typecheck: install-test
	$(VENV)/bin/mypy

pytest: install-test
	$(PY) -m pytest -q

test: lint typecheck pytest

bench: install
	$(PY) benchmarks/run.py

clean:
	rm -rf $(VENV) report .pytest_cache .mypy_cache .ruff_cache build src/*.egg-info
