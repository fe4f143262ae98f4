"""SAC from demonstrations (ours, not in the paper): Soft Actor-Critic (Haarnoja et al. 2018,
automatic entropy tuning) on TD3's trainer, the stochastic policy the paper's §V proposes for
the open angle. Its runs ship as ``actor.npz`` and play in two declared modes: ``sac``, the
mean action (what SAC papers report), and ``sac-sampled``, draws from the policy seeded per
episode (``policy``)."""

from __future__ import annotations

from baselines.actor_critic import actor_critic_family, shipped_actor
from baselines.family import Family
from baselines.sac.config import SAC_SEARCH, SacConfig
from baselines.sac.policy import load_sac_actor

FAMILY = actor_critic_family(
    "sac",
    "SAC from demonstrations, its mean action (ours, not in the paper)",
    SacConfig,
    SAC_SEARCH,
    load=load_sac_actor,  # its mean action
    trainer="baselines.sac.train:train_run",
)
make_sac = FAMILY.make


def _load_sampled(path, skill: str):
    """A SAC actor drawing from its policy, one generator per episode seed."""
    return load_sac_actor(path, skill, mode="sampled")


make_sac_sampled = shipped_actor("sac", _load_sampled)  # the same runs, sampling


SAMPLED_FAMILY = Family(
    name="sac-sampled",
    make=make_sac_sampled,
    about="SAC's shipped runs drawing from their policies (ours, not in the paper)",
    learned=True,
    takes_policy=True,
    runs_of="sac",
)

__all__ = ["FAMILY", "SAMPLED_FAMILY", "SacConfig", "make_sac", "make_sac_sampled"]
