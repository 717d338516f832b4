# Two entry points on a fresh machine: `make demo` (the main job) and `make test` (the test suite).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
OUT ?= results

.PHONY: demo test reproduce bench lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(VENV)/.run-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e .
	touch $@

$(VENV)/.dev-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[dev,dask]"
	touch $@ $(VENV)/.run-installed

demo: $(VENV)/.run-installed
	$(BIN)/h2loop demo --out $(OUT)

test: $(VENV)/.dev-installed
	@$(BIN)/python -m pytest -q -n 2 -m "not slow"; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no test"; exit 1; fi; exit $$rc

reproduce: $(VENV)/.dev-installed
	$(BIN)/python -m pytest -q -m slow
	$(BIN)/h2loop reproduce all --out $(OUT)

bench: $(VENV)/.dev-installed
	$(BIN)/python -m benchmarks

lint: $(VENV)/.dev-installed
	$(BIN)/ruff check src tests benchmarks examples

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
