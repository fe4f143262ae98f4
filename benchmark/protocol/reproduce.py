"""Which cells ``make reproduce-tables`` can run: every row's hand-coded controller, every
registered protocol controller (the random floor) and every shipped run of a learned family,
plus any outside controller whose per-episode file is already in results/ and that still
resolves; on the default profile (Tables II, III) and the reality-gap profile."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from baselines.registry import families, is_outside
from benchmark.core.errors import BadInput
from benchmark.protocol.harness import Cell, make_cell_controller
from benchmark.protocol.store import cell_files, controllers_with_files, declared_reference
from benchmark.sim.params import PERTURBATION_PROFILES, TABLE_PROFILES
from benchmark.skills import SKILLS


def available_cells(root: Path) -> list[tuple[Cell, str | None]]:
    """(cell, None) for each runnable cell, (cell, reason) for each that cannot run yet."""
    return [
        (replace(c, profile=profile), why)
        for profile in TABLE_PROFILES
        for c, why in _cells(root)
        if _plays_on(c, profile)
    ]


def perturbation_cells(root: Path) -> list[tuple[Cell, str | None]]:
    """The same cells on each single-perturbation profile (what breaks each controller)."""
    return [
        (replace(c, profile=profile), why)
        for profile in PERTURBATION_PROFILES
        for c, why in _cells(root)
        if _plays_on(c, profile)
    ]


def _plays_on(cell: Cell, profile: str) -> bool:
    """Whether the cell's family plays ``profile`` (a run's best actor: default only)."""
    fam = next((f for f in families() if f.name == cell.controller), None)
    return fam is None or fam.plays_on(profile)


def _runnable(cell: Cell) -> str | None:
    try:
        make_cell_controller(cell)
    except BadInput as err:
        return str(err)
    return None


def _cells(root: Path) -> list[tuple[Cell, str | None]]:
    # the paper's grid: each skill's rows, each with its hand-coded controller (Tables II, III)
    plain = dict.fromkeys(
        Cell(spec.name, row.handcoded) for spec in SKILLS.values() for row in spec.rows
    )
    for fam in families():
        if fam.protocol:
            plain.update(dict.fromkeys(Cell(s, fam.name) for s in SKILLS if fam.has_skill(s)))
    plain.update(dict.fromkeys(_outside_cells(root)))  # outside controllers' files there
    cells = [(cell, _runnable(cell)) for cell in plain]
    for fam in families():
        if not fam.learned:
            continue
        for skill in SKILLS:
            if fam.composition and not fam.has_skill(skill):
                continue  # a play is made of other skills' runs; it plays its own skill only
            seeds = fam.shipped_seeds(skill, root)
            if not seeds and fam.needs_file is None:  # a best mode without one: nothing to say
                cells.append((Cell(skill, fam.name), "no shipped policy"))
            cells += [(Cell(skill, fam.name, training_seed=seed), None) for seed in seeds]
    return cells


def _outside_cells(root: Path) -> list[Cell]:
    """A cell per skill an outside controller has a file of: a file named by its
    ``module:factory`` or entry point, or by the row name it declared (the file records which
    controller that is)."""
    out = []
    for c in sorted({c for p in TABLE_PROFILES for c in controllers_with_files(root, p)}):
        for skill in SKILLS:
            files = [f for p in TABLE_PROFILES for _, f in cell_files(root, skill, c, p)]
            if not files:
                continue
            reference = declared_reference(files[0])
            if reference is not None:
                out.append(Cell(skill, reference, row=c))
            elif is_outside(c):
                out.append(Cell(skill, c))
    return out


def planned_cells(results: Path, root: Path) -> tuple[list[Cell], list[str]]:
    """The cells ``reproduce-tables`` plays into ``root`` (and a line for each it skips), or
    BadInput before anything plays when a per-episode file the tables would read is not one
    of them (its controller or policy is gone)."""
    cells, skipped = [], []
    for cell, why_not in available_cells(results):
        if why_not:
            skipped.append(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
        else:
            cells.append(cell)
    stale = stale_episode_files(root, [cell.episodes_path(root) for cell in cells])
    if stale:
        raise BadInput(
            f"nothing played: {', '.join(map(str, stale))} would not be rebuilt by this run "
            "(their controller or policy is gone); delete them or restore what they came from"
        )
    return cells, skipped


def stale_episode_files(root: Path, written: list[Path]) -> list[Path]:
    """Per-episode files the tables would read that this run did not write."""
    fresh = {p.resolve() for p in written}
    return [
        p
        for profile in TABLE_PROFILES
        for p in sorted((root / "episodes" / profile).glob("*/*.csv"))
        if p.resolve() not in fresh
    ]
