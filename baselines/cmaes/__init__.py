"""CMA-ES linear policies (paper §III-C): the controller (``policy``, NumPy only) and its
trainer (``train``)."""

from __future__ import annotations

from baselines.cmaes.policy import LinearPolicy, load_policy
from benchmark.paths import learned_policy_file
from benchmark.runs import POLICY


def make_cmaes(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped policy by training seed, or a policy file."""
    return load_policy(learned_policy_file("cmaes", skill, POLICY, policy, training_seed), skill)


__all__ = ["LinearPolicy", "load_policy", "make_cmaes"]
