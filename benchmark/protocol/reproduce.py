"""Which cells ``make reproduce-tables`` can run: every row's hand-coded controller, every
registered protocol controller (the random floor) and every shipped run of a learned family,
plus any outside controller whose per-episode file is already in results/ and that still
resolves; on the default profile (Tables II, III) and the reality-gap profile."""

from __future__ import annotations

from pathlib import Path

from baselines.registry import families, is_outside, make_controller
from benchmark.core.errors import BadInput
from benchmark.protocol.harness import Cell
from benchmark.protocol.store import cell_files, controllers_with_files
from benchmark.sim.params import PERTURBATION_PROFILES, TABLE_PROFILES
from benchmark.skills import SKILLS


def available_cells(root: Path | None = None) -> list[tuple[Cell, str | None]]:
    """(cell, None) for each runnable cell, (cell, reason) for each that cannot run yet."""
    return [
        (Cell(c.skill, c.controller, profile, c.training_seed, c.policy), why)
        for profile in TABLE_PROFILES
        for c, why in _cells(root)
    ]


def perturbation_cells(root: Path | None = None) -> list[tuple[Cell, str | None]]:
    """The same cells on each single-perturbation profile (what breaks each controller)."""
    return [
        (Cell(c.skill, c.controller, profile, c.training_seed, c.policy), why)
        for profile in PERTURBATION_PROFILES
        for c, why in _cells(root)
    ]


def _runnable(cell: Cell) -> str | None:
    try:
        make_controller(cell.controller, cell.skill)
    except BadInput as err:
        return str(err)
    return None


def _cells(root: Path | None) -> list[tuple[Cell, str | None]]:
    # the paper's grid: each skill's rows, each with its hand-coded controller (Tables II, III)
    plain = dict.fromkeys(
        (spec.name, row.handcoded) for spec in SKILLS.values() for row in spec.rows
    )
    for fam in families():
        if fam.protocol:
            plain.update(dict.fromkeys((s, fam.name) for s in SKILLS if fam.has_skill(s)))
    if root is not None:  # an outside controller's cells: where it has a file already
        for c in sorted({c for p in TABLE_PROFILES for c in controllers_with_files(root, p)}):
            if is_outside(c):
                plain.update(
                    dict.fromkeys(
                        (s, c)
                        for s in SKILLS
                        if any(cell_files(root, s, c, p) for p in TABLE_PROFILES)
                    )
                )
    cells = [(Cell(s, c), _runnable(Cell(s, c))) for s, c in plain]
    for fam in families():
        if not fam.learned:
            continue
        for skill in SKILLS:
            if fam.composes and not fam.has_skill(skill):
                continue  # a play is made of other skills' runs; it plays its own skill only
            seeds = fam.shipped_seeds(skill)
            if not seeds:
                cells.append((Cell(skill, fam.name), "no shipped policy"))
            cells += [(Cell(skill, fam.name, training_seed=seed), None) for seed in seeds]
    return cells


def stale_episode_files(root: Path, written: list[Path]) -> list[Path]:
    """Per-episode files the tables would read that this run did not write."""
    fresh = {p.resolve() for p in written}
    return [
        p
        for profile in TABLE_PROFILES
        for p in sorted((root / "episodes" / profile).glob("*/*.csv"))
        if p.resolve() not in fresh
    ]
