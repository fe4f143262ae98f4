# Every target creates .venv and installs the project on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

# The studies (benchmark/studies/: what each plays into the record, then every table from it):
# reproduce-tables is the README's first command, every available cell (500 episodes each)
# and the paper's tables and figures; perturbations, the turn-and-shoot ablation, the open
# angle and composition go beyond it. tests/test_cli.py holds this list to the registry.
STUDIES := reproduce-tables perturbations ablation open-angle composition

.PHONY: install lock test test-slow test-all lint format bench demo $(STUDIES) reproduce-quick \
	tune-handcoded train ship train-ablation ship-ablation train-budget-study budget-study-report \
	budget-study-tables notebook notebook-open curves table1 tables figures check clean

$(STAMP): pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --require-hashes -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

install: $(STAMP)

# The lock: every installed package's exact version, from a fresh resolution of pyproject's
# ranges; prints what changed. Commit it with the record it reproduces.
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip
	.venv-lock/bin/python -m pip install --quiet -e '.[train,dev,ray,notebook,tensorboard,tune]'
	(head -2 requirements.lock; .venv-lock/bin/python -m pip freeze --all --exclude-editable | \
		grep -v '^-e\|ssl-skills-benchmark\|^#\|^pip==' | LC_ALL=C sort -f) > requirements.lock.new
	sed 's/ --hash.*//' requirements.lock > requirements.lock.old
	diff requirements.lock.old requirements.lock.new || true
	rm requirements.lock.old
	.venv-lock/bin/python tools/hash_lock.py requirements.lock.new
	mv requirements.lock.new requirements.lock && rm -rf .venv-lock

# Lint, formatting, then the fast tier of the tests (within 3 minutes on 2 cores), the
# threshold check among them as a spot check (a test a threshold cell, so that the two workers
# share them; `make check` runs it whole). test-slow is the rest (the trainings end to end, the
# sweeps and Ray, every committed file and shipped actor against the code); CI runs both and
# test-all is the two. --dist loadgroup: a trainer's test module stays on one worker, so that
# its module fixture (a short training) is trained once (tests/conftest.py).
test: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests examples tools
	$(PY) -m ruff format --check benchmark baselines tests examples tools
	$(PY) -m pytest -n 2 --dist loadgroup --durations=15 -m "not slow"

test-slow: $(STAMP)
	$(PY) -m pytest -n 2 --dist loadgroup --durations=15 -m slow

test-all: test test-slow

# Every study, one rule (STUDIES is set at the top, where .PHONY reads it).
$(STUDIES): %: $(STAMP)
	$(PY) -m benchmark $*

# The smoke test of it: 5 episodes a cell into scratch/reproduce-5-episodes/ (its own folder,
# whatever else scratch/ holds), no renderings; it prints its time.
reproduce-quick: $(STAMP)
	$(PY) -m benchmark reproduce-tables --episodes 5 --no-renders

tune-handcoded: $(STAMP)
	$(PY) -m benchmark tune-handcoded

# The protocol as one sweep: every registered learned family (python -m benchmark families
# --learned) x its skills x seeds 1-5 (cmaes-dr and TD3's attack 1-3: PROTOCOL_FEWER_SEEDS in
# benchmark/protocol/plans.py says why), each run resumed if interrupted and skipped if finished,
# as many side by side as the cores allow. train-FAMILY is one family's share; ship and
# ship-FAMILY copy the finished runs into results/policies/, verified.
LEARNED := $(shell $(PY) -m benchmark families --learned 2>/dev/null || echo cmaes ddpg td3)

train: $(STAMP)
	$(PY) -m benchmark sweep

ship: $(STAMP)
	$(PY) -m benchmark sweep --ship-only

$(addprefix train-,$(LEARNED)): train-%: $(STAMP)
	$(PY) -m benchmark sweep --family $*

$(addprefix ship-,$(LEARNED)): ship-%: $(STAMP)
	$(PY) -m benchmark sweep --family $* --ship-only

# The budget study (issue 51): ddpg, td3 and sac x the three primitives, seed 1, to the study's
# caps; budget-study-report adds its finished runs to results/budget_study.csv and writes its
# table and figure (budget-study-tables: from the CSV alone, as a clean clone has it).
BUDGET_PLAN := benchmark/protocol/plans/budget-study.toml

train-budget-study: $(STAMP)
	$(PY) -m benchmark sweep --plan $(BUDGET_PLAN)

budget-study-report: $(STAMP)
	$(PY) -m benchmark budget-study --collect

budget-study-tables: $(STAMP)
	$(PY) -m benchmark budget-study

# The turn-and-shoot ablation is a sweep plan: ddpg x {continuous, full} and td3 with continuous
# kicks, 60,000 steps, seeds 1-3, resumed and skipped as any sweep (td3-full is TD3's protocol run).
ABLATION_PLAN := benchmark/protocol/plans/ablation.toml

train-ablation: $(STAMP)
	$(PY) -m benchmark sweep --plan $(ABLATION_PLAN)

ship-ablation: $(STAMP)
	$(PY) -m benchmark sweep --plan $(ABLATION_PLAN) --ship-only

# The plotting notebook, run top to bottom with its outputs saved into it (its kernel and
# runner, nbclient and ipykernel, are the notebook extra that install installs).
notebook: $(STAMP)
	$(PY) -c "from pathlib import Path; from benchmark.reports.notebook import run_notebook; \
	print('wrote', run_notebook(Path('.').resolve()))"

# The notebook in JupyterLab (the lab extra, installed on first use: not in the lock, since
# nothing of the record depends on it).
notebook-open: $(STAMP)
	$(PY) -c "import jupyterlab" 2>/dev/null || $(PY) -m pip install --quiet -e '.[lab]'
	$(PY) -m jupyterlab notebooks/results.ipynb

curves: $(STAMP)
	$(PY) -m benchmark curves

table1: $(STAMP)
	$(PY) -m benchmark table1

tables: $(STAMP)
	$(PY) -m benchmark tables

figures: $(STAMP)
	$(PY) -m benchmark figures

check: $(STAMP)
	$(PY) -m benchmark check

lint: $(STAMP)
	$(PY) -m ruff check benchmark baselines tests examples tools
	$(PY) -m ruff format --check benchmark baselines tests examples tools

format: $(STAMP)
	$(PY) -m ruff format benchmark baselines tests examples
	$(PY) -m ruff check --fix benchmark baselines tests

bench: $(STAMP)
	$(PY) -m benchmark bench-sim

demo: $(STAMP)
	$(PY) -m benchmark render --skill turn-and-shoot --controller handcoded --seed 0 \
		--png results/renders/demo_start.png --gif results/renders/demo.gif

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
