"""The TD3 trainer's config (ours; not in the paper): DDPG's fields, TD3's values.

TD3 (Fujimoto et al., ICML 2018) is DDPG with clipped double-Q, target policy smoothing and
delayed actor updates; here it is the same trainer as ``ddpg`` (buffer, demonstrations, n-step
returns, snapshots, validation choice) with those options on. Why each value: the field
docstrings below and the README's "TD3" section, from the turn-and-shoot ablation
(``results/ablation_turn_and_shoot.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from baselines.ddpg.config import KICKS, OURS, PAPER, SHOTS_IN_FLIGHT, DdpgConfig
from benchmark.core.config import bounded

# Ours per skill: DDPG's per-skill values, with TD3's step budgets and kick.
TD3_OURS = {
    "go-to-ball": {**OURS["go-to-ball"], "total_steps": 150_000, "kick": "continuous"},
    "turn-and-shoot": {**OURS["turn-and-shoot"], "total_steps": 60_000, "kick": "full"},
    "shoot-goalie": {**OURS["shoot-goalie"], "total_steps": 100_000, "kick": "full"},
}


@dataclass(frozen=True)
class Td3Config(DdpgConfig):
    """TD3 from demonstrations; every field is also a ``train td3`` flag."""

    family: ClassVar[str] = "td3"
    per_skill: ClassVar[dict[str, dict[str, Any]]] = {
        skill: {**PAPER[skill], **TD3_OURS[skill]} for skill in PAPER
    }

    total_steps: int | None = bounded(None, ge=1)
    """environment steps to train for; None takes ours per skill: 60,000 for turn-and-shoot (the
    diagnosis runs still climbed at 40,000), 150,000 for go-to-ball (DDPG's curve still climbs
    there) and 100,000 for shoot-goalie (DDPG's curve is flat from about 70,000): what the 9
    TD3 runs and the 12 ablation runs allow in about two hours of two cores (measured: 125-200
    steps/s per one-thread run, two side by side)"""
    kick: str | None = bounded(None, choices=KICKS)
    """continuous or full (any kick output > 0 sent as a full-speed kick); None takes ours per
    skill: full for the two shooting skills, chosen on the ablation's validation counts (never
    evaluation); go-to-ball has no kick (continuous: its actions go out as they are)"""
    critics: int = bounded(2, ge=1)
    """TD3's clipped double-Q: two critics, the target takes their minimum (the part that made
    turn-and-shoot learn in the diagnosis)"""
    target_noise: float = bounded(0.2, ge=0)
    """TD3's target policy smoothing: Gaussian noise of this std on the target action"""
    target_noise_clip: float = bounded(0.5, ge=0)
    """TD3's clip of the target noise"""
    policy_delay: int = bounded(1, ge=1)
    """critic updates per actor update; 1, not TD3's 2 (ours: the diagnosis runs that reached
    0.91 on turn-and-shoot updated the actor every step, and a delay halves the actor's steps
    in a budget this short)"""
    shot_in_flight: str = bounded("terminal", choices=SHOTS_IN_FLIGHT)
    """a kick cut by the time limit with the ball still rolling ends the return (ours: the
    kick's reward is already the shot's whole outcome; bootstrapping there would value a state
    with no decision left)"""


@dataclass(frozen=True)
class Td3DrConfig(Td3Config):
    """TD3 over randomised worlds (``td3-dr``, ours): TD3's config with domain randomisation
    on; every field is also a ``train td3-dr`` flag."""

    family: ClassVar[str] = "td3-dr"

    randomise: bool = bounded(True, choices=(True, False))
    """train over randomised worlds (``benchmark.sim.randomisation.Randomisation``): the robust
    variant's one change from TD3"""
