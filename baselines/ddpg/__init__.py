"""DDPG from demonstrations (paper §III-B): a config (``config``) of the actor-critic trainer
in ``baselines/td3`` (TD3 with one critic, no target smoothing and no delay); its controller
is that package's NumPy actor (``baselines.td3.policy``)."""

from __future__ import annotations

from baselines.ddpg.config import DdpgConfig
from baselines.family import Family
from baselines.td3 import SHIPPED_FILES, describe_run
from baselines.td3.policy import ActorPolicy, load_actor
from benchmark.core.paths import learned_policy_file
from benchmark.training.runs import ACTOR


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
    trainer="baselines.td3.train:train_run",
    shipped_files=SHIPPED_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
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
