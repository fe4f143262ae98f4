"""play-best's choice: for each primitive a play composes, the controller that scores best on it
on validation seeds (the trainers' held-out block, never the evaluation seeds), recorded in
``results/composition/play_best.csv`` for ``play-best`` to read.

The candidates are the hand-coded controller and every shipped run of each family a play is
made of (``Family.composition`` with ``runs_of``); a tie goes to the first in that order (the
hand-coded one, then the families in registration order, seeds ascending).
"""

from __future__ import annotations

from pathlib import Path

from baselines.registry import families
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import train_validation_seeds
from benchmark.protocol.harness import Cell, evaluate

VALIDATION_EPISODES = 200  # the trainers' validation count (docs/protocol.md)
HEADER = ["skill", "controller", "validation_episodes", "successes", "chosen"]


def composed_skills() -> tuple[str, ...]:
    """The primitives the registered plays compose (every play composes the same ones)."""
    found = {f.composition.skills for f in families() if f.composition}
    if len(found) != 1:
        raise ValueError(f"the plays compose different skills: {sorted(found)}")
    return found.pop()


def candidates(skill: str, root: Path) -> list[Cell]:
    """The controllers play-best may take for a primitive: hand-coded, then every shipped run
    of each family whose runs make a play."""
    played = [f.runs_of for f in families() if f.composition and f.runs_of]
    cells = [Cell(skill, "handcoded")]
    for fam in (f for f in families() if f.name in played):
        cells += [Cell(skill, fam.name, training_seed=k) for k in fam.shipped_seeds(skill, root)]
    return cells


def choose_best(root: Path, episodes: int = VALIDATION_EPISODES, workers: int = 2) -> list[dict]:
    """Every candidate's successes on the validation seeds, and which one each primitive
    takes (one row per candidate)."""
    seeds = train_validation_seeds(episodes)
    rows = []
    for skill in composed_skills():
        scored = []
        for cell in candidates(skill, root):
            records = evaluate(cell, episodes, workers, seeds=seeds, label=f"{skill}/{cell.name}")
            scored.append((cell.name, sum(r["success"] for r in records)))
        best = max(range(len(scored)), key=lambda i: (scored[i][1], -i))
        rows += [
            {
                "skill": skill,
                "controller": name,
                "validation_episodes": episodes,
                "successes": k,
                "chosen": i == best,
            }
            for i, (name, k) in enumerate(scored)
        ]
    return rows


def write_choice(rows: list[dict], path: Path) -> Path:
    write_text_atomic(path, csv_text(HEADER, ([r[h] for h in HEADER] for r in rows)))
    return path
