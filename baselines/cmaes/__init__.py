"""CMA-ES linear policies (paper §III-C): the controller (``policy``, NumPy only) and its
trainer (``train``)."""

from __future__ import annotations

from baselines.cmaes.policy import LinearPolicy, load_policy
from benchmark.errors import BadInput
from benchmark.paths import policy_dir
from benchmark.runs import POLICY


def make_cmaes(skill: str, policy: str | None = None, training_seed: int | None = None, **_):
    """A shipped policy by training seed, or a policy file."""
    if policy is None:
        if training_seed is None:
            raise BadInput("cmaes needs --training-seed K (a shipped run) or --policy FILE")
        policy = str(policy_dir("cmaes", skill, training_seed) / POLICY)
    return load_policy(policy, skill)


__all__ = ["LinearPolicy", "load_policy", "make_cmaes"]
