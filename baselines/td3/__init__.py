"""TD3 from demonstrations (ours, not in the paper) and the actor-critic trainer it shares with
DDPG and td3-dr: networks, replay and n-step returns, the learner's update, critic diagnostics
and the loop (``train``, the only modules that import torch); its controller is a NumPy actor
(``policy``). DDPG (``baselines/ddpg``) is a config of the same trainer."""

from __future__ import annotations

import json
from pathlib import Path

from baselines.family import Family, RunRecord, robust_variant
from baselines.td3.config import Td3Config, Td3DrConfig
from baselines.td3.policy import load_actor
from benchmark.core.errors import BadInput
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


LABEL = "TD3 (not in the paper)"


def make_td3(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("td3", skill, ACTOR, policy, training_seed), skill)


FAMILY = Family(
    name="td3",
    make=make_td3,
    about="TD3 from demonstrations (ours, not in the paper)",
    learned=True,
    takes_policy=True,
    config=Td3Config,
    trainer="baselines.td3.train:train_run",
    shipped_files=SHIPPED_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
)


def make_td3_dr(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped robust actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("td3-dr", skill, ACTOR, policy, training_seed), skill)


# Its own family, so that TD3's shipped runs stay as they are.
DR_FAMILY = robust_variant(
    FAMILY,
    "td3-dr",
    make_td3_dr,
    "TD3 over randomised worlds (ours: domain randomisation, not in the paper)",
    Td3DrConfig,
)

__all__ = [
    "DR_FAMILY",
    "FAMILY",
    "LABEL",
    "SHIPPED_FILES",
    "describe_run",
    "make_td3",
    "make_td3_dr",
]
