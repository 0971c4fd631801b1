# ctrlnb: every target but clean creates .venv from environment.txt on first use and reuses it
# afterwards (test-oldest: .venv-oldest from environment-oldest.txt).
PYTHON ?= python3
# Small matrices: one BLAS thread is faster and far steadier on a shared machine.
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# JupyterLab refuses to run as root (a container, a CI box) unless told it may.
ALLOW_ROOT := $(if $(filter 0,$(shell id -u)),--allow-root,)
NBVAL  := --nbval --nbval-current-env --nbval-sanitize-with tests/sanitize.cfg -p no:randomly

.PHONY: lab test test-oldest lint unit doctest nbval notebooks bench handouts clean

$(STAMP): environment.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r environment.txt
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

## make lab: open JupyterLab on notebooks/
# its kernels import this checkout's ctrlnb, whatever the venv's editable install points at
lab: $(STAMP)
	PYTHONPATH="$(CURDIR)$${PYTHONPATH:+:$$PYTHONPATH}" $(BIN)/jupyter lab --notebook-dir=notebooks $(ALLOW_ROOT)

## make test: lint, unit + property tests, doctests, browser tests, nbval on every notebook
test: lint unit doctest nbval

lint: $(STAMP)
	$(BIN)/ruff check ctrlnb tests benchmarks conftest.py

unit: $(STAMP)
	$(BIN)/python -m pytest tests

doctest: $(STAMP)
	$(BIN)/python -m pytest --doctest-modules ctrlnb

nbval: $(STAMP)
	@if ls notebooks/*.ipynb >/dev/null 2>&1; then \
		$(BIN)/python -m pytest $(NBVAL) notebooks; \
	else echo "nbval: no notebooks yet"; fi

## make test-oldest: tests/ (not the browser tests), the doctests and nbval, with the oldest
## versions of the dependencies pyproject.toml allows (.venv-oldest/ from environment-oldest.txt);
## no lint
OLDEST := .venv-oldest
$(OLDEST)/.installed: environment-oldest.txt pyproject.toml
	test -x $(OLDEST)/bin/python || $(PYTHON) -m venv $(OLDEST)
	$(OLDEST)/bin/python -m pip install --quiet --upgrade pip
	$(OLDEST)/bin/python -m pip install --quiet -r environment-oldest.txt
	$(OLDEST)/bin/python -m pip install --quiet --no-deps -e .
	touch $@

test-oldest: $(OLDEST)/.installed
	$(OLDEST)/bin/python -m pytest tests -m "not browser" -n 2 --dist loadfile
	$(OLDEST)/bin/python -m pytest --doctest-modules ctrlnb
	$(OLDEST)/bin/python -m pytest $(NBVAL) notebooks

## make notebooks: re-execute every notebook cleanly, in place
notebooks: $(STAMP)
	$(BIN)/python -m ctrlnb.tools.execute notebooks/*.ipynb

## make bench: run benchmarks/ and write benchmarks/results.md
bench: $(STAMP)
	$(BIN)/python -m benchmarks

## make handouts: build/handouts/index.html and one offline page per notebook
handouts: $(STAMP)
	$(BIN)/python -m ctrlnb.handouts build/handouts

clean:
	rm -rf build .pytest_cache .ruff_cache .hypothesis
