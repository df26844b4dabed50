# Each target sets itself up on a fresh machine: a venv in .venv with warpdem installed.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test setup clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m warpdem

test: $(STAMP)
	bash tools/install_test_deps.sh
	$(BIN)/python -m pytest -q -ra

clean:
	rm -rf $(VENV)
