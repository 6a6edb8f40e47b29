# ressort: every command a developer or CI needs. `make demo` and `make test` are the two set-up commands.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PYO3_PYTHON := $(abspath $(PY))
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: demo test lint rust-test python-test build bench study clean

$(STAMP): requirements-dev.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements-dev.txt
	touch $(STAMP)

## build: compile the Rust engine and install the Python package into .venv (release)
build: $(STAMP)
	maturin develop --release --quiet

## demo: install everything and run the main job
demo: build
	ressort demo -o out/demo
	ressort study integrators -o out/study

## test: install everything and run every check and test (what CI runs)
test: lint rust-test build python-test

lint: $(STAMP)
	cargo fmt --all -- --check
	cargo clippy --release --workspace --all-targets -- -D warnings
	ruff check python tests
	ruff format --check python tests

rust-test: $(STAMP)
	cargo test --release --workspace

python-test: build
	pytest -q

## bench: criterion kernels and whole-scene benchmarks against the numpy/scipy baselines
bench: build
	cargo bench -p ressort-core --bench integrators
	ressort bench rk45-chain -o benchmarks/results/rk45_chain.json
	ressort bench bake-cost -o benchmarks/results/bake_cost.json

clean:
	rm -rf target $(VENV) out
