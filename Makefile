# gliderguide: `make sil` runs the SIL bench, `make test` runs every fast test.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.setup-stamp
BUILD := build/host
ARM_BUILD := build/arm
JOBS  ?= 2

.PHONY: setup test test-all bench generate check-generated firmware firmware-arm sil clean

## setup: Debian packages (when root) and the pinned Python venv; fast when all is there
setup: $(STAMP)
	@bash scripts/setup_system.sh

$(STAMP): requirements.txt pyproject.toml
	@bash scripts/setup_system.sh
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
	@touch $@

## generate: rewrite firmware/generated/ from the vehicle file
generate: setup
	$(VENV)/bin/glider-tools tables

## check-generated: fail if the committed generated files differ from a fresh generation
check-generated: setup
	@bash scripts/check_generated.sh

## test: every fast test (pytest; ctest once the firmware exists)
test: setup check-generated
	$(PY) -m pytest -q

## test-all: the fast tests plus the slow sweeps
test-all: setup check-generated
	$(PY) -m pytest -q -m ""

## bench: performance figures (printed, never asserted)
bench: setup
	$(PY) benchmarks/bench_host_tools.py

## sil: the main job (lands with the SIL issue)
sil: setup
	$(VENV)/bin/glider-sil run sil_harness/scenarios/default.toml

clean:
	rm -rf build .pytest_cache
