"""DDPG from demonstrations (paper §III-B): the controller (``policy``, NumPy only) and its
trainer (``train``, the only part that imports torch)."""

from __future__ import annotations

from baselines.ddpg.policy import ActorPolicy, load_actor
from benchmark.errors import BadInput
from benchmark.paths import policy_dir

ACTOR_FILE = "actor.npz"


def make_ddpg(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    if policy is None:
        if training_seed is None:
            raise BadInput("ddpg needs --training-seed K (a shipped run) or --policy FILE")
        policy = str(policy_dir("ddpg", skill, training_seed) / ACTOR_FILE)
    return load_actor(policy, skill)


__all__ = ["ActorPolicy", "load_actor", "make_ddpg"]
