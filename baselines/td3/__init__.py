"""TD3 from demonstrations (ours, not in the paper): the DDPG trainer with clipped double-Q,
target policy smoothing and a declared actor delay (``config``); its controller is the DDPG
family's NumPy actor."""

from __future__ import annotations

from baselines.ddpg.policy import load_actor
from benchmark.paths import learned_policy_file
from benchmark.runs import ACTOR


def make_td3(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped actor by training seed, or an actor file."""
    return load_actor(learned_policy_file("td3", skill, ACTOR, policy, training_seed), skill)


__all__ = ["make_td3"]
