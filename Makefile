# Two commands do everything on a fresh machine:
#   make quickstart   set up, then run the main job on its built-in default
#   make test         set up, then run the tests
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# The CPU build of torch, from local disk here; a GPU user sets TORCH_SPEC (e.g. TORCH_SPEC=torch).
TORCH_SPEC ?= torch==2.13.0
export MUJOCO_GL ?= egl
# Test processes (pytest-xdist): 2 halves the run on a 2-core machine (CI); more on more cores; 0 = one process.
TEST_WORKERS ?= 2

.PHONY: setup quickstart test test-slow bench paper clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q "$(TORCH_SPEC)"
	$(BIN)/pip install -q -e ".[dev,notebooks,launchers]"
	touch $@

setup: $(VENV)/.installed

quickstart: setup
	$(BIN)/spanexp-run

test: setup
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS)

test-slow: setup
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) -m slow

bench: setup
	$(BIN)/python benchmarks/collect_throughput.py
	$(BIN)/python benchmarks/expert_success.py

clean:
	rm -rf $(VENV) outputs multirun

paper: setup
	PATH="$(CURDIR)/$(BIN):$$PATH" sweeps/paper.sh
