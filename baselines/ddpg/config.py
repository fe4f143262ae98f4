"""The DDPG trainer's config: the paper's Table I values per skill, and ours with reasons.

Kept apart from the trainer so that the command line can list the flags without torch.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from benchmark.errors import BadInput
from benchmark.sim import PROFILES

# Table I of the paper; demonstrations from §III-C / §IV-A.
PAPER = {
    "go-to-ball": {"buffer_size": 1_000_000, "ou_sigma": 0.3, "demonstrations": 10_000},
    "turn-and-shoot": {"buffer_size": 450_000, "ou_sigma": 0.1, "demonstrations": 10_000},
    "shoot-goalie": {"buffer_size": 100_000, "ou_sigma": 0.1, "demonstrations": 0},
}


@dataclass(frozen=True)
class DdpgConfig:
    skill: str = "go-to-ball"
    """the skill to learn"""
    seed: int = 0
    """training seed: network initialisation, noise, sampling and episode seeds derive from it"""
    total_steps: int = 150_000
    """environment steps to train for (ours: what 9 runs on two cores allow in about 1.5 h)"""
    critic_lr: float = 1e-3
    """critic Adam learning rate (paper Table I)"""
    actor_lr: float = 1e-4
    """actor Adam learning rate (paper Table I)"""
    gamma: float = 0.99
    """discount (DDPG paper; ours)"""
    tau: float = 0.001
    """soft target update rate (DDPG paper; ours)"""
    batch_size: int = 64
    """minibatch size, one update per environment step (DDPG paper; ours)"""
    buffer_size: int | None = None
    """replay memory, demonstrations included; None takes Table I's per skill"""
    ou_theta: float = 0.15
    """Ornstein-Uhlenbeck mean reversion (paper Table I)"""
    ou_mu: float = 0.0
    """Ornstein-Uhlenbeck mean (paper Table I)"""
    ou_sigma: float | None = None
    """Ornstein-Uhlenbeck scale; None takes Table I's per skill: 0.3, 0.1, 0.1"""
    ou_dt: float = 1.0
    """Ornstein-Uhlenbeck time step per environment step (ours: one step, the process's unit)"""
    demonstrations: int | None = None
    """demonstration transitions put in the buffer first; None takes the paper's 10,000 for
    go-to-ball and turn-and-shoot, none for shoot-goalie"""
    learning_starts: int = 1_000
    """agent steps before the first update (ours: a varied first batch of agent transitions)"""
    snapshot_every: int = 15_000
    """steps between actor snapshots (Fig. 4's curves: 10 points a run)"""
    checkpoint_every: int = 10_000
    """steps between checkpoints, each taken at the next episode end (ours: a kill loses about a
    minute)"""
    profile: str = "default"
    """fidelity profile trained on"""

    def resolved(self) -> DdpgConfig:
        """This config with the per-skill values filled in and every field checked."""
        if self.skill not in PAPER:
            raise BadInput(f"unknown skill {self.skill!r}; choose one of {', '.join(PAPER)}")
        if self.profile not in PROFILES:
            raise BadInput(f"unknown profile {self.profile!r}")
        positive = ("total_steps", "batch_size", "snapshot_every", "checkpoint_every")
        for name in positive:
            if getattr(self, name) < 1:
                raise BadInput(f"--{name.replace('_', '-')} must be >= 1")
        if self.seed < 0 or self.learning_starts < 0:
            raise BadInput("--seed and --learning-starts must be >= 0")
        paper = PAPER[self.skill]
        filled = dataclasses.replace(
            self,
            buffer_size=paper["buffer_size"] if self.buffer_size is None else self.buffer_size,
            ou_sigma=paper["ou_sigma"] if self.ou_sigma is None else self.ou_sigma,
            demonstrations=(
                paper["demonstrations"] if self.demonstrations is None else self.demonstrations
            ),
        )
        if filled.demonstrations and self.skill == "shoot-goalie":
            raise BadInput("shoot-goalie has no demonstrations (paper §III-C)")
        if not 0 <= filled.demonstrations < filled.buffer_size:
            raise BadInput("--demonstrations must be >= 0 and below --buffer-size")
        return filled
