"""Plays: the primitive skills composed into ``attack`` (``baselines.plays.play``), one family per
source of primitives.

- ``play-handcoded``: the hand-coded first guesses;
- ``play-<family>`` (``ddpg``, ``td3``, ``cmaes``): each cell ``play-<family>-seed<K>`` takes
  that family's shipped runs of training seed K, one per primitive;
- ``play-best``: each primitive from the controller that scored best on it on validation seeds
  (never the evaluation seeds), as ``python -m benchmark composition --choose`` recorded in
  ``results/composition/play_best.csv``;
- ``play-best-on-play``: each primitive from the controller that made the play itself best on
  attack's validation seeds (``results/composition/play_best_on_play.csv``).

Any controller, outside ones included, can stand in for a primitive:
``play_of({"go-to-ball": ..., "turn-and-shoot": ..., "shoot-goalie": ...})``, each value a
controller object (``baselines.registry.make_controller`` builds one from a name).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping
from pathlib import Path

from baselines.base import Controller
from baselines.family import Composition, Family
from baselines.plays.play import PRIMITIVES, Play, PlayParams
from benchmark.core.errors import BadInput
from benchmark.core.paths import (
    PLAY_BEST_CHOICE,
    PLAY_BEST_ON_PLAY_CHOICE,
    split_run_name,
)

PRIMITIVE_SKILLS = tuple(PRIMITIVES.values())
"""The skills a play composes, in stage order."""
STAGE_SKILLS = dict(PRIMITIVES)
"""The play's stages in order, each with the skill whose controller plays it."""
PLAYED_FAMILIES = ("ddpg", "td3", "cmaes")
"""The learned families whose shipped runs make a play each."""


def play_of(primitives: Mapping[str, Controller], params: PlayParams | None = None) -> Play:
    """The attack play of these controllers (skill name -> controller)."""
    missing = [s for s in PRIMITIVE_SKILLS if s not in primitives]
    if missing:
        raise BadInput(f"a play needs a controller for {', '.join(missing)}")
    return Play({s: primitives[s] for s in PRIMITIVE_SKILLS}, params or PlayParams())


def recording_handoffs(play: Controller) -> Play:
    """The same play (its primitives and rules), recording each stage's hand-off."""
    if not isinstance(play, Play):
        raise BadInput(f"{type(play).__name__} is not a play: it has no stages to hand over")
    return Play(play.primitives, play.params, handoffs=True)


def read_best_choice(path: Path) -> dict[str, str]:
    """The controller (a cell name: ``handcoded``, ``td3-seed2``) chosen for each primitive."""
    if not path.is_file():
        raise BadInput(
            f"no play-best choice at {path}; run: python -m benchmark composition --choose"
        )
    with path.open(newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("chosen") == "True"]
    chosen = {r["skill"]: r["controller"] for r in rows}
    if sorted(chosen) != sorted(PRIMITIVE_SKILLS) or len(rows) != len(PRIMITIVE_SKILLS):
        raise BadInput(f"{path}: not one chosen controller per primitive ({', '.join(chosen)})")
    return chosen


def composed(
    make_controller: Callable[..., Controller], chosen: Mapping[str, str], root: Path
) -> Play:
    """The play of these cells (skill -> ``handcoded``, ``td3-seed2``), each made by
    ``make_controller(name, skill, training_seed=..., root=root)`` (the registry's)."""
    primitives = {}
    for skill, cell in chosen.items():
        name, seed = split_run_name(cell)
        primitives[skill] = make_controller(name, skill, training_seed=seed, root=root)
    return play_of(primitives)


def families(make_controller: Callable[..., Controller]) -> tuple[Family, ...]:
    """The play families, whose primitives ``make_controller(name, skill, training_seed=...)``
    (the registry's) builds: a play is made of registered controllers, and the registry
    registers the plays, so it hands its factory in rather than being imported here."""

    def handcoded(skill: str, *, root: Path, **_) -> Play:
        return composed(make_controller, dict.fromkeys(PRIMITIVE_SKILLS, "handcoded"), root)

    def of_family(family: str):
        def make(
            skill: str,
            policy: str | None = None,
            training_seed: int | None = None,
            *,
            root: Path,
            **_,
        ):
            if policy is not None:
                raise BadInput(f"play-{family} takes a training seed, not a policy file")
            if training_seed is None:
                raise BadInput(
                    f"play-{family} needs a training seed (its cells: play-{family}-seedK)"
                )
            return composed(make_controller, _parts_of(family)(training_seed, root), root)

        return make

    def chosen_play(name: str, about: str, choice: Path) -> Family:
        """A play whose primitives a choice file under results/ names (its chosen rows)."""

        def parts(_seed: int | None, root: Path) -> dict[str, str]:
            return read_best_choice(root / choice)

        return Family(
            name=name,
            make=lambda skill, *, root, **_: composed(make_controller, parts(None, root), root),
            about=about,
            skills=("attack",),
            protocol=True,
            composition=Composition(PRIMITIVE_SKILLS, parts),
        )

    return (
        Family(
            name="play-handcoded",
            make=handcoded,
            about="attack: the hand-coded primitives composed into a play (ours)",
            skills=("attack",),
            protocol=True,
            composition=Composition(
                PRIMITIVE_SKILLS,
                lambda _seed, _root: dict.fromkeys(PRIMITIVE_SKILLS, "handcoded"),
            ),
        ),
        *(
            Family(
                name=f"play-{family}",
                make=of_family(family),
                about=f"attack: {family}'s shipped runs of one training seed composed (ours)",
                learned=True,
                skills=("attack",),
                runs_of=family,
                composition=Composition(PRIMITIVE_SKILLS, _parts_of(family)),
            )
            for family in PLAYED_FAMILIES
        ),
        chosen_play(
            "play-best",
            "attack: each primitive from the controller best on it on validation seeds (ours)",
            PLAY_BEST_CHOICE,
        ),
        chosen_play(
            "play-best-on-play",
            "attack: the primitives that made the play best on attack's own validation seeds "
            "(ours)",
            PLAY_BEST_ON_PLAY_CHOICE,
        ),
    )


def _parts_of(family: str):
    def parts(training_seed: int | None, _root: Path) -> dict[str, str]:
        return {s: f"{family}-seed{training_seed}" for s in PRIMITIVE_SKILLS}

    return parts


__all__ = [
    "PLAYED_FAMILIES",
    "PRIMITIVE_SKILLS",
    "Play",
    "families",
    "play_of",
    "read_best_choice",
]
