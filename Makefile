# dhgen: `make generate` then `make test` on a fresh clone does everything.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
ROBOTS := $(sort $(wildcard robots/*.yaml))

.PHONY: all generate generate-all test verify lint format clean system-deps experiments bench view

all: generate

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

system-deps:
	bash scripts/install-system-deps.sh

## node_modules: three.js for the HMI page and playwright-core for its browser test
node_modules/.installed: package.json package-lock.json | system-deps
	npm ci --no-audit --no-fund
	touch node_modules/.installed

## view: the HMI page (python -m hmi) for ROBOT, default puma560, on 127.0.0.1:8560
ROBOT ?= puma560
view: $(STAMP) node_modules/.installed
	$(PY) -m hmi $(ROBOT)

## generate: derive and emit C, CasADi and numpy code for ROBOT (default puma560: the main
## job) into generated/, keeping the other robots' files; generate-all: every robot in robots/
generate: $(STAMP)
	$(PY) -m derive robots/$(ROBOT).yaml --out generated --stack-usage

generate-all: $(STAMP)
	$(PY) -m derive $(ROBOTS) --out generated --stack-usage

## test: lint, unit tests, compile-and-run tests, the verification harness and the drift check
test: $(STAMP) system-deps node_modules/.installed
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy
	$(PY) -m pytest

## verify: the verification harness alone, with its full table
verify: $(STAMP) system-deps
	$(PY) -m verify

## experiments: thesis chapter 5 control experiments on the PUMA 560 (figures and tables)
experiments: $(STAMP)
	$(PY) -m sim --out results/experiments

## bench: performance figures (C at -O2 and -O3 -march=native, callgrind instructions, numpy;
## the PUMA 560 against Pinocchio and CasADi's code generation) in results/bench/
BENCH_STAMP := $(VENV)/.bench-installed

$(BENCH_STAMP): $(STAMP) pyproject.toml
	$(PY) -m pip install --quiet -e '.[bench]'
	touch $(BENCH_STAMP)

bench: $(STAMP) system-deps $(BENCH_STAMP)
	$(PY) -m bench --out results/bench

lint: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy

format: $(STAMP)
	$(PY) -m ruff format .
	$(PY) -m ruff check --fix .

clean:
	rm -rf $(VENV) build .pytest_cache .mypy_cache .ruff_cache *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
