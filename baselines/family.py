"""``Family``: what the benchmark knows of a controller family, declared by the family itself.

The registry (``baselines.registry``) holds the registered families; the command line, the
harness, ``reproduce-tables``, the reports, the curves, the check and the Makefile read them
from there, so a family reaches all of them with one ``register`` call and no edit elsewhere.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baselines.base import Controller
from benchmark.core.errors import BadInput
from benchmark.core.paths import shipped_seeds


@dataclass(frozen=True)
class RunRecord:
    """What a finished run folder says of itself (``Family.describe_run``): ``ship`` checks it
    against what it is asked to ship."""

    family: str | None
    """the family that trained it (None: the run does not say)"""
    skill: str
    seed: int
    config: dict[str, Any]
    """the run's resolved config, as it recorded it"""
    done: int
    """steps or generations it completed"""
    unit: str
    """what ``done`` counts (``steps``, ``generations``)"""


@dataclass(frozen=True)
class Composition:
    """What a play is made of: the primitives it switches between, and which cells they are."""

    skills: tuple[str, ...]
    """the skills whose shipped runs (of ``Family.runs_of``, one training seed) each of its
    cells plays together: a seed is there when all of them are shipped"""
    parts: Callable[[int | None, Path], Mapping[str, str]]
    """its primitives as cells (skill -> ``handcoded``, ``td3-seed2``) for one of its cells
    (the training seed, None for a play without seeds) in the record at the path given: the
    composition report reads their per-episode files beside the play's"""


@dataclass(frozen=True)
class Family:
    """A controller family: how to build its controller and, if it learns, train and ship it."""

    name: str
    """the command line's name (``ddpg``); a learned run's cell is ``<name>-seed<K>``"""
    make: Callable[..., Controller]
    """``make(skill, policy=None, training_seed=None, root=RECORD)``: the controller for a
    skill, its shipped files read from the record folder ``root`` (``results/``; a family that
    reads none takes ``**_``)"""
    about: str = ""
    """one line for ``--help``"""
    learned: bool = False
    """its runs are trained, shipped to ``results/policies/<name>/`` and named by training seed"""
    takes_policy: bool = False
    """the controller accepts ``policy=FILE``"""
    skills: tuple[str, ...] | None = None
    """the skills it has a controller for (None: every registered skill)"""
    config: type | None = None
    """a learned family's config dataclass (fields ``skill`` and ``seed``, ``resolved()``);
    every field is a ``train <name>`` flag"""
    trainer: str | None = None
    """``module:function`` of its trainer, ``function(config, run, resume, workers) -> str``
    (the line the command prints); imported only when training, so that torch loads late"""
    trainer_options: Mapping[str, Any] = field(default_factory=dict)
    """keyword arguments its trainer takes besides those (the registry hands the actor-critic
    trainer its demonstrator: a trainer never looks controllers up itself)"""
    tracks: bool = False
    """its trainer takes ``tensorboard=FOLDER`` and logs the run there (``train ...
    --tensorboard DIR``)"""
    cores_per_run: int = 1
    """processes one training run keeps busy (``train-protocol`` runs cores / this at once)"""
    shipped_files: tuple[str, ...] = ()
    """the files a finished run folder holds and ``ship`` copies"""
    shipped_folders: tuple[str, ...] = ()
    """the folders ``ship`` copies"""
    optional_files: tuple[str, ...] = ()
    """files ``ship`` copies (and hashes) where a finished run has them (``best.npz``, the
    best-validation actor beside a final one that differs)"""
    policy_file: str | None = None
    """the shipped file its controller loads (``make(skill, policy=run / policy_file)``)"""
    describe_run: Callable[[Path], RunRecord] | None = None
    """reads a finished run folder's own record of itself (BadInput if it cannot)"""
    budget_field: str | None = None
    """the config field that sets a run's length (``total_steps``, ``generations``)"""
    unit_cost: Callable[[Mapping[str, Any]], float] | None = None
    """what one unit of the budget costs under a resolved config (as a dict), relative to
    another config's: CMA-ES's generation plays population × episodes a candidate; None: every
    unit costs the same (an actor-critic's step). ``sweep --dry-run``'s estimates scale by it"""
    protocol: bool = False
    """a non-learned controller ``reproduce-tables`` evaluates on every skill it has"""
    runs_of: str | None = None
    """the learned family whose shipped runs this one plays in another mode (``sac-sampled``
    plays ``sac``'s): it is never trained or shipped itself, and its cells are named by those
    runs' training seeds"""
    composition: Composition | None = None
    """what a play (``baselines.plays``) is made of; None for any other family"""
    search_space: Mapping[str, Any] | None = None
    """its tuning search, ``{config field: benchmark.core.config.Searched}`` (``python -m
    benchmark tune``); None: it is not tuned (td3-dr takes TD3's values)"""
    profiles: tuple[str, ...] | None = None
    """the profiles its cells play on (None: every one): a run's best-validation actor plays
    Table II's ``default`` only, as the fair-race issue has it"""
    needs_file: str | None = None
    """a file of the shipped run its cell plays, without which the run has no cell of this
    family (``best.npz``: shipped only where the best is not the final snapshot)"""

    @property
    def trains(self) -> bool:
        """Whether it has runs of its own to train and ship."""
        return self.learned and self.runs_of is None

    @property
    def runs_family(self) -> str:
        """The family whose folder under ``results/policies/`` holds the runs it plays."""
        return self.runs_of or self.name

    def run_name(self, training_seed: int | None) -> str:
        """The cell name of one of its runs: ``ddpg-seed2``; a non-learned family's name."""
        return self.name if training_seed is None else f"{self.name}-seed{training_seed}"

    def shipped_seeds(self, skill: str, root: Path) -> list[int]:
        """The training seeds of the shipped runs a cell of ``skill`` can play, ascending: its
        runs family's of that skill or, for a play, those shipped for every skill it composes."""
        if self.composition:
            common = set.intersection(
                *(set(shipped_seeds(self.runs_family, s, root)) for s in self.composition.skills)
            )
            return sorted(common)
        seeds = shipped_seeds(self.runs_family, skill, root)
        if self.needs_file is None:
            return seeds
        folder = root / "policies" / self.runs_family / skill
        return [k for k in seeds if (folder / f"seed{k}" / self.needs_file).is_file()]

    def plays_on(self, profile: str) -> bool:
        return self.profiles is None or profile in self.profiles

    def has_skill(self, skill: str) -> bool:
        return self.skills is None or skill in self.skills

    def train(
        self,
        config: Any,
        run: Path,
        resume: bool = False,
        workers: int = 1,
        tensorboard: Path | None = None,
    ) -> str:
        """Train one run into ``run`` (resuming its checkpoint if asked; logging it to the
        ``tensorboard`` folder if given); its summary line."""
        if self.trainer is None:
            raise TypeError(f"{self.name} is not a learned family")
        if tensorboard is not None and not self.tracks:
            raise BadInput(f"{self.name} keeps no TensorBoard log: --tensorboard does not apply")
        options = dict(self.trainer_options)
        if tensorboard is not None:
            options["tensorboard"] = tensorboard
        module, _, function = self.trainer.partition(":")
        try:
            trainer = getattr(importlib.import_module(module), function)
        except ModuleNotFoundError as err:
            if err.name != "torch":
                raise
            # evaluation needs no torch; training an actor-critic does (the train extra)
            raise BadInput(
                f"training {self.name} needs torch: pip install -e '.[train]' (or make install)"
            ) from None
        return trainer(config, run, resume, workers, **options)


def robust_variant(
    base: Family, name: str, make: Callable[..., Controller], about: str, config: type
) -> Family:
    """A family's twin trained over randomised worlds: the same trainer and shipped files under
    its own name, config and controller (the reports pair the two:
    ``benchmark.reports.presentation``)."""
    return dataclasses.replace(base, name=name, make=make, about=about, config=config)
