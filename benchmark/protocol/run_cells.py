"""The cells one shipped run adds to the record, played on the protocol when it ships, so that a
new run does not wait for a full ``make reproduce-tables``.

A run of family F, skill S, training seed K owns:

- its cell (and those of every family that plays F's runs in another mode: ``sac-sampled``) on
  the table profiles (default, reality-gap) and on each single perturbation;
- for a shooting skill, its open-angle replays (``benchmark.protocol.open_angle``);
- for a primitive the plays are made of (DDPG, TD3 and CMA-ES on the paper's three skills):
  ``play-F-seedK`` on every profile once seed K of all three primitives is shipped, and
  play-best's and play-best-on-play's choices made again over every candidate
  (``composition.choose_best`` and ``choose_on_play``, on validation seeds; the latter plays
  only the plays this run is in, the others' scores kept), with a chosen play's cells played
  again when its choice moves or takes this run.

Each of these cells depends on its own controller and seeds only (play-best on its choice),
so playing them alone writes the bytes a full regeneration writes (``make reproduce-tables``
stays the check of that).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from baselines.registry import families, family
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import PLAY_BEST_CHOICE, PLAY_BEST_ON_PLAY_CHOICE
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.protocol.composition import (
    VALIDATION_EPISODES,
    choose_best,
    choose_on_play,
    known_scores,
    write_choice,
)
from benchmark.protocol.harness import Cell, evaluate, write_records
from benchmark.protocol.open_angle import SHOOTING_SKILLS, Shooter, play_replays, write_replays
from benchmark.protocol.provenance import METADATA, machine, shipped_policies
from benchmark.sim.params import PERTURBATION_PROFILES, TABLE_PROFILES
from benchmark.skills.rollout import Worlds

SHIP_PROFILES = (*TABLE_PROFILES, *PERTURBATION_PROFILES)
PLAY_BEST = "play-best"  # the play whose primitives are chosen on validation (``composition``)
PLAY_BEST_ON_PLAY = "play-best-on-play"  # the play whose primitives are chosen on the play


@dataclass(frozen=True)
class RunCells:
    """What one run adds: its cells on every profile, its shooters, and the plays it completes."""

    cells: tuple[Cell, ...]
    shooters: tuple[Shooter, ...]
    rechoose: bool = False
    """a candidate of play-best's: its choice is made again, and its cells played if it moves"""


def run_cells(name: str, skill: str, seed: int, root: Path) -> RunCells:
    """The cells of the shipped run ``name`` ``skill`` seed ``seed`` (shipped under ``root``)."""
    fam = family(name)
    if seed not in fam.shipped_seeds(skill, root):
        raise BadInput(f"{name} {skill} seed {seed} is not shipped under {root}")
    modes = [
        f
        for f in families()
        if f.learned and not f.composition and f.runs_family == name and f.has_skill(skill)
        and seed in f.shipped_seeds(skill, root)  # a best mode: where the run shipped one
    ]  # fmt: skip
    # the plays made of this family's runs: a play of seed K is there once seed K of every
    # primitive it composes is shipped, and this run may be the last of them
    plays = [
        f
        for f in families()
        if f.composition and f.runs_of == name and skill in f.composition.skills
    ]
    cells: list[Cell] = []
    for profile in SHIP_PROFILES:
        cells += [Cell(skill, f.name, profile, seed) for f in modes if f.plays_on(profile)]
        for play in plays:
            (played,) = play.skills
            if seed in play.shipped_seeds(played, root):
                cells.append(Cell(played, play.name, profile, seed))
    shooters = ()
    if skill in SHOOTING_SKILLS:
        # the studies built on a run play its final actor: a best mode has no replays
        shooters = tuple(Shooter(skill, f.run_name(seed)) for f in modes if f.profiles is None)
    # play-best takes, per primitive, the best on validation of every shipped run of the
    # families the plays are made of: this run is one of its candidates
    return RunCells(tuple(cells), shooters, rechoose=bool(plays))


def chosen_cells(
    play: str, choice: list[dict], path: Path, shipped: tuple[str, str] | None = None
) -> list[Cell]:
    """A chosen play's cells (play-best, play-best-on-play) on every profile when ``choice``
    (its rows: skill, controller, chosen) takes another primitive than the committed file at
    ``path``, or takes ``shipped`` (the skill and cell of the run just shipped: its policy
    changed under the same name); none otherwise."""
    chosen = {(r["skill"], r["controller"]) for r in choice if r["chosen"]}
    before = set()
    if path.is_file():
        df = pd.read_csv(path)
        before = {(r.skill, r.controller) for r in df.itertuples() if bool(r.chosen)}
    if chosen == before and shipped not in chosen:
        return []
    (played,) = family(play).skills
    return [Cell(played, play, profile) for profile in SHIP_PROFILES]


def play_run_cells(
    name: str,
    skill: str,
    seed: int,
    root: Path,
    workers: int = 2,
    out: Callable[[str], None] = print,
) -> list[Path]:
    """Play a shipped run's cells on the protocol's 500 evaluation episodes, then its open-angle
    replays; the per-episode files written, in order."""
    todo = run_cells(name, skill, seed, root)
    cells = list(todo.cells)
    if todo.rechoose:
        shipped = (skill, family(name).run_name(seed))
        choice = choose_best(root, VALIDATION_EPISODES, workers)
        cells += chosen_cells(PLAY_BEST, choice, root / PLAY_BEST_CHOICE, shipped)
        path = write_choice(choice, root / PLAY_BEST_CHOICE)
        out(f"play-best's choice made again over {len(choice)} candidates -> {path}")
        # play-best-on-play's too: only the plays this run is in are played (``known``)
        on_play = root / PLAY_BEST_ON_PLAY_CHOICE
        best = {r["skill"]: r["controller"] for r in choice if r["chosen"]}
        known = known_scores(on_play, VALIDATION_EPISODES)
        rows = choose_on_play(root, best, VALIDATION_EPISODES, workers, known, out)
        cells += chosen_cells(PLAY_BEST_ON_PLAY, rows, on_play, shipped)
        out(f"play-best-on-play's choice made again -> {write_choice(rows, on_play)}")
    written = []
    worlds = Worlds()  # one for every cell: a batched world is built once
    for cell in cells:
        records = evaluate(cell, PROTOCOL_EPISODES, workers, worlds=worlds)
        path = cell.episodes_path(root)
        write_records(records, path)
        k = sum(r["success"] for r in records)
        out(f"{cell.profile}/{cell.skill}/{cell.name}: success {k}/{len(records)} -> {path}")
        written.append(path)
    replays = []
    for shooter in todo.shooters:
        goalie_y, best, reactive = play_replays(shooter, root, PROTOCOL_EPISODES, workers)
        replays.append((shooter, goalie_y, best, reactive))
        out(f"open angle {shooter.skill}/{shooter.cell}: y* = {goalie_y:+.2f} m")
    if replays:
        written += write_replays(replays, root)
    return written


def record_shipped_run(name: str, skill: str, seed: int, root: Path) -> Path:
    """Add the run's policy to ``metadata.json`` (replacing an entry of the same path), with
    the machine its cells were played on, so that ``check`` holds it as any other; every other
    entry's training compute is read again from its log (``training_compute``)."""
    path = root / METADATA
    if not path.is_file():
        raise BadInput(f"no {path}: run make reproduce-tables first")
    try:
        data = json.loads(path.read_text())
        recorded = {p["path"]: p for p in data["policies"]}
    except (ValueError, KeyError, TypeError) as err:
        raise BadInput(f"{path}: corrupt metadata ({err})") from None
    policies = []
    for entry in shipped_policies(root):
        if (entry["family"], entry["skill"], entry.get("training_seed")) == (name, skill, seed):
            policies.append({**entry, "cells_played_by": "ship", "cells_machine": machine()})
        elif entry["path"] in recorded:
            compute = {k: entry[k] for k in ("training_wall_s", "training_cpu_s") if k in entry}
            policies.append({**recorded[entry["path"]], **compute})
        # a shipped policy metadata.json has never seen stays out: check names it
    data["policies"] = policies
    write_text_atomic(path, json.dumps(data, indent=1) + "\n")
    return path
