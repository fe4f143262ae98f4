"""Which cells ``make reproduce-tables`` can run: every family whose controller or shipped
policy exists, on the default profile (Tables II, III) and the reality-gap profile."""

from __future__ import annotations

from pathlib import Path

from baselines.registry import controller_names
from benchmark.evaluate import Cell
from benchmark.paths import TUNED_PARAMS_PATH, shipped_seeds, split_run_name
from benchmark.report import ROWS

LEARNED_FAMILIES = ("ddpg", "cmaes", "td3")
PROFILES = ("default", "reality-gap")


def available_cells() -> list[tuple[Cell, str | None]]:
    """(cell, None) for each runnable cell, (cell, reason) for each that cannot run yet."""
    return [
        (Cell(c.skill, c.controller, profile, c.training_seed, c.policy), why)
        for profile in PROFILES
        for c, why in _cells()
    ]


def _cells() -> list[tuple[Cell, str | None]]:
    cells: list[tuple[Cell, str | None]] = []
    seen = set()
    for row in ROWS:
        if (row.skill, row.handcoded) in seen:
            continue
        seen.add((row.skill, row.handcoded))
        cell = Cell(row.skill, row.handcoded)
        missing = row.handcoded == "handcoded-tuned" and not TUNED_PARAMS_PATH.is_file()
        cells.append((cell, "no tuned thresholds; run make tune-handcoded" if missing else None))
    for family in LEARNED_FAMILIES:
        for skill in dict.fromkeys(r.skill for r in ROWS):
            seeds = shipped_seeds(family, skill)
            if family not in controller_names() or not seeds:
                cells.append((Cell(skill, family), "no shipped policy"))
                continue
            for seed in seeds:
                cells.append((Cell(skill, family, training_seed=seed), None))
    return cells


def stale_episode_files(root: Path, written: list[Path]) -> list[Path]:
    """Per-episode files the tables would read that this run did not write."""
    fresh = {p.resolve() for p in written}
    read = {row.handcoded for row in ROWS} | set(LEARNED_FAMILIES)
    return [
        p
        for profile in PROFILES
        for p in sorted((root / "episodes" / profile).glob("*/*.csv"))
        if p.resolve() not in fresh and split_run_name(p.stem)[0] in read
    ]
