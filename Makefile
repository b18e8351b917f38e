# gliderguide: `make sil` runs the SIL bench, `make test` runs every fast test.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.setup-stamp
BUILD := build/host
ARM_BUILD := build/arm
JOBS  ?= 2

.PHONY: setup test test-all bench generate check-generated firmware firmware-arm sil pil faults fuzz sanitize clean
FUZZ_SECONDS ?= 60
FUZZ_RUNS ?=

## setup: Debian packages (when root) and the pinned Python venv; fast when all is there
setup: $(STAMP)
	@bash scripts/setup_system.sh
	@bash scripts/editable_here.sh
	@bash scripts/fetch_field_data.sh  # real glider data for the field-data tests (.cache/, not committed)

$(STAMP): requirements.txt requirements-nodeps.txt pyproject.toml
	@bash scripts/setup_system.sh
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps -r requirements-nodeps.txt
	@bash scripts/editable_here.sh --force
	@touch $@

## generate: rewrite firmware/generated/ from the vehicle file
generate: setup
	$(VENV)/bin/glider-tools tables

## check-generated: fail if the committed generated files differ from a fresh generation
check-generated: setup
	@bash scripts/check_generated.sh

LCM_PREFIX = $(shell $(PY) -c 'import lcm, os; print(os.path.dirname(lcm.__file__))' 2>/dev/null)

## firmware: the host build (unit tests, SIL executable glider_fw)
firmware: setup
	@cmake -S firmware -B $(BUILD) -G Ninja -DGG_WITH_LCM=ON -DGG_LCM_PREFIX=$(LCM_PREFIX) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

## firmware-arm: the Cortex-M4F image for QEMU mps2-an386
firmware-arm: setup
	@cmake -S firmware -B $(ARM_BUILD) -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake >/dev/null
	@cmake --build $(ARM_BUILD) -j $(JOBS)

## test: every fast test (firmware ctest, then pytest)
test: setup check-generated firmware firmware-arm
	cd $(BUILD) && ctest --output-on-failure
	@bash scripts/netns.sh $(PY) -m pytest -q -n $(JOBS) --dist loadfile --durations=12

## test-all: the fast tests plus the slow sweeps and a one-minute fuzz run
test-all: setup check-generated firmware firmware-arm
	cd $(BUILD) && ctest --output-on-failure
	@bash scripts/netns.sh $(PY) -m pytest -q -n $(JOBS) --dist loadfile -m ""
	@bash scripts/fuzz.sh 20

## sanitize: ASan+UBSan firmware: the unit tests and a whole SIL mission
sanitize: setup
	@bash scripts/sanitize.sh

## fuzz: libFuzzer with ASan and UBSan on the frame path, SLCAN and can_batch_t (FUZZ_SECONDS per
## target, or FUZZ_RUNS inputs per target when set)
fuzz: setup
	@FUZZ_RUNS=$(FUZZ_RUNS) bash scripts/fuzz.sh $(FUZZ_SECONDS)

## bench: performance figures (printed, never asserted)
bench: setup firmware
	$(PY) benchmarks/bench_host_tools.py
	$(PY) benchmarks/bench_firmware.py
	@bash scripts/netns.sh $(PY) benchmarks/bench_sil.py
	@bash scripts/netns.sh $(PY) benchmarks/bench_campaign.py

## sil: the main job (lands with the SIL issue)
sil: setup firmware
	@bash scripts/netns.sh $(VENV)/bin/glider-sil run sil_harness/scenarios/default.toml --out runs/default

## faults: the fault library flown on the default mission and judged case by case (runs/faults/faults.md)
faults: setup firmware
	@bash scripts/netns.sh $(VENV)/bin/glider-sil faults --out runs/faults

## pil: a scenario (SCENARIO=..., the default mission if not given) flown by the Cortex-M flight
## image under QEMU (processor in the loop), its mission uploaded over the bus
SCENARIO ?= sil_harness/scenarios/default.toml
pil: setup firmware firmware-arm
	@bash scripts/netns.sh $(VENV)/bin/glider-sil run $(SCENARIO) --target qemu --out runs/pil

clean:
	rm -rf build .pytest_cache
