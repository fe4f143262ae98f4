"""DDPG from demonstrations (paper §III-B): the controller (``policy``, NumPy only) and its
trainer (``train``, the only part that imports torch)."""

from __future__ import annotations

import json
from pathlib import Path

from baselines.ddpg.config import DdpgConfig
from baselines.ddpg.policy import ActorPolicy, load_actor
from baselines.family import Family, RunRecord
from benchmark.core.errors import BadInput
from benchmark.core.paper import TRAINED
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import ACTOR, CONFIG, CURVE, DIAGNOSTICS, LOG, VALIDATION

SHIPPED_FILES = (ACTOR, CONFIG, LOG, VALIDATION, DIAGNOSTICS, CURVE)


def describe_run(run: Path) -> RunRecord:
    """A DDPG or TD3 run's record of itself: ``config.json`` (its resolved config and family)
    and ``validation.json`` (the snapshots it trained to, chosen among at the end)."""
    try:
        config = json.loads((run / CONFIG).read_text())
        validation = json.loads((run / VALIDATION).read_text())
        steps = max(
            int(name.removeprefix("step").split(".")[0]) for name in validation["successes"]
        )
        return RunRecord(
            config.get("family"), config["skill"], config["seed"], config, steps, "steps"
        )
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
        raise BadInput(
            f"{run}: not a finished DDPG/TD3 run ({type(err).__name__}: {err})"
        ) from None


def make_ddpg(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("ddpg", skill, ACTOR, policy, training_seed), skill)


FAMILY = Family(
    name="ddpg",
    make=make_ddpg,
    about="DDPG from demonstrations (paper Table I)",
    learned=True,
    takes_policy=True,
    config=DdpgConfig,
    trainer="baselines.ddpg.train:train_run",
    shipped_files=SHIPPED_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
    column="trained",
    time_column=True,
    paper_column=TRAINED,
    note_label="DDPG (the paper's: {paper})",
    # The paper's 0.999 / 0.878 / 0.99 within noise, on every training seed (its issue's).
    targets={"go-to-ball": 0.99, "turn-and-shoot": 0.85, "shoot-goalie": 0.97},
    table1=(
        "table1_hyperparameters",
        "Table I: DDPG hyperparameters",
        "Our per-skill DDPG training configs (`baselines/ddpg/config.py`); the paper's Table I "
        "value where it gives one, else the value is ours (its reason in the last column).",
    ),
    curve_label="DDPG (the paper's)",
)

__all__ = [
    "FAMILY",
    "SHIPPED_FILES",
    "ActorPolicy",
    "DdpgConfig",
    "describe_run",
    "load_actor",
    "make_ddpg",
]
