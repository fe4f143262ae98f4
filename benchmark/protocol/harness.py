"""The trial harness: episodes of one (skill, controller) cell on the evaluation seeds.

Episode ``i`` of every cell is reset with seed ``EVAL_SEED_BASE + i``, so cells are paired.
An episode depends on its seed only (each reset builds a fresh world; controllers that act on
batches are memoryless), so the records are identical whatever the batch size or worker count,
and a memoryless controller's cells of a skill whose ``harness_world`` is "batched" play on the
batched world, which gives the same records (``benchmark.skills.rollout``), faster there.

Two entry points: ``evaluate(cell, ...)`` for a named cell (a registered family, a
``module:factory`` or an entry point), and ``evaluate_controller(controller, skill, ...)`` (also
``from benchmark import evaluate``) for any controller object or name.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

from threadpoolctl import threadpool_limits

from baselines.base import Controller, check_controller
from baselines.registry import declared_name, families, is_outside, make_controller
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import file_name
from benchmark.core.progress import Progress
from benchmark.core.seeds import PROTOCOL_EPISODES, eval_seeds
from benchmark.core.workers import fork_pool, worker_context
from benchmark.protocol.store import REFERENCE_COLUMN
from benchmark.sim import PROFILES
from benchmark.skills import skill_class, skill_spec
from benchmark.skills.rollout import (
    BATCH,
    WORLD_CHOICES,
    Summary,
    Worlds,
    auto_world,
    plays_batched,
    run_episodes,
    summarise,
)

COLUMNS = ["episode", "seed", "success", "time_s", "steps", "return", "crossing_y", "end_reason"]
RECORD_FIELDS = frozenset(COLUMNS)  # a record's other fields are its controller's notes
CHUNK = 25  # ours: episodes per work unit handed to a worker
# ours: on a skill's ``harness_world`` "batched" a worker plays its share as one unit, this
# many scenes at once: a 500-episode cell's half, all at once (the batched world's fixed cost
# per step is spread over more scenes, and a play's stages fill more of their actors' 32-row
# blocks; 250 against 125 measured 1.1-1.3x faster on go-to-ball, turn-and-shoot and attack).
# The records are the same at any size (benchmark.skills.rollout).
BATCHED_WORLD_BATCH = 250


@dataclass(frozen=True)
class Cell:
    """One (skill, controller) trial; learned families add their training seed, and an outside
    controller the row name it declares (``baselines.registry.declared_name``)."""

    skill: str
    controller: str
    profile: str = "default"
    training_seed: int | None = None
    policy: str | None = None
    row: str | None = None

    @property
    def name(self) -> str:
        if self.row is not None:
            return self.row
        if self.training_seed is None:
            return self.controller
        return f"{self.controller}-seed{self.training_seed}"

    def episodes_path(self, root: Path) -> Path:
        return root / "episodes" / self.profile / self.skill / f"{file_name(self.name)}.csv"


def make_cell_controller(cell: Cell) -> Controller:
    """The cell's controller; BadInput if an outside one declares another row than the cell's,
    or the cell's family does not play its profile (``Family.profiles``)."""
    fam = next((f for f in families() if f.name == cell.controller), None)
    if fam is not None and not fam.plays_on(cell.profile):
        raise BadInput(
            f"{cell.controller} plays the {', '.join(fam.profiles)} profile only, not "
            f"{cell.profile}"
        )
    controller = make_controller(
        cell.controller, cell.skill, policy=cell.policy, training_seed=cell.training_seed
    )
    if is_outside(cell.controller):
        declared = declared_name(controller, cell.controller)
        if declared != cell.row:
            now = f"declares the name {declared!r}" if declared else "declares no name"
            raise BadInput(f"{cell.controller} {now}; its files are {cell.name!r}'s")
    return controller


def named_cell(cell: Cell) -> tuple[Cell, Controller]:
    """``cell`` with the row name its outside controller declares (itself otherwise), and the
    controller, made once: an outside factory may be costly (a model to load)."""
    controller = make_controller(
        cell.controller, cell.skill, policy=cell.policy, training_seed=cell.training_seed
    )
    if is_outside(cell.controller):
        cell = replace(cell, row=declared_name(controller, cell.controller))
    return cell, controller


@dataclass(frozen=True)
class PlayContext:
    """What one ``play`` hands the processes that play its chunks: the forked workers inherit
    it (``fork_pool``), so that any controller object (a closure, a Stable-Baselines3 model)
    reaches them without being pickled, and each keeps its own copy of the worlds."""

    skill: str
    profile: str
    controller: Controller
    world: str
    env_options: dict
    worlds: Worlds

    def run_chunk(self, chunk: list[tuple[int, int]]) -> list[dict]:
        batch = BATCHED_WORLD_BATCH if self.world == "batched" else BATCH
        # The workers are the parallelism: a multi-threaded BLAS inside each (a DDPG actor's
        # matrix products) only fights them for the cores, 5x slower when they are busy.
        with threadpool_limits(1, user_api="blas"):
            return run_episodes(
                self.skill,
                self.profile,
                self.controller,
                chunk,
                batch=batch,
                world=self.world,
                env_options=self.env_options,
                worlds=self.worlds,
            )


def _run_chunk_in_worker(chunk: list[tuple[int, int]]) -> list[dict]:
    return worker_context().run_chunk(chunk)


def harness_world(skill: str, controller: Controller, world: str = "auto") -> str:
    """The world the harness plays a cell on: for "auto", ``auto_world`` (the skill's
    ``harness_world`` for a controller that plays batched: memoryless, or in lanes), and the
    reference worlds for one with memory (which cannot play batched)."""
    if world not in WORLD_CHOICES:
        raise BadInput(f"--world must be one of {', '.join(WORLD_CHOICES)}, got {world!r}")
    if world == "auto" or not plays_batched(controller):
        return auto_world(skill, controller)
    return world


def play(
    controller: Controller,
    skill: str,
    profile: str,
    n_episodes: int,
    workers: int = 2,
    seeds: Sequence[int] | None = None,
    label: str | None = None,
    world: str = "auto",
    env_options: dict | None = None,
    worlds: Worlds | None = None,
) -> list[dict]:
    """The records of ``n_episodes`` of a controller on the evaluation seeds (or the given
    ones), played by ``workers`` forked processes on ``world`` (``WORLD_CHOICES``; the records
    are the same on each); sorted by episode. ``env_options`` (the skill's constructor's, e.g.
    ``{"goalie_y_m": 0.2}``) play on the reference worlds. ``worlds``: the environments to
    reuse (a caller playing many cells keeps one ``Worlds``); new ones if not given."""
    if n_episodes < 1:
        raise BadInput(f"episodes must be >= 1, got {n_episodes}")
    if workers < 1:
        raise BadInput(f"workers must be >= 1, got {workers}")
    seeds = list(seeds) if seeds is not None else eval_seeds(n_episodes)
    if len(seeds) < n_episodes:
        raise BadInput(f"{n_episodes} episodes asked for, but {len(seeds)} seeds given")
    pairs = list(enumerate(seeds[:n_episodes]))
    if env_options and world == "batched":
        raise BadInput("a skill's env options play on the reference worlds, not --world batched")
    world = "reference" if env_options else harness_world(skill, controller, world)
    size = CHUNK if world == "reference" else math.ceil(len(pairs) / workers)
    chunks = [pairs[i : i + size] for i in range(0, len(pairs), size)]
    worlds = Worlds() if worlds is None else worlds
    if world == "batched" and getattr(skill_class(skill), "plays_on_batched_world", False):
        # built here, before the fork: the workers inherit it (and the next cells reuse it)
        worlds.batched(skill, profile, min(BATCHED_WORLD_BATCH, size))
    context = PlayContext(skill, profile, controller, world, env_options or {}, worlds)
    progress = Progress(len(pairs), label or skill)
    records: list[dict] = []
    if workers == 1 or len(chunks) == 1:
        for chunk in chunks:
            records += context.run_chunk(chunk)
            progress.advance(len(chunk))
    else:
        with fork_pool(workers, context) as pool:
            for part in pool.imap_unordered(_run_chunk_in_worker, chunks):
                records += part
                progress.advance(len(part))
    progress.close()
    return sorted(records, key=lambda r: r["episode"])


def evaluate(
    cell: Cell,
    n_episodes: int,
    workers: int = 2,
    seeds: Sequence[int] | None = None,
    label: str | None = None,
    world: str = "auto",
    controller: Controller | None = None,
    worlds: Worlds | None = None,
) -> list[dict]:
    """Run a cell on the evaluation seeds (or the given ones) with ``workers`` processes; its
    controller is made here, unless ``named_cell`` made it already. ``worlds``: ``play``'s."""
    if controller is None:
        controller = make_cell_controller(cell)  # a bad controller or policy fails before work
    records = play(
        controller,
        cell.skill,
        cell.profile,
        n_episodes,
        workers,
        seeds,
        label or f"{cell.skill}/{cell.name}",
        world,
        worlds=worlds,
    )
    if cell.row is not None:
        for record in records:
            record[REFERENCE_COLUMN] = cell.controller
    return records


def play_cell(
    cell: Cell, n_episodes: int, seeds: Sequence[int] | None = None, world: str = "auto"
) -> tuple[list[dict], float]:
    """A cell as one task of a cluster (``benchmark.core.cluster``): ``evaluate`` in this one
    process, on batched worlds of its own; its records and the seconds they took."""
    start = time.perf_counter()
    records = evaluate(cell, n_episodes, 1, seeds, world=world, worlds=Worlds())
    return records, time.perf_counter() - start


@dataclass(frozen=True)
class Evaluation:
    """What ``evaluate_controller`` returns: the per-episode records (the columns of a
    ``results/episodes`` file) and their summary."""

    skill: str
    profile: str
    records: list[dict] = field(repr=False)
    summary: Summary

    def to_csv(self, path: str | Path) -> None:
        """Write the records as a per-episode file (the tables' input)."""
        write_records(self.records, Path(path))


def evaluate_controller(
    controller: Controller | str,
    skill: str,
    episodes: int | None = None,
    profile: str = "default",
    workers: int = 2,
    seeds: Sequence[int] | None = None,
    training_seed: int | None = None,
) -> Evaluation:
    """Evaluate any controller on a skill: an object following ``baselines.base.Controller``,
    or a name (a registered family, ``package.module:factory``, an entry point); a learned
    family's name with ``training_seed`` plays its shipped run of that seed.

    ``episodes`` on the evaluation seeds (the protocol's 500 by default), or one episode per
    seed of ``seeds`` (``episodes``, if given too, must not exceed them: the first that many
    play); ``workers`` forked processes. Bad input raises ``benchmark.BadInput`` with a
    one-line message. ``from benchmark import evaluate`` is this function.
    """
    for name, value, least in (("episodes", episodes, 1), ("workers", workers, 1)):
        if value is not None and (not _whole(value) or value < least):
            raise BadInput(f"{name} must be a whole number >= {least}, got {value!r}")
    if training_seed is not None and (not _whole(training_seed) or training_seed < 0):
        raise BadInput(f"training_seed must be a whole number >= 0, got {training_seed!r}")
    if seeds is not None:
        seeds = list(seeds)
        if not seeds:
            raise BadInput("seeds is empty: give at least one episode seed, or leave it out")
    if episodes is None:
        episodes = len(seeds) if seeds is not None else PROTOCOL_EPISODES
    if isinstance(controller, str):
        controller = make_controller(controller, skill, training_seed=training_seed)
    elif training_seed is not None:
        raise BadInput("training_seed names a shipped run of a family: give the family's name")
    else:
        skill_spec(skill)  # an unknown skill fails here, in one line
        check_controller(controller, skill, type(controller).__name__)
    if profile not in PROFILES:
        raise BadInput(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
    records = play(controller, skill, profile, episodes, workers, seeds)
    return Evaluation(skill, profile, records, summarise(records))


def _whole(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def load_controller(
    name: str, skill: str, training_seed: int | None = None, policy: str | None = None
) -> Controller:
    """A controller by name, ready to play: ``load_controller("td3", "turn-and-shoot",
    training_seed=1)`` is TD3's shipped run of seed 1 (``policy``: a policy file instead).
    A learned family without a shipped run of that seed is a one-line ``BadInput`` naming
    the seeds it has. ``from benchmark import load_controller`` is this function."""
    return make_controller(name, skill, policy=policy, training_seed=training_seed)


def records_to_csv(records: list[dict]) -> str:
    """The per-episode CSV; fixed number formats, so one seed gives byte-identical files. A
    controller's episode notes (``baselines.base.Controller``) follow as extra columns."""
    notes = [k for k in (records[0] if records else {}) if k not in RECORD_FIELDS]
    return csv_text(
        COLUMNS + notes,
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
                *(r[k] for k in notes),
            ]
            for r in records
        ),
    )


def write_records(records: list[dict], path: Path) -> None:
    write_text_atomic(path, records_to_csv(records))
