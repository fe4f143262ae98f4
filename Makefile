# Every target creates .venv and installs the project on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: install test lint format bench demo clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests
	$(PY) -m pytest

lint: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests
	$(PY) -m ruff format --check benchmark baselines tests

format: $(STAMP)
	$(PY) -m ruff format benchmark baselines tests
	$(PY) -m ruff check --fix benchmark baselines tests

bench: $(STAMP)
	$(PY) -m benchmark bench-sim

demo: $(STAMP)
	$(PY) -m benchmark render --skill turn-and-shoot --policy scripted --seed 0 \
		--png results/renders/turn-and-shoot_start.png --gif results/renders/turn-and-shoot.gif

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
