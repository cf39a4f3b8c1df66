# segdmp: every target creates .venv when it is missing and installs what it needs.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.segdmp-installed
BENCH_STAMP := $(VENV)/.segdmp-bench-installed
LAB_PORT ?= 8888
# Jupyter refuses root without this; CI and containers run as root.
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)
# nbgrader is a build tool here (student versions), not a grading server.
NO_NBGRADER := $(foreach ext,assignment_list course_list formgrader validate_assignment,\
  --ServerApp.jpserver_extensions nbgrader.server_extensions.$(ext)=False)
# Small numeric work is faster and bit-reproducible on one BLAS/OpenMP thread.
TEST_ENV := OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg PYTHONHASHSEED=0
NBVAL := --nbval --nbval-current-env --nbval-sanitize-with .nbval-sanitize.cfg --nbval-cell-timeout=300

.PHONY: lab test notebooks solutions bench lint install clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

$(BENCH_STAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $@

install: $(STAMP)

## lab: start JupyterLab on the course (127.0.0.1 only; open the printed URL in your browser)
lab: $(STAMP)
	$(BIN)/jupyter lab --no-browser --ip=127.0.0.1 --port=$(LAB_PORT) $(ROOT_FLAG) $(NO_NBGRADER) \
	  --ServerApp.root_dir="$(CURDIR)" --LabApp.default_url=/lab/tree/notebooks

## test: everything CI runs (lint, notebook staleness, library tests, nbval on the solutions)
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/segdmp course check
	$(TEST_ENV) $(BIN)/pytest tests
	$(TEST_ENV) $(BIN)/pytest $(NBVAL) solutions tests/fixtures/course/solutions

## notebooks: regenerate notebooks/ (student versions) from solutions/
notebooks: $(STAMP)
	$(BIN)/segdmp course build

## solutions: re-run solutions/ in place to refresh their stored outputs
solutions: $(STAMP)
	$(TEST_ENV) $(BIN)/segdmp course execute

## bench: run every benchmark against its peers and print the tables
bench: $(BENCH_STAMP)
	for script in bench/*.py; do echo "== $$script"; $(TEST_ENV) $(BIN)/python "$$script"; done

## lint: ruff check and format check
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean-venv:
	rm -rf $(VENV)
