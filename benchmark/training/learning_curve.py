"""A run's learning curve (Fig. 4's points, ``curve.csv``), measured as the run ends so that
its snapshots need not ship: every snapshot on the first evaluation episodes (paper §IV-A:
100). The curve only shows the training; the shipped actor was chosen on validation seeds
(``snapshots``) before it is measured."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import eval_seeds
from benchmark.skills.rollout import Worlds
from benchmark.training.runs import CURVE
from benchmark.training.snapshots import play_one_threaded, snapshot_files, snapshot_step

CURVE_HEADER = ["step", "episodes", "successes", "success_rate"]


def write_curve(
    run: Path,
    skill: str,
    profile: str,
    load: Callable[[Path], Any],
    curve_episodes: int,
    show: bool = True,
) -> Path:
    """Each snapshot (``load(path)`` is its controller) on ``curve_episodes`` evaluation
    episodes, into ``curve.csv``; no episodes, no points."""
    episodes = list(enumerate(eval_seeds(curve_episodes)))
    rows = []
    worlds = Worlds()  # every snapshot plays on the same environments
    for path in snapshot_files(run) if episodes else []:
        records = play_one_threaded(skill, profile, load(path), episodes, worlds)
        k = sum(bool(r["success"]) for r in records)
        step = snapshot_step(path.name)
        rows.append([step, len(records), k, f"{k / len(records):.4f}"])
        if show:
            print(f"curve: {path.name} {k}/{len(records)} evaluation episodes", flush=True)
    write_text_atomic(run / CURVE, csv_text(CURVE_HEADER, rows))
    return run / CURVE
