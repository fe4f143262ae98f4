"""DDPG from demonstrations (paper §III-B): the controller (``policy``, NumPy only) and its
trainer (``train``, the only part that imports torch)."""

from __future__ import annotations

from baselines.ddpg.policy import ActorPolicy, load_actor
from benchmark.paths import learned_policy_file
from benchmark.runs import ACTOR


def make_ddpg(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("ddpg", skill, ACTOR, policy, training_seed), skill)


__all__ = ["ActorPolicy", "load_actor", "make_ddpg"]
