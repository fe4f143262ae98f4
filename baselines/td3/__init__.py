"""TD3 from demonstrations (ours, not in the paper), and td3-dr, its twin over randomised
worlds: configs (``config``) of the actor-critic trainer (``baselines/actor_critic``)."""

from __future__ import annotations

import dataclasses

from baselines.actor_critic import actor_critic_family, shipped_actor
from baselines.family import robust_variant
from baselines.td3.config import TD3_SEARCH, Td3Config, Td3DrConfig

FAMILY = actor_critic_family(
    "td3", "TD3 from demonstrations (ours, not in the paper)", Td3Config, TD3_SEARCH
)
make_td3 = FAMILY.make


make_td3_dr = shipped_actor("td3-dr")


# Its own family, so that TD3's shipped runs stay as they are.
DR_FAMILY = robust_variant(
    FAMILY,
    "td3-dr",
    make_td3_dr,
    "TD3 over randomised worlds (ours: domain randomisation, not in the paper)",
    Td3DrConfig,
)
DR_FAMILY = dataclasses.replace(DR_FAMILY, search_space=None)  # it takes TD3's tuned values

__all__ = ["DR_FAMILY", "FAMILY", "make_td3", "make_td3_dr"]
