# Each target sets itself up on a fresh machine: a venv in .venv with warpdem installed.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test setup clean

$(STAMP): pyproject.toml Makefile
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test,cluster]'
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/warpdem calibrate app=cylinder_lift_demo target=35 screening.runs=8 box_behnken.center=3 \
	    verification.replicates=3 alpha=0.1

test: $(STAMP)
	bash tools/install_test_deps.sh
	$(BIN)/python -m pytest -q -ra
	# the engine once more without the CPU's native layer: the plain-Warp schedule a GPU runs
	WARPDEM_CPU_NATIVE=off $(BIN)/python -m pytest -q -ra tests/test_engine_*.py

clean:
	rm -rf $(VENV)
