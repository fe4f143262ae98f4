"""The actor-critic trainer DDPG, TD3, td3-dr and SAC share: networks (``networks``), replay and
n-step returns (``replay``), the learner's update (``learner``), critic diagnostics
(``diagnostics``) and the loop (``train``), the only modules that import torch; the config they
share (``config``); and the NumPy actor their shipped runs play (``policy``, ``actor_file``).
Each family is a config of it (``baselines/{ddpg,td3,sac}``), SAC with a learner of its own.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from baselines.actor_critic.policy import load_actor
from baselines.family import Family, RunRecord
from benchmark.core.errors import BadInput
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import ACTOR, BEST, CONFIG, CURVE, DIAGNOSTICS, LOG, VALIDATION
from benchmark.training.snapshots import snapshot_step

SHIPPED_FILES = (ACTOR, CONFIG, LOG, VALIDATION, DIAGNOSTICS, CURVE)
OPTIONAL_FILES = (BEST,)  # the best-validation actor, where it is not the final one


def describe_run(run: Path) -> RunRecord:
    """A DDPG or TD3 run's record of itself: ``config.json`` (its resolved config and family)
    and ``validation.json`` (the snapshots it trained to, chosen among at the end)."""
    try:
        config = json.loads((run / CONFIG).read_text())
        validation = json.loads((run / VALIDATION).read_text())
        steps = max(snapshot_step(name) for name in validation["successes"])
        return RunRecord(
            config.get("family"), config["skill"], config["seed"], config, steps, "steps"
        )
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
        raise BadInput(
            f"{run}: not a finished DDPG/TD3 run ({type(err).__name__}: {err})"
        ) from None


def shipped_actor(family: str, load: Callable = load_actor, file: str = ACTOR) -> Callable:
    """A family's controller factory: ``load`` of a shipped run's actor by training seed (its
    ``file``: the final ``actor.npz``, or ``best.npz``), or of an actor file."""

    def make(
        skill: str,
        policy: str | None = None,
        training_seed: int | None = None,
        *,
        root: Path,
        **_,
    ):
        return load(learned_policy_file(family, skill, file, policy, training_seed, root), skill)

    make.__doc__ = f"A shipped {family} actor by training seed, or an actor file."
    return make


def actor_critic_family(
    name: str,
    about: str,
    config: type,
    search_space: dict | None,
    load: Callable = load_actor,
    trainer: str = "baselines.actor_critic.train:train_run",
) -> Family:
    """A family trained by this package's loop (or ``trainer``) whose shipped runs play their
    final actor: what DDPG, TD3 and SAC declare alike (their runs' files, record and budget)."""
    return Family(
        name=name,
        make=shipped_actor(name, load),
        about=about,
        learned=True,
        takes_policy=True,
        config=config,
        trainer=trainer,
        tracks=True,
        shipped_files=SHIPPED_FILES,
        optional_files=OPTIONAL_FILES,
        policy_file=ACTOR,
        describe_run=describe_run,
        budget_field="total_steps",
        search_space=search_space,
    )


def best_mode(base: Family, load: Callable = load_actor) -> Family:
    """``<family>-best``: a family's runs played by their best-validation actor (``best.npz``)
    where it is not their final one, on Table II's ``default`` profile only; the final actor is
    the family's own cell, the paper's (issue 51)."""
    return Family(
        name=f"{base.name}-best",
        make=shipped_actor(base.name, load, BEST),
        about=f"{base.name}'s runs by their best-validation snapshot, where not the final",
        learned=True,
        takes_policy=True,
        runs_of=base.name,
        profiles=("default",),
        needs_file=BEST,
    )


__all__ = [
    "OPTIONAL_FILES",
    "SHIPPED_FILES",
    "actor_critic_family",
    "best_mode",
    "describe_run",
    "shipped_actor",
]
