"""DDPG from demonstrations (paper §III-B): a config (``config``) of the actor-critic trainer
in ``baselines/actor_critic`` (TD3 with one critic, no target smoothing and no delay); its
controller is that package's NumPy actor (``baselines.actor_critic.policy``)."""

from __future__ import annotations

from baselines.actor_critic import SHIPPED_FILES, actor_critic_family, describe_run
from baselines.actor_critic.policy import ActorPolicy, load_actor
from baselines.ddpg.config import DDPG_SEARCH, DdpgConfig

FAMILY = actor_critic_family(
    "ddpg", "DDPG from demonstrations (paper Table I)", DdpgConfig, DDPG_SEARCH
)
make_ddpg = FAMILY.make

__all__ = [
    "FAMILY",
    "SHIPPED_FILES",
    "ActorPolicy",
    "DdpgConfig",
    "describe_run",
    "load_actor",
    "make_ddpg",
]
