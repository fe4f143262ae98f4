"""The paper's DDPG (§III-B, Table I) as a config of the actor-critic trainer: its config
(``baselines/actor_critic/config.py``, whose defaults are TD3's) with one critic, no target
smoothing and no delay, as Stable-Baselines3 defines DDPG, and the paper's per-skill values.

Kept apart from the trainer so that the command line can list the flags without torch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from baselines.actor_critic.config import (
    KICKS,
    OURS,
    PAPER,
    SHOTS_IN_FLIGHT,
    ActorCriticConfig,
)
from benchmark.core.config import Searched, bounded

# What its tuning chose where the paper is silent (issue 51), per skill; a skill without a
# tuning record keeps ours. Turn-and-shoot: trial 4 of 12 (0.632 on validation at 50,000
# steps; results/tuning/ddpg/turn-and-shoot.md): 3-step returns, a tenth of each batch from
# the demonstrations, a slower target and learning from the first step.
DDPG_TUNED: dict[str, dict[str, Any]] = {
    "turn-and-shoot": {
        "n_step": 3,
        "demo_fraction": 0.1,
        "tau": 0.001426,
        "batch_size": 64,
        "learning_starts": 0,
    },
}


@dataclass(frozen=True)
class DdpgConfig(ActorCriticConfig):
    """DDPG as the paper trains it; every field is also a ``train ddpg`` flag. The fields below
    are where it differs from TD3; their defaults are the paper's DDPG."""

    family: ClassVar[str] = "ddpg"
    per_skill: ClassVar[dict[str, dict[str, Any]]] = {
        skill: {**PAPER[skill], **OURS[skill], **DDPG_TUNED.get(skill, {})} for skill in PAPER
    }
    tuned: ClassVar[dict[str, dict[str, Any]]] = DDPG_TUNED

    kick: str = bounded("continuous", choices=KICKS)
    """how the actor's kick output becomes the action sent (shooting skills): continuous sends
    it as it is (the paper: a kick of a x 6.5 m/s when a > 0); full sends any a > 0 as +1, a
    full-speed kick (learner-side; the environment accepts either). The buffer keeps the
    actor's own output either way"""

    critics: int = bounded(1, ge=1)
    """critics trained side by side; the target takes their minimum (1: DDPG; 2: TD3's clipped
    double-Q, Fujimoto et al. 2018)"""

    target_noise: float = bounded(0.0, ge=0)
    """std of the Gaussian noise on the target actor's action (0: DDPG; 0.2: TD3's target
    policy smoothing)"""

    target_noise_clip: float = bounded(0.5, ge=0)
    """the target noise is clipped to +-this (TD3: 0.5; unused when target_noise is 0)"""

    policy_delay: int = bounded(1, ge=1)
    """critic updates per actor and target update (1: DDPG; TD3's paper uses 2)"""

    shot_in_flight: str = bounded("bootstrap", choices=SHOTS_IN_FLIGHT)
    """the target of a step that kicked and was then cut by the time limit while the ball still
    rolled: bootstrap (as any truncation; what the shipped DDPG runs did) or terminal (the
    kick's reward is already the whole outcome: the robot has no decision left)"""


# What the paper leaves open, and so what tuning may search (issue 51): Table I's learning
# rates, replay sizes and OU noise and §III-C's demonstrations stay as the paper fixes them.
DDPG_SEARCH = {
    "n_step": Searched(choices=(1, 3, 5, 10)),
    "demo_fraction": Searched(choices=(None, 0.1, 0.25, 0.5)),
    "tau": Searched(low=5e-4, high=1e-2, log=True),
    "batch_size": Searched(choices=(64, 128, 256)),
    "learning_starts": Searched(choices=(0, 1_000, 5_000)),
}
