"""The studies: each is what it plays into the record and what it writes from it.

A ``Study`` here is its declaration only (its command, its help and its own flags), light
enough that the command line builds every study's parser from ``STUDIES`` without loading
the harness or matplotlib. What a study does is in ``benchmark.studies.steps``: one runner
(``run_study``) plays a study's episodes, loads the record once and writes every table from
it, then the study's figures; ``check`` (``benchmark.studies.check``) holds the committed
tables against the same builders.

One CLI handler (``benchmark/cli/studies.py``) and one Makefile pattern (``STUDIES``) serve
them all; a new study is a declaration here and its steps there.

May import: every layer below (``core`` to ``reports``); the families only through
``baselines.registry`` and its interface modules. Never the command line or the benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from benchmark.skills.rollout import WORLD_CHOICES

Flag = tuple[str, dict[str, Any]]  # an option's name and its argparse keywords

MISSING = "--missing"


def dest(flag: str) -> str:
    """A flag's name in the parsed arguments: ``--no-renders`` -> ``no_renders``."""
    return flag.removeprefix("--").replace("-", "_")


WORLD_FLAG: Flag = (
    "--world",
    {
        "choices": WORLD_CHOICES,
        "default": "auto",
        "help": "the worlds a controller that plays batched (memoryless, or in lanes) plays on; "
        "the records are the same on each (auto: each skill's harness_world)",
    },
)


@dataclass(frozen=True)
class Study:
    """What the command line needs to know of a study before it runs."""

    name: str
    """its command (``python -m benchmark NAME``) and make target"""
    help: str
    description: str | None = None
    unit: str = "episodes per cell"
    """what ``--episodes`` counts"""
    scratch_tables: bool = False
    """a run outside the protocol also gets its tables (in a folder of its own)"""
    on_ray: bool = True
    """its cells can be tasks of a Ray cluster (``--address``)"""
    flags: tuple[Flag, ...] = field(default_factory=tuple)


STUDIES = (
    Study(
        "reproduce-tables",
        help="evaluate every available cell, then write the tables and figures",
        unit="episodes per cell",
        scratch_tables=True,
        flags=(
            WORLD_FLAG,
            ("--no-renders", {"action": "store_true", "help": "skip the episode renderings"}),
        ),
    ),
    Study(
        "perturbations",
        help="every cell with one reality-gap perturbation at a time (what breaks each one)",
        description="Evaluates every available cell on gap-vision, gap-latency, gap-ball, "
        "gap-accel, gap-dribbler, gap-kick and gap-loss (each `default` with one reality-gap "
        "change), then writes results/perturbations.{csv,md} and fig_perturbations.png.",
        flags=(
            (
                "--family",
                {
                    "action": "append",
                    "metavar": "NAME",
                    "help": "only this controller's cells (repeatable; e.g. a newly shipped "
                    "family); the tables are still written from every cell's file",
                },
            ),
            (
                MISSING,
                {
                    "action": "store_true",
                    "help": "only the cells without a per-episode file yet (newly shipped "
                    "runs; a cell's file depends on its policy and seeds alone, so the others "
                    "would come out the same)",
                },
            ),
        ),
    ),
    Study(
        "ablation",
        help="the turn-and-shoot ablation: every shipped ablation run on the evaluation seeds",
        description="Writes results/ablation/turn-and-shoot/episodes/*.csv and "
        "results/ablation_turn_and_shoot.{csv,md}.",
        unit="episodes per run",
        on_ray=False,
    ),
    Study(
        "open-angle",
        help="the open angle: every shooter against its best-response and the reactive goalie",
        description="Replays every shoot-goalie and shoot-moving-goalie shooter's 500 "
        "evaluation episodes against the static goalie that would have blocked most of its "
        "goals, and a shoot-goalie shooter's against the reactive goalie; writes "
        "results/open_angle/, results/open_angle.{csv,md} and fig_open_angle.png.",
        unit="episodes per replay",
        on_ray=False,
        flags=(
            (
                MISSING,
                {
                    "action": "store_true",
                    "help": "only the shooters whose replays are missing, or were played at "
                    "another y* than their default file now gives",
                },
            ),
        ),
    ),
    Study(
        "composition",
        help="attack: the primitives composed into plays, each play's cells, the composition table",
        description="Chooses play-best's primitives on 200 validation episodes each "
        "(results/composition/play_best.csv) and play-best-on-play's on 200 of attack's own "
        "(play_best_on_play.csv), plays every play cell (play-handcoded, play-best, "
        "play-best-on-play, play-FAMILY-seedK) on the default and reality-gap profiles, then "
        "writes the tables (results/composition.{csv,md} among them). A run of fewer episodes "
        "keeps the committed choices and writes its files to scratch/.",
        flags=(
            (
                MISSING,
                {
                    "action": "store_true",
                    "help": "keep the committed choices (making only a missing one) and play "
                    "only the play cells without a per-episode file",
                },
            ),
            (
                "--handoffs",
                {
                    "action": "store_true",
                    "help": "instead, replay the record's default play cells recording each "
                    "stage's hand-off (results/composition/handoffs.csv), then the tables "
                    "(composition_handoffs.md)",
                },
            ),
        ),
    ),
)
