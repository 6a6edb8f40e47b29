# ressort: every command a developer or CI needs. `make demo` and `make test` are the two set-up commands.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PYO3_PYTHON := $(abspath $(PY))
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: demo test lint rust-test python-test build bench study clean viewer chromium golden

$(STAMP): requirements-dev.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements-dev.txt
	touch $(STAMP)

## build: compile the Rust engine and install the Python package into .venv (release), with the viewer's page
build: $(STAMP) viewer chromium
	maturin develop --release --quiet

## viewer: bundle the viewer's page (viewer/src + three.js from npm, versions pinned by viewer/package-lock.json)
## into python/ressort/viewer/dist, which `ressort view` serves and the wheel ships
VIEWER_DIST := python/ressort/viewer/dist
viewer: $(VIEWER_DIST)/viewer.js

viewer/node_modules/.package-lock.json: viewer/package.json viewer/package-lock.json
	@command -v npm >/dev/null || (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends nodejs npm)
	npm ci --prefix viewer --ignore-scripts --no-audit --no-fund   # esbuild's binary comes as a package: no script needed

$(VIEWER_DIST)/viewer.js: viewer/node_modules/.package-lock.json viewer/build.mjs $(wildcard viewer/src/*)
	node viewer/build.mjs

## chromium: Debian's Chromium, which `ressort render` and the viewer tests drive headless (installed when missing)
chromium:
	@test -x /usr/bin/chromium || (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium)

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
	ressort bench export-usd -o benchmarks/results/export_usd.json
	ressort bench viewer-cloth --repeat 3 -o benchmarks/results/viewer_cloth.json

clean:
	rm -rf target $(VENV) out

## golden: re-mint the frame-hash table of every scene under every integrator (a deliberate change of results)
golden:
	RESSORT_GOLDEN=update cargo test --release -p ressort-scene --test golden
