# Task runner: every target bootstraps the virtual environment it needs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup browser test lint format pytest demo urdf validate bench notebooks clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev,notebooks]"
	touch $(STAMP)

lint: setup
	$(BIN)/ruff check toolkit tests notebooks/run_notebooks.py
	$(BIN)/ruff format --check toolkit tests notebooks/run_notebooks.py
	$(BIN)/mypy toolkit

format: setup
	$(BIN)/ruff format toolkit tests
	$(BIN)/ruff check --fix toolkit tests

# Debian's Chromium for the browser tests, installed only when missing.
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing chromium (Debian) for the browser tests"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

pytest: setup browser
	$(BIN)/python -m pytest -q

test: lint pytest

urdf: setup
	$(BIN)/python -m toolkit urdf --out urdf

validate: setup
	$(BIN)/python -m toolkit validate

bench: setup
	$(BIN)/python -m toolkit bench

demo: urdf validate
	$(BIN)/python -m toolkit sweep fig5_12_k_o --out out/sweeps/fig5_12_k_o --quiet
	$(BIN)/python -m toolkit demo --out out

notebooks: setup
	$(BIN)/python notebooks/run_notebooks.py --html out/notebooks notebooks/*.ipynb

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache .mypy_cache
