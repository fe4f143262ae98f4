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

import numpy as np

from benchmark.io import csv_text, write_text_atomic
from benchmark.paths import RESULTS_DIR
from benchmark.progress import Progress
from benchmark.seeds import eval_seeds
from benchmark.skills.vector import skill_class

COLUMNS = ["episode", "seed", "success", "time_s", "steps", "return", "crossing_y", "end_reason"]
BATCH = 32  # ours: environments a memoryless controller acts on at once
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


def _make_controller(cell: Cell):
    from baselines.registry import make_controller

    return make_controller(
        cell.controller, cell.skill, policy=cell.policy, training_seed=cell.training_seed
    )


def run_episodes(
    cell: Cell, episodes: Sequence[tuple[int, int]], batch: int = BATCH, controller=None
) -> list[dict]:
    """Play (episode index, seed) pairs; one record per episode, in the order given.

    ``controller`` overrides the cell's named one (the threshold sweep passes candidates).
    """
    controller = controller if controller is not None else _make_controller(cell)
    env_cls = skill_class(cell.skill)
    batchable = getattr(controller, "batchable", False)
    if not batchable:  # a controller with memory plays one episode at a time
        batch = 1
    envs = [env_cls(profile=cell.profile) for _ in range(min(batch, len(episodes)))]
    records: dict[int, dict] = {}
    pending = list(reversed(episodes))
    slots: list[dict | None] = [None] * len(envs)
    obs = np.zeros((len(envs), *envs[0].observation_space.shape), np.float32)

    def start(k: int) -> None:
        if not pending:
            slots[k] = None
            return
        index, seed = pending.pop()
        obs[k], _ = envs[k].reset(seed=seed)
        if batch == 1:
            controller.reset(seed)
        slots[k] = {"episode": index, "seed": seed, "steps": 0, "return": 0.0}

    for k in range(len(envs)):
        start(k)
    while any(s is not None for s in slots):
        active = [k for k, s in enumerate(slots) if s is not None]
        actions = controller.act(obs[active]) if batchable else [controller.act(obs[active[0]])]
        for a, k in zip(actions, active, strict=True):
            obs[k], reward, terminated, truncated, info = envs[k].step(a)
            slot = slots[k]
            slot["steps"] += 1
            slot["return"] += reward
            if terminated or truncated:
                y = info.get("crossing_y")
                records[slot["episode"]] = {
                    **slot,
                    "success": bool(info["success"]),
                    "time_s": info["time_s"],
                    "crossing_y": math.nan if y is None else y,
                    "end_reason": info["end_reason"],
                }
                start(k)
    return [records[i] for i, _ in episodes]


def _run_chunk(args: tuple[Cell, list[tuple[int, int]]]) -> list[dict]:
    cell, chunk = args
    return run_episodes(cell, chunk)


def evaluate(
    cell: Cell,
    n_episodes: int,
    workers: int = 2,
    seeds: Sequence[int] | None = None,
    label: str | None = None,
) -> list[dict]:
    """Run a cell on the evaluation seeds (or the given ones) with ``workers`` processes."""
    if n_episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {n_episodes}")
    if workers < 1:
        raise ValueError(f"--workers must be >= 1, got {workers}")
    _make_controller(cell)  # fail on a bad controller or policy before any work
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


def summary(records: list[dict]) -> tuple[int, int, float]:
    """(episodes, successes, mean time of the successful ones)."""
    ok = [r["time_s"] for r in records if r["success"]]
    return len(records), len(ok), (float(np.mean(ok)) if ok else math.nan)
