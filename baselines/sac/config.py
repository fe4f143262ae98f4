"""The SAC config (ours, not in the paper): TD3's trainer, buffer, demonstrations, n-step
returns, snapshots and validation choice, with a stochastic actor and the entropy term of Soft
Actor-Critic (Haarnoja et al. 2018, with automatic entropy tuning), the stochastic method the
paper's §V proposes for the open angle.

Kept apart from the trainer so that the command line can list the flags without torch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from baselines.actor_critic.config import KICKS, PAPER, SHOTS_IN_FLIGHT, ActorCriticConfig
from baselines.td3.config import TD3_OURS, TD3_SEARCH
from benchmark.core.config import Searched, bounded

# Ours per skill: TD3's values (the shooting skills kick full, as TD3's ablation chose), and
# the entropy temperature's start: Stable-Baselines3 starts at 1.0 for rewards of order 1 per
# step; ours come once per episode, of size 1, so 0.1 keeps the entropy bonus below a goal's
# reward from the first updates.
SAC_OURS = {skill: {**values, "initial_alpha": 0.1} for skill, values in TD3_OURS.items()}


# What its tuning chose (issue 51), per skill; a skill without a tuning record keeps ours.
# Turn-and-shoot: trial 13 of 12 finished (0.970 on validation at 50,000 steps;
# results/tuning/sac/turn-and-shoot.md). Every trial above 0.8 shared batch 256, 5-step returns
# and the full kick; this one learned from the paper's aimed-kick demonstrations, half of each
# batch, with a slow critic (1.3e-4), a fast actor (9.5e-4) and a slow target (tau 0.001).
SAC_TUNED: dict[str, dict[str, Any]] = {
    "turn-and-shoot": {
        "critic_lr": 0.0001313,
        "actor_lr": 0.0009537,
        "tau": 0.0009939,
        "batch_size": 256,
        "n_step": 5,
        "demo_fraction": 0.5,
        "demo_source": "paper",
        "kick": "full",
        "initial_alpha": 0.1455,
    },
}


@dataclass(frozen=True)
class SacConfig(ActorCriticConfig):
    """SAC from demonstrations; every field is also a ``train sac`` flag. The fields below are
    where it differs from TD3; the target smoothing and delay fields are unused (SAC's target
    is the entropy-regularised value of a sampled action, and its actor steps every update)."""

    family: ClassVar[str] = "sac"
    per_skill: ClassVar[dict[str, dict[str, Any]]] = {
        skill: {**PAPER[skill], **SAC_OURS[skill], **SAC_TUNED.get(skill, {})} for skill in PAPER
    }
    tuned: ClassVar[dict[str, dict[str, Any]]] = SAC_TUNED

    kick: str | None = bounded(None, choices=KICKS)
    """continuous or full (any kick output > 0 sent as a full-speed kick); None takes TD3's per
    skill: full for the shooting skills (its ablation's choice), continuous for go-to-ball"""
    critics: int = bounded(2, ge=1)
    """two critics, the target taking their minimum (SAC's clipped double-Q, as TD3's)"""
    target_noise: float = bounded(0.0, ge=0)
    """unused by SAC (its target action is a sample of the policy)"""
    policy_delay: int = bounded(1, ge=1)
    """unused by SAC: the actor and the temperature step with every critic update"""
    shot_in_flight: str = bounded("terminal", choices=SHOTS_IN_FLIGHT)
    """a kick cut by the time limit with the ball still rolling ends the return (as TD3)"""
    initial_alpha: float | None = bounded(None, gt=0)
    """the entropy temperature's start; None takes the skill's (ours: 0.1, see ``SAC_OURS``;
    its tuning's choice where it has one)"""
    alpha_lr: float = bounded(1e-4, gt=0)
    """the temperature's Adam learning rate (ours: the actor's, so that the two move together)"""
    target_entropy: float | None = bounded(None, le=0)
    """the entropy the temperature steers the policy to, nats; None takes -action_dim
    (Haarnoja et al. 2018's heuristic)"""
    log_std_min: float = bounded(-20.0)
    """the actor's log standard deviation is clamped into [log_std_min, log_std_max] (the
    values of Haarnoja et al.'s and Stable-Baselines3's implementations)"""
    log_std_max: float = bounded(2.0)
    """see log_std_min"""


# TD3's search (ours), with the temperature's start for the exploration noise SAC has none of.
SAC_SEARCH = {
    **{k: v for k, v in TD3_SEARCH.items() if k != "ou_sigma"},
    "initial_alpha": Searched(low=0.01, high=0.5, log=True),
}
