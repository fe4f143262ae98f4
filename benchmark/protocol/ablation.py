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
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from benchmark.core.paths import policy_dir
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.protocol.harness import Cell, evaluate, write_records
from benchmark.protocol.plans import ABLATION_PLAN, load_plan
from benchmark.training.runs import ACTOR, CONFIG


@dataclass(frozen=True)
class AblationDesign:
    """What the ablation's plan declares, as its runs and tables read it."""

    skill: str
    seeds: tuple[int, ...]
    variants: tuple[tuple[str, str], ...]
    """(family, kick) per variant"""
    budget_steps: int
    """every run's steps"""
    folder: Path
    """where its runs ship, under results/"""


@cache
def ablation_design() -> AblationDesign:
    """The plan, parsed when first asked for (not at import) and checked: one skill, one
    budget, and each variant named by its kick."""
    plan = load_plan(ABLATION_PLAN)
    (skill,) = plan.skills
    (budget,) = {v.overrides["total_steps"] for v in plan.variants}
    if not all(v.overrides["kick"] == v.name for v in plan.variants):
        raise ValueError(f"{ABLATION_PLAN}: a variant is named by its kick")
    variants = tuple((v.family, v.name) for v in plan.variants)
    return AblationDesign(skill, plan.seeds, variants, budget, Path(plan.ship_to))


def variant_name(family: str, kick: str) -> str:
    return f"{family}-{kick}"


def ablation_run_dir(family: str, kick: str, seed: int, root: Path) -> Path:
    """Where a variant's shipped run of one seed lives (see the module docstring)."""
    own = root / ablation_design().folder / variant_name(family, kick) / f"seed{seed}"
    if own.is_dir():
        return own
    shipped = policy_dir(family, ablation_design().skill, seed, root)
    config = shipped / CONFIG
    if config.is_file() and json.loads(config.read_text()).get("kick") == kick:
        return shipped
    return own


def episodes_path(family: str, kick: str, seed: int, root: Path) -> Path:
    return (
        root
        / ablation_design().folder
        / "episodes"
        / f"{variant_name(family, kick)}-seed{seed}.csv"
    )


def shipped_runs(root: Path) -> list[tuple[str, str, int, Path]]:
    """(family, kick, seed, run folder) of every ablation run that is shipped."""
    runs = []
    design = ablation_design()
    for family, kick in design.variants:
        for seed in design.seeds:
            run = ablation_run_dir(family, kick, seed, root)
            if (run / ACTOR).is_file():
                runs.append((family, kick, seed, run))
    return runs


def evaluate_ablation(
    root: Path, episodes: int = PROTOCOL_EPISODES, workers: int = 2
) -> list[tuple[Path, list[dict]]]:
    """Every shipped ablation run's actor on the evaluation episodes: (episodes file, records)."""
    out = []
    for family, kick, seed, run in shipped_runs(root):
        cell = Cell(ablation_design().skill, family, policy=str(run / ACTOR))
        label = f"ablation {variant_name(family, kick)} seed {seed}"
        records = evaluate(cell, episodes, workers, label=label)
        out.append((episodes_path(family, kick, seed, root), records))
    return out


def write_ablation_episodes(results: list[tuple[Path, list[dict]]]) -> list[Path]:
    for path, records in results:
        write_records(records, path)
    return [path for path, _ in results]
