"""DDPG from demonstrations (paper §III-B): a config (``config``) of the actor-critic trainer
in ``baselines/actor_critic`` (TD3 with one critic, no target smoothing and no delay); its
controller is that package's NumPy actor (``baselines.actor_critic.policy``)."""

from __future__ import annotations

from baselines.actor_critic import OPTIONAL_FILES, SHIPPED_FILES, describe_run, shipped_actor
from baselines.actor_critic.policy import ActorPolicy, load_actor
from baselines.ddpg.config import DDPG_SEARCH, DdpgConfig
from baselines.family import Family
from benchmark.training.runs import ACTOR

make_ddpg = shipped_actor("ddpg")


FAMILY = Family(
    name="ddpg",
    make=make_ddpg,
    about="DDPG from demonstrations (paper Table I)",
    learned=True,
    takes_policy=True,
    config=DdpgConfig,
    trainer="baselines.actor_critic.train:train_run",
    tracks=True,
    shipped_files=SHIPPED_FILES,
    optional_files=OPTIONAL_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
    search_space=DDPG_SEARCH,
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
