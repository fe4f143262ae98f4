"""The reproducible threshold sweep behind ``handcoded-tuned`` turn-and-shoot.

Every combination of the grid plays the same tuning episodes (seeds ``TUNE_SEED_BASE + i``,
never used for evaluation). The best success rate wins; ties go to the shorter mean time to
success, then to the earlier grid entry. The whole sweep is written to
``results/tuning/turn-and-shoot_sweep.csv`` and the choice, with its provenance, to
``results/policies/handcoded-tuned/turn-and-shoot.json``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from baselines.handcoded.turn_and_shoot import FIRST_GUESS, TurnAndShootHandcoded, save_params
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import TUNE_SEED_BASE
from benchmark.core.workers import fork_pool, worker_context
from benchmark.skills.rollout import Worlds, run_episodes, summarise

ROBUST_TUNING_SEED = 0  # ours: the randomised worlds' seed beside each tuning episode's


@dataclass(frozen=True)
class SweepConfig:
    episodes: int = 200
    """tuning episodes per candidate"""
    profile: str = "default"
    """the profile Table II is measured on"""
    grid: dict[str, tuple[float, ...]] = field(
        default_factory=lambda: {
            "turn_gain": (3.0, 5.0, 8.0),
            "max_turn_radps": (3.0, 5.0, 6.5),
            "kick_window": (0.3, 0.6, 1.0),
            "max_kick_omega_radps": (0.5, 2.0, math.inf),
            "lead_s": (0.0, 1 / 30, 1 / 15),
        }
    )
    """values tried for each threshold of ``TurnAndShootParams``"""
    randomise: bool = False
    """score every candidate over randomised worlds (``handcoded-robust``: the hand-coded side's
    domain randomisation), drawn from the tuning seeds"""


def candidates(config: SweepConfig):
    names = list(config.grid)
    for values in itertools.product(*(config.grid[n] for n in names)):
        yield replace(FIRST_GUESS, **dict(zip(names, values, strict=True)))


def _score(args) -> tuple[int, int, float]:
    index, params, config = args
    seeds = [(i, TUNE_SEED_BASE + i) for i in range(config.episodes)]
    randomised = ROBUST_TUNING_SEED if config.randomise else None
    controller = TurnAndShootHandcoded(params)
    records = run_episodes(
        "turn-and-shoot",
        config.profile,
        controller,
        seeds,
        randomise_seed=randomised,
        worlds=worker_context(),  # the worker's environments, kept across its candidates
    )
    s = summarise(records)
    return index, s.successes, s.mean_time_s


def threshold_sweep(
    config: SweepConfig = SweepConfig(),
    workers: int = 2,
    *,
    sweep_path: Path,
    params_path: Path,
    progress=None,
) -> tuple[dict, list]:
    """Run the sweep, write its record and the chosen thresholds; return (choice, all rows)."""
    cands = list(candidates(config))
    tasks = [(i, p, config) for i, p in enumerate(cands)]
    results = {}
    with fork_pool(workers, Worlds()) as pool:
        for index, k, mean_time in pool.imap_unordered(_score, tasks):
            results[index] = (k, mean_time)
            if progress:
                progress.advance(1)
    names = list(config.grid)
    rows = []
    for i, p in enumerate(cands):
        k, mean_time = results[i]
        rows.append(
            [
                i,
                *(getattr(p, n) for n in names),
                config.episodes,
                k,
                f"{k / config.episodes:.4f}",
                f"{mean_time:.4f}",
            ]
        )
    best = min(range(len(cands)), key=lambda i: (-results[i][0], results[i][1], i))
    header = ["candidate", *names, "episodes", "successes", "success_rate", "mean_time_s"]
    write_text_atomic(sweep_path, csv_text(header, rows))
    choice = {
        "candidate": best,
        "tuning_successes": results[best][0],
        "tuning_episodes": config.episodes,
        "tuning_mean_time_s": round(results[best][1], 4),
        "tuning_seeds": f"{TUNE_SEED_BASE}..{TUNE_SEED_BASE + config.episodes - 1}",
        "profile": config.profile,
        "sweep": str(sweep_path),
        "rule": "highest success rate, then shortest mean time to success, then grid order",
        "randomised_worlds": config.randomise,
        "command": "python -m benchmark tune-handcoded" + (" --robust" if config.randomise else ""),
    }
    save_params(cands[best], params_path, choice)
    return {**choice, "params": asdict(cands[best])}, rows
