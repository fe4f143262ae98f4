"""The turn-and-shoot ablation's runs and their evaluation: {ddpg, td3} x {continuous, full}
kicks x training seeds 1-3, at one declared budget. The variants, seeds and budget are those of
its sweep plan (``plans/ablation.toml``), which trains and ships the runs.

Each run's shipped actor is the snapshot its own trainer chose on the training-side validation
episodes; here it plays the 500 evaluation episodes (``evaluate_ablation``). The runs live in
``results/ablation/turn-and-shoot/<family>-<kick>/seed<K>/``, except a variant that is a
family's shipped configuration at this budget (TD3 with full kicks), whose runs are the
family's shipped runs in ``results/policies/``.
"""

from __future__ import annotations

import json
from pathlib import Path

from benchmark.core.paths import RESULTS_DIR, policy_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.protocol.harness import Cell, evaluate, write_records
from benchmark.protocol.plans import ABLATION_PLAN, load_plan
from benchmark.training.runs import ACTOR, CONFIG

PLAN = load_plan(ABLATION_PLAN)
(SKILL,) = PLAN.skills
SEEDS = PLAN.seeds
VARIANTS = tuple((v.family, v.name) for v in PLAN.variants)  # (family, kick)
(BUDGET_STEPS,) = {v.overrides["total_steps"] for v in PLAN.variants}  # every run's steps
ABLATION_DIR = Path(PLAN.ship_to)  # under results/
assert all(v.overrides["kick"] == v.name for v in PLAN.variants), "a variant is named by its kick"


def variant_name(family: str, kick: str) -> str:
    return f"{family}-{kick}"


def ablation_run_dir(family: str, kick: str, seed: int, root: Path = RESULTS_DIR) -> Path:
    """Where a variant's shipped run of one seed lives (see the module docstring)."""
    own = root / ABLATION_DIR / variant_name(family, kick) / f"seed{seed}"
    if own.is_dir():
        return own
    shipped = policy_dir(family, SKILL, seed, root)
    config = shipped / CONFIG
    if config.is_file() and json.loads(config.read_text()).get("kick") == kick:
        return shipped
    return own


def episodes_path(family: str, kick: str, seed: int, root: Path = RESULTS_DIR) -> Path:
    return root / ABLATION_DIR / "episodes" / f"{variant_name(family, kick)}-seed{seed}.csv"


def shipped_runs(root: Path = RESULTS_DIR) -> list[tuple[str, str, int, Path]]:
    """(family, kick, seed, run folder) of every ablation run that is shipped."""
    runs = []
    for family, kick in VARIANTS:
        for seed in SEEDS:
            run = ablation_run_dir(family, kick, seed, root)
            if (run / ACTOR).is_file():
                runs.append((family, kick, seed, run))
    return runs


def evaluate_ablation(
    root: Path = RESULTS_DIR, episodes: int = PROTOCOL_EPISODES, workers: int = 2
) -> list[tuple[Path, list[dict]]]:
    """Every shipped ablation run's actor on the evaluation episodes: (episodes file, records)."""
    out = []
    for family, kick, seed, run in shipped_runs(root):
        cell = Cell(SKILL, family, policy=str(run / ACTOR))
        label = f"ablation {variant_name(family, kick)} seed {seed}"
        records = evaluate(cell, episodes, workers, label=label)
        out.append((episodes_path(family, kick, seed, root), records))
    return out


def write_ablation_episodes(results: list[tuple[Path, list[dict]]]) -> list[Path]:
    for path, records in results:
        write_records(records, path)
    return [path for path, _ in results]
