# Task runner: every target bootstraps the virtual environment it needs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup compiler browser test test-suite test-site notebook-tests lint format pytest docs docs-check wheel demo urdf validate bench notebooks clean

setup: $(STAMP)

# Python writes the bytecode of what a target imports (into __pycache__, which git ignores),
# even where the environment asks it not to (PYTHONDONTWRITEBYTECODE, set on some CI images
# and containers): otherwise every process of the suite - each command-line test, notebook
# kernel, Dask worker and the docs build - compiles numpy, scipy, Pinocchio's bindings and
# the rest from source again, about 2.4 s of CPU each (tests/cli and tests/studies: 141 s
# against 69 s here).
unexport PYTHONDONTWRITEBYTECODE

# pyproject.toml's build-system.requires, installed into .venv first so that the editable
# install builds the fused step against them (--no-build-isolation) instead of installing
# pin and its libraries a second time into an isolated build environment.
BUILD_REQUIRES = $(shell $(PYTHON) -c "import tomllib; print(' '.join(repr(r) for r in tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires']))")

# --no-compile: pip does not byte-compile the 1.7 GB it installs (71 s -> 44 s on a fresh
# venv here); Python compiles a module the first time a target imports it, and keeps it
# (unexport PYTHONDONTWRITEBYTECODE above), so only what is used is compiled, once.
# Once the build requirements are in, the fused step is compiled (pip install --no-deps -e .,
# about 25 s of one core, its output in .venv/fused-build.log) while the other core installs
# the dependencies and the extras (EXTRAS, read from pyproject.toml into .venv/requirements.txt),
# held to the versions installed so far (-c; `pip freeze` but editable and direct-URL
# installs, which pip does not take as constraints): 38-54 s instead of 64 s. `pip check` then checks
# what is installed.
EXTRAS := dev,notebooks,qp,peers-test,docs,ompl
REQUIREMENTS = $(BIN)/python -c "import tomllib; p = tomllib.load(open('pyproject.toml', 'rb'))['project']; print(*p['dependencies'], *(r for e in '$(EXTRAS)'.split(',') for r in p['optional-dependencies'][e]), sep=chr(10))"
$(STAMP): pyproject.toml setup.py toolkit/compiled/fused_step.cpp $(wildcard toolkit/compiled/fused/*.hpp toolkit/compiled/fused/*.h) | compiler
	@echo "setting up $(VENV): pip installs Pinocchio, coal, matplotlib, meshcat and the test tools with the analysis peers (the first time: a few minutes, about 1.7 GB)"
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --progress-bar on --no-compile $(BUILD_REQUIRES)
	$(BIN)/python -m pip freeze --all --exclude-editable | sed '/ @ /d' > $(VENV)/build-requirements.txt
	$(REQUIREMENTS) > $(VENV)/requirements.txt
	@echo "compiling the fused step (its log: $(VENV)/fused-build.log) beside the install of the rest"
	@$(BIN)/python -m pip install --no-compile --no-build-isolation --no-deps -e . > $(VENV)/fused-build.log 2>&1 & build=$$!; \
	$(BIN)/python -m pip install --progress-bar on --no-compile -c $(VENV)/build-requirements.txt -r $(VENV)/requirements.txt; rest=$$?; \
	wait $$build; fused=$$?; \
	test $$fused = 0 || { tail -n 30 $(VENV)/fused-build.log; echo "make setup: pip install -e . failed (the whole log: $(VENV)/fused-build.log)" >&2; exit 1; }; \
	exit $$rest
	$(BIN)/python -m pip check
	touch $(STAMP)

lint: setup
	$(BIN)/ruff check toolkit tests notebooks/run_notebooks.py
	$(BIN)/ruff format --check toolkit tests notebooks/run_notebooks.py
	$(BIN)/mypy toolkit

format: setup
	$(BIN)/ruff format toolkit tests
	$(BIN)/ruff check --fix toolkit tests

# $(call debian_packages,WHAT,PACKAGES,CHECK,STILL): when the shell test CHECK fails, install
# the Debian PACKAGES WHAT needs with apt-get, as root or with sudo, and run CHECK again: when it
# still fails, one line (STILL: what it looked for) says so and make stops. Without root or sudo
# (or without apt-get) one line says what to install.
# A literal comma inside $(call ...) arguments.
comma := ,

define debian_packages
	@$(3) || { \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; \
	  elif command -v sudo >/dev/null 2>&1; then SUDO=sudo; \
	  else echo "$(1) need $(2): install them (Debian: apt-get install $(2)) and run make again" >&2; exit 1; fi; \
	  if ! command -v apt-get >/dev/null 2>&1; then \
	    echo "$(1) need $(2): install them with your system's package manager and run make again" >&2; exit 1; fi; \
	  echo "installing Debian's $(2) for $(1): $${SUDO:+sudo }apt-get install $(2)"; \
	  $$SUDO apt-get update -qq && $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(2) >/dev/null || exit 1; \
	  $(3) || { echo "$(1) need $(2): installed, but $(4)" >&2; exit 1; }; }
endef

# A C++ compiler and Python's headers for the fused control step (toolkit/compiled/fused_step.cpp,
# built by pip through setup.py; setuptools links with the C compiler driver, so gcc too),
# installed only when missing. The headers are
# looked for where $(PYTHON) (the interpreter of the virtual environment) expects them: an
# interpreter not built by Debian (pyenv, conda, a python.org build) has its own, which
# python3-dev does not provide.
PYTHON_HEADERS = "$$($(PYTHON) -c 'import sysconfig; print(sysconfig.get_paths()["include"])')/Python.h"
compiler:
	$(call debian_packages,the fused C++ step,gcc g++ python3-dev,command -v cc >/dev/null 2>&1 && command -v c++ >/dev/null 2>&1 && test -f $(PYTHON_HEADERS),cc$(comma) c++ or $(PYTHON_HEADERS) (the headers of $(PYTHON)) is still missing: install the headers of that interpreter or rebuild the environment with Debian's (make clean; make setup PYTHON=/usr/bin/python3))

# Debian's Chromium for the browser tests, installed only when missing.
browser:
	$(call debian_packages,the browser tests,chromium,command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1,neither chromium nor chromium-browser is on PATH)

# The suite on two processes (pytest-xdist, `-n 2 --dist worksteal`, also pytest's default in
# pyproject.toml): the machine it is written for has two cores and the longest tests are
# single-threaded; with worksteal an idle worker takes queued tests from the other, so the
# long ones do not end the run on one worker (the suite 5 min 1 s against 6 min 32 s).
# Two rather than `-n auto`: more workers than cores only compete for them, and the browser
# tests' Chromium and the Dask clusters start processes of their own. One process:
# `make pytest PYTEST_WORKERS=0`.
PYTEST_WORKERS ?= 2
PYTEST := $(BIN)/python -m pytest -q
#: The notebooks' tests: they leave the executed notebooks (out/executed-notebooks) the site renders.
NOTEBOOK_TESTS := tests/project/test_notebooks.py
#: The built site's tests: they need `make docs` first.
SITE_TESTS := tests/project/test_docs_site.py

pytest: setup browser
	$(PYTEST) -n $(PYTEST_WORKERS) --dist worksteal --ignore=$(SITE_TESTS)

# The documentation site, offline, into out/docs; any warning fails it (docs/contributing.md).
# It renders the executed notebooks the notebooks' tests leave in out/executed-notebooks (so
# it comes after them in `make test`), executing once, cached, any that are missing.
# out/docs-cache keeps Sphinx's environment: a rebuild with nothing changed takes seconds.
# Two processes (SPHINX_JOBS, -j 2): 47-48 s against 54-61 s here (69 s of CPU against 61 s);
# `make test` builds it on one (SPHINX_JOBS=1), as the tests beside it keep both cores busy.
SPHINX_JOBS ?= 2
SPHINX = $(BIN)/python -m sphinx -b html -W --keep-going -n -q -j $(SPHINX_JOBS) -d out/docs-cache/doctrees

docs: setup
	$(SPHINX) docs out/docs

# The built site in headless Chromium: every page type renders, no console error, no request.
docs-check: docs browser
	$(PYTEST) -n 0 $(SITE_TESTS)

# Everything CI runs (.ci/run), then its total time on one line (also when a step fails; the
# exit status is the steps'). Two chains side by side on the two cores (make -j 2), each
# target's output shown whole when it ends:
# - test-suite: the tests on two processes, but the notebooks' and the site's;
# - test-site: in turn lint, the notebooks' tests, the site's build and its browser check.
# The second is mostly one process long (lint, one notebook kernel at a time, the build), so
# side by side the two keep both cores busy to the end: on fresh clones here 6 min 14 s to
# 6 min 54 s (five runs, setup included; docs/results/performance.md) instead of 8 min 19 s
# one after the other.
# setup and browser come first, one after the other (both may call apt-get).
test:
	@start=$$(date +%s); \
	$(MAKE) --no-print-directory setup browser && \
	{ echo "make test: set up in $$(( $$(date +%s) - start )) s; test-suite and test-site side by side, each one's output when it ends"; \
	  $(MAKE) --no-print-directory -j 2 --output-sync=target test-suite test-site; }; status=$$?; \
	elapsed=$$(( $$(date +%s) - start )); \
	echo "make test: $$(( elapsed / 60 )) min $$(( elapsed % 60 )) s$$(test $$status = 0 || echo ', failed')"; \
	exit $$status

test-suite: setup browser
	$(PYTEST) -n $(PYTEST_WORKERS) --dist worksteal --ignore=$(SITE_TESTS) --ignore=$(NOTEBOOK_TESTS)

test-site: setup browser
	@$(MAKE) --no-print-directory lint && $(MAKE) --no-print-directory notebook-tests && \
	$(MAKE) --no-print-directory docs-check SPHINX_JOBS=1

notebook-tests: setup
	$(PYTEST) -n 0 $(NOTEBOOK_TESTS)

# The release files into dist/: the sdist (the sources, setup.py and the fused step's C++
# sources; pip builds it with a C++ compiler and Python's headers) and the wheel, built from
# that sdist in an isolated environment (build-system.requires from the package index: numpy,
# pin, cmeel-eigen) with the extension, then checked by auditwheel. The fused step links
# Pinocchio, coal and boost.python, which the pin wheel installs and loads (import pinocchio
# comes first), so they are not grafted (--exclude) and auditwheel reads them from the
# build's own pin (--ldpaths). The wheel gets the manylinux tag
# of the oldest glibc and libstdc++ its symbols allow, and installs on any such Linux with this
# CPython version and the pin it was built against (docs/installation.md).
PIN_LIB = $(shell $(BIN)/python -c "import pinocchio, pathlib; print(pathlib.Path(pinocchio.__file__).parents[3])" 2>/dev/null)
FUSED_LIBS = --exclude libpinocchio_default.so --exclude libpinocchio_collision.so --exclude libcoal.so --exclude 'libboost_python*'
wheel: setup compiler
	rm -rf dist
	$(BIN)/python -m build --quiet --outdir dist/linux .
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/auditwheel repair --ldpaths "$(PIN_LIB)" $(FUSED_LIBS) --wheel-dir dist dist/linux/*.whl
	mv dist/linux/*.tar.gz dist/
	rm -rf dist/linux
	@ls -l dist

urdf: setup
	$(BIN)/python -m toolkit urdf --out urdf --force

validate: setup
	$(BIN)/python -m toolkit validate

bench: setup
	$(BIN)/python -m toolkit bench

demo: urdf validate
	$(BIN)/python -m toolkit demo --out out --force

notebooks: setup
	$(BIN)/python notebooks/run_notebooks.py --html out/notebooks notebooks/*.ipynb

clean:
	rm -rf $(VENV) out build dist docs/notebooks docs/reference/generated .pytest_cache .ruff_cache .mypy_cache .hypothesis *.egg-info
	find toolkit tests notebooks docs -name __pycache__ -type d -prune -exec rm -rf {} +
