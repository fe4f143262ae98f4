"""The trial harness: episodes of one (skill, controller) cell on the evaluation seeds.

Episode ``i`` of every cell is reset with seed ``EVAL_SEED_BASE + i``, so cells are paired.
An episode depends on its seed only (each reset builds a fresh world; controllers that act on
batches are memoryless), so the records are identical whatever the batch size or worker count.
"""

from __future__ import annotations

import math
import multiprocessing as mp
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from threadpoolctl import threadpool_limits

from baselines.base import Controller
from baselines.registry import make_controller
from benchmark.errors import BadInput
from benchmark.io import csv_text, write_text_atomic
from benchmark.paths import RESULTS_DIR
from benchmark.progress import Progress
from benchmark.rollout import run_episodes
from benchmark.seeds import eval_seeds

COLUMNS = ["episode", "seed", "success", "time_s", "steps", "return", "crossing_y", "end_reason"]
CHUNK = 25  # ours: episodes per work unit handed to a worker


@dataclass(frozen=True)
class Cell:
    """One (skill, controller) trial; learned families add their training seed."""

    skill: str
    controller: str
    profile: str = "default"
    training_seed: int | None = None
    policy: str | None = None

    @property
    def name(self) -> str:
        if self.training_seed is None:
            return self.controller
        return f"{self.controller}-seed{self.training_seed}"

    def episodes_path(self, root: Path = RESULTS_DIR) -> Path:
        return root / "episodes" / self.profile / self.skill / f"{self.name}.csv"


def make_cell_controller(cell: Cell) -> Controller:
    return make_controller(
        cell.controller, cell.skill, policy=cell.policy, training_seed=cell.training_seed
    )


def _run_chunk(args: tuple[Cell, list[tuple[int, int]]]) -> list[dict]:
    cell, chunk = args
    # The workers are the parallelism: a multi-threaded BLAS inside each (a DDPG actor's
    # matrix products) only fights them for the cores, 5x slower when they are busy.
    with threadpool_limits(1, user_api="blas"):
        return run_episodes(cell.skill, cell.profile, make_cell_controller(cell), chunk)


def evaluate(
    cell: Cell,
    n_episodes: int,
    workers: int = 2,
    seeds: Sequence[int] | None = None,
    label: str | None = None,
) -> list[dict]:
    """Run a cell on the evaluation seeds (or the given ones) with ``workers`` processes."""
    if n_episodes < 1:
        raise BadInput(f"--episodes must be >= 1, got {n_episodes}")
    if workers < 1:
        raise BadInput(f"--workers must be >= 1, got {workers}")
    make_cell_controller(cell)  # fail on a bad controller or policy before any work
    seeds = list(seeds) if seeds is not None else eval_seeds(n_episodes)
    pairs = list(enumerate(seeds[:n_episodes]))
    chunks = [(cell, pairs[i : i + CHUNK]) for i in range(0, len(pairs), CHUNK)]
    progress = Progress(len(pairs), label or f"{cell.skill}/{cell.name}")
    records: list[dict] = []
    if workers == 1 or len(chunks) == 1:
        for chunk in chunks:
            records += _run_chunk(chunk)
            progress.advance(len(chunk[1]))
    else:
        with mp.get_context("fork").Pool(workers) as pool:
            for part in pool.imap_unordered(_run_chunk, chunks):
                records += part
                progress.advance(len(part))
    progress.close()
    return sorted(records, key=lambda r: r["episode"])


def records_to_csv(records: list[dict]) -> str:
    """The per-episode CSV; fixed number formats, so one seed gives byte-identical files."""
    return csv_text(
        COLUMNS,
        (
            [
                r["episode"],
                r["seed"],
                r["success"],
                f"{r['time_s']:.6f}",
                r["steps"],
                f"{r['return']:.6f}",
                "" if math.isnan(r["crossing_y"]) else f"{r['crossing_y']:.6f}",
                r["end_reason"],
            ]
            for r in records
        ),
    )


def write_records(records: list[dict], path: Path) -> None:
    write_text_atomic(path, records_to_csv(records))
