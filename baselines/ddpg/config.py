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
# Ours per skill, where the paper is silent (the reasons are in the field docstrings and the
# README's modelling choices).
OURS = {
    "go-to-ball": {
        "total_steps": 200_000,
        "n_step": 1,
        "demo_fraction": None,
        "random_steps": 0,
        "learning_starts": 1_000,
    },
    "turn-and-shoot": {
        "total_steps": 100_000,
        "n_step": 10,
        "demo_fraction": 0.5,
        "random_steps": 0,
        "learning_starts": 1_000,
    },
    "shoot-goalie": {
        "total_steps": 150_000,
        "n_step": 10,
        "demo_fraction": 0.0,
        "random_steps": 5_000,
        "learning_starts": 5_000,
    },
}


@dataclass(frozen=True)
class DdpgConfig:
    skill: str = "go-to-ball"
    """the skill to learn"""
    seed: int = 0
    """training seed: network initialisation, noise, sampling and episode seeds derive from it"""
    total_steps: int | None = None
    """environment steps to train for; None takes ours per skill (what 9 runs on two cores
    allow in about an hour: go-to-ball's curve still climbs at 150,000; turn-and-shoot peaks
    near 30,000 and holds the ball to the time limit from about 70,000 on)"""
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
    random_steps: int | None = None
    """first steps acted uniformly at random instead of by the noisy actor; None takes ours per
    skill (as TD3 and Stable-Baselines3 start: the critic sees the whole action range, strong
    kicks included, which OU noise around an untrained actor's output of 0 never reaches)"""
    learning_starts: int | None = None
    """steps before the first update; None takes ours per skill: the end of the random steps,
    or 1,000 (a varied first batch of transitions)"""
    n_step: int | None = None
    """steps summed in each return before bootstrapping; None takes ours per skill (DDPG from
    demonstrations, Vecerik et al. 2017: a kick's reward reaches the turn that set it up ten
    times sooner than with one-step targets and tau = 0.001; go-to-ball learned slower with 10)"""
    demo_fraction: float | None = None
    """share of each batch drawn from the demonstrations (the rest from the agent's own
    transitions); None takes ours per skill, where go-to-ball's None samples the whole buffer
    uniformly (DDPG from demonstrations keeps them in play by prioritised replay; uniform
    sampling dilutes 10,000 of them below 7 % by 150,000 steps)"""
    snapshot_every: int = 10_000
    """steps between actor snapshots (Fig. 4's points, and the candidates for the shipped actor)"""
    validation_episodes: int = 200
    """training-side validation episodes (seeds from 900,000 on, never evaluation seeds) each
    snapshot plays at the end of a run; the one that succeeds most (the later of equals) is the
    run's actor (ours, as the CMA-ES runs choose: the curves swing by tens of points between
    snapshots, and the last one is as likely to sit in a dip as any)"""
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
        paper, ours = PAPER[self.skill], OURS[self.skill]
        filled = dataclasses.replace(
            self,
            **{
                name: value if getattr(self, name) is None else getattr(self, name)
                for name, value in {**paper, **ours}.items()
            },
        )
        return filled._checked()

    def _checked(self) -> DdpgConfig:
        positive = (
            "total_steps",
            "batch_size",
            "snapshot_every",
            "checkpoint_every",
            "n_step",
            "validation_episodes",
        )
        for name in positive:
            if getattr(self, name) < 1:
                raise BadInput(f"--{name.replace('_', '-')} must be >= 1")
        if self.demo_fraction is not None and not 0 <= self.demo_fraction <= 1:
            raise BadInput("--demo-fraction must be in [0, 1]")
        if min(self.seed, self.learning_starts, self.random_steps) < 0:
            raise BadInput("--seed, --learning-starts and --random-steps must be >= 0")
        if self.demonstrations and self.skill == "shoot-goalie":
            raise BadInput("shoot-goalie has no demonstrations (paper §III-C)")
        if not 0 <= self.demonstrations < self.buffer_size:
            raise BadInput("--demonstrations must be >= 0 and below --buffer-size")
        return self
