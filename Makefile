# Every target creates .venv and installs the project on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: install test lint format bench demo reproduce-tables tune-handcoded tables figures check clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests
	$(PY) -m benchmark check
	$(PY) -m pytest

# The README's first command: every available cell (500 episodes each), then the reports.
reproduce-tables: $(STAMP)
	$(PY) -m benchmark reproduce-tables

tune-handcoded: $(STAMP)
	$(PY) -m benchmark tune-handcoded

tables: $(STAMP)
	$(PY) -m benchmark tables

figures: $(STAMP)
	$(PY) -m benchmark figures

check: $(STAMP)
	$(PY) -m benchmark check

lint: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests
	$(PY) -m ruff format --check benchmark baselines tests

format: $(STAMP)
	$(PY) -m ruff format benchmark baselines tests
	$(PY) -m ruff check --fix benchmark baselines tests

bench: $(STAMP)
	$(PY) -m benchmark bench-sim

demo: $(STAMP)
	$(PY) -m benchmark render --skill turn-and-shoot --controller handcoded --seed 0 \
		--png results/renders/demo_start.png --gif results/renders/demo.gif

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
