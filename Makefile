# segdmp: every target creates .venv when it is missing and installs what it needs.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.segdmp-installed
BENCH_STAMP := $(VENV)/.segdmp-bench-installed
# Every distribution at one exact version (see README, "Reproducibility"); `make lock` refreshes it.
LOCK := requirements.lock
# The lock constrains every install, the build backend included (no isolated build environment
# that would take today's setuptools).
PIP_INSTALL := $(BIN)/python -m pip install --quiet --constraint $(LOCK)
LAB_PORT ?= 8888
# Behind a proxy or a hub the lab lives under a prefix, e.g. `make lab LAB_BASE_URL=/user/NAME/`.
LAB_BASE_URL ?= /
# Jupyter refuses root without this; CI and containers run as root.
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)
# nbgrader is a build tool here (student versions), not a grading server.
NO_NBGRADER := $(foreach ext,assignment_list course_list formgrader validate_assignment,\
  --ServerApp.jpserver_extensions nbgrader.server_extensions.$(ext)=False)
# Small numeric work is faster and bit-reproducible on one BLAS/OpenMP thread.
TEST_ENV := OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg PYTHONHASHSEED=0
NBVAL := --nbval --nbval-current-env --nbval-sanitize-with .nbval-sanitize.cfg --nbval-cell-timeout=300

.PHONY: lab test test-library test-notebooks notebooks solutions bench lint install lock clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(PIP_INSTALL) pip setuptools

$(STAMP): pyproject.toml $(LOCK) | $(BIN)/python
	$(PIP_INSTALL) pip setuptools
	$(PIP_INSTALL) --no-build-isolation -e '.[test]'
	@# nbgrader is a build tool here: its lab menu, Validate button and sidebar would be dead UI.
	$(BIN)/jupyter labextension disable --level=sys_prefix @jupyter/nbgrader >/dev/null 2>&1
	touch $@

$(BENCH_STAMP): pyproject.toml $(LOCK) $(STAMP)
	$(PIP_INSTALL) --no-build-isolation -e '.[test,bench]'
	touch $@

install: $(STAMP)

## lab: start JupyterLab on the course (127.0.0.1 only; open the printed URL in your browser)
lab: $(STAMP)
	$(BIN)/jupyter lab --no-browser --ip=127.0.0.1 --port=$(LAB_PORT) $(ROOT_FLAG) $(NO_NBGRADER) \
	  --ServerApp.base_url=$(LAB_BASE_URL) --ServerApp.root_dir="$(CURDIR)" \
	  --LabApp.default_url=/lab/tree/notebooks

## test: everything CI runs (lint, notebook staleness, library tests, nbval on the solutions)
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/segdmp course check
	@# Each suite runs on one BLAS/OpenMP thread: on two cores the two run side by side, and
	@# each one's output is printed whole when it ends.
	$(MAKE) --no-print-directory -j2 --output-sync=target test-library test-notebooks

# The library's tests.
test-library: $(STAMP)
	$(TEST_ENV) $(BIN)/pytest tests --ignore=tests/test_notebooks_student.py \
	  --ignore=tests/test_browser_lab.py

# The course as students and instructors meet it: the student notebooks run to their exercises,
# JupyterLab in a real browser, and nbval re-runs the solutions. (The browser test sits here
# rather than with the library so that the two suites take about as long.)
test-notebooks: $(STAMP)
	$(TEST_ENV) $(BIN)/pytest tests/test_notebooks_student.py tests/test_browser_lab.py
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

## lock: re-resolve requirements.lock from pyproject.toml with today's package index
lock: | $(BIN)/python
	$(PIP_INSTALL) uv
	$(BIN)/uv pip compile pyproject.toml --all-extras --universal --fork-strategy fewest \
	  --python-version 3.11 --upgrade --quiet -o $(LOCK)

## lint: ruff check and format check
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean-venv:
	rm -rf $(VENV)
