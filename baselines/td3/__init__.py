"""TD3 from demonstrations (ours, not in the paper), and td3-dr, its twin over randomised
worlds: configs (``config``) of the actor-critic trainer (``baselines/actor_critic``)."""

from __future__ import annotations

import dataclasses

from baselines.actor_critic import OPTIONAL_FILES, SHIPPED_FILES, describe_run, shipped_actor
from baselines.family import Family, robust_variant
from baselines.td3.config import TD3_SEARCH, Td3Config, Td3DrConfig
from benchmark.training.runs import ACTOR

make_td3 = shipped_actor("td3")


FAMILY = Family(
    name="td3",
    make=make_td3,
    about="TD3 from demonstrations (ours, not in the paper)",
    learned=True,
    takes_policy=True,
    config=Td3Config,
    trainer="baselines.actor_critic.train:train_run",
    tracks=True,
    shipped_files=SHIPPED_FILES,
    optional_files=OPTIONAL_FILES,
    policy_file=ACTOR,
    describe_run=describe_run,
    budget_field="total_steps",
    search_space=TD3_SEARCH,
)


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
