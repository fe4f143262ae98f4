"""TD3 from demonstrations (ours; not in the paper): the actor-critic trainer's config
(``baselines/actor_critic/config.py``), whose defaults are TD3's (clipped double-Q, target
policy smoothing and a declared actor delay, Fujimoto et al., ICML 2018), with TD3's step
budgets and kick per skill and its attack settings; ``Td3DrConfig`` its twin over randomised
worlds.

Kept apart from the trainer so that the command line can list the flags without torch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from baselines.actor_critic.config import OURS, PAPER, ActorCriticConfig
from benchmark.core.config import Searched, bounded

# Ours per skill: DDPG's per-skill values and the protocol's budgets, with TD3's kick.
TD3_OURS = {
    "go-to-ball": {**OURS["go-to-ball"], "kick": "continuous"},
    "turn-and-shoot": {**OURS["turn-and-shoot"], "kick": "full"},
    "shoot-goalie": {**OURS["shoot-goalie"], "kick": "full"},
    "shoot-moving-goalie": {**OURS["shoot-goalie"], "kick": "full"},
}

# attack (ours, not in the paper): the three primitives in one task, so one TD3 run of it has
# the sum of the primitives' TD3 budgets (issue 30; 310,000 steps when it shipped, before the
# budget study) and the demonstrations of its hand-coded controller, the hand-coded play
# (10,000 transitions: the paper's count); its reward is shoot-goalie's, so shoot-goalie's
# n-step returns; most of an episode is driving, so go-to-ball's buffer and noise;
# turn-and-shoot's share of each batch from the demonstrations (the one primitive trained with
# them kept in play) and its start.
TD3_ATTACK = {
    "buffer_size": PAPER["go-to-ball"]["buffer_size"],
    "ou_sigma": PAPER["go-to-ball"]["ou_sigma"],
    "demonstrations": 10_000,
    "demo_source": "handcoded",
    "total_steps": sum(TD3_OURS[s]["total_steps"] for s in PAPER if s != "shoot-moving-goalie"),
    "n_step": OURS["shoot-goalie"]["n_step"],
    "demo_fraction": OURS["turn-and-shoot"]["demo_fraction"],
    "random_steps": 0,
    "learning_starts": OURS["turn-and-shoot"]["learning_starts"],
    "tau": OURS["turn-and-shoot"]["tau"],
    "batch_size": OURS["turn-and-shoot"]["batch_size"],
    "kick": "full",
}


# What its tuning chose (issue 51), per skill; a skill without a tuning record keeps ours.
# td3-dr takes them too: it is TD3 on randomised worlds. Turn-and-shoot: trial 8 of 12
# (0.875 on validation at 50,000 steps; results/tuning/td3/turn-and-shoot.md): one-step
# returns, a tenth of each batch from the demonstrations, a faster target (tau 0.0139) and a
# slow actor (3.9e-5, near the space's floor), the full kick.
TD3_TUNED: dict[str, dict[str, Any]] = {
    "turn-and-shoot": {
        "critic_lr": 0.001682,
        "actor_lr": 3.945e-05,
        "tau": 0.01386,
        "batch_size": 64,
        "ou_sigma": 0.2,
        "n_step": 1,
        "demo_fraction": 0.1,
        "demo_source": "paper",
        "kick": "full",
    },
}


@dataclass(frozen=True)
class Td3Config(ActorCriticConfig):
    """TD3 from demonstrations; every field is also a ``train td3`` flag."""

    family: ClassVar[str] = "td3"
    per_skill: ClassVar[dict[str, dict[str, Any]]] = {
        **{
            skill: {**PAPER[skill], **TD3_OURS[skill], **TD3_TUNED.get(skill, {})}
            for skill in PAPER
        },
        "attack": TD3_ATTACK,
    }
    tuned: ClassVar[dict[str, dict[str, Any]]] = TD3_TUNED


@dataclass(frozen=True)
class Td3DrConfig(Td3Config):
    """TD3 over randomised worlds (``td3-dr``, ours): TD3's config with domain randomisation
    on; every field is also a ``train td3-dr`` flag."""

    family: ClassVar[str] = "td3-dr"
    # the robust twin trains where its transfer is measured: the paper's three skills
    per_skill: ClassVar[dict[str, dict[str, Any]]] = {
        skill: values
        for skill, values in Td3Config.per_skill.items()
        if skill not in ("shoot-moving-goalie", "attack")
    }

    randomise: bool = bounded(True, choices=(True, False))
    """train over randomised worlds (``benchmark.sim.randomisation.Randomisation``): the robust
    variant's one change from TD3"""


# Ours, so every value the paper's DDPG keeps fixed is open too (issue 51): the learning rates,
# τ, batch, the exploration noise, n-step, the demonstrations' share and source, and the kick
# (on the shooting skills), decided on every trial instead of one seed's validation sums.
# td3-dr takes TD3's tuned values: it is TD3 on randomised worlds.
TD3_SEARCH = {
    "critic_lr": Searched(low=1e-4, high=3e-3, log=True),
    "actor_lr": Searched(low=3e-5, high=1e-3, log=True),
    "tau": Searched(low=5e-4, high=2e-2, log=True),
    "batch_size": Searched(choices=(64, 128, 256)),
    "ou_sigma": Searched(choices=(0.05, 0.1, 0.2, 0.3)),
    "n_step": Searched(choices=(1, 3, 5, 10)),
    "demo_fraction": Searched(choices=(None, 0.1, 0.25, 0.5)),
    "demo_source": Searched(choices=("paper", "handcoded")),
    "kick": Searched(choices=("continuous", "full")),
}
