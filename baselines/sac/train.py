"""The SAC family's trainer: TD3's loop (``baselines.actor_critic.train``) with SAC's learner, which
explores by drawing from its policy, and its mean action as the snapshot controller that the
validation choice and the curve play (SAC papers report the mean)."""

from __future__ import annotations

from pathlib import Path

from baselines.actor_critic.policy import load_actor
from baselines.actor_critic.train import Algorithm
from baselines.actor_critic.train import train_run as td3_train_run
from baselines.sac.config import SacConfig
from baselines.sac.learner import SacLearner

SAC = Algorithm(SacLearner, load_actor)


def train_run(
    config: SacConfig,
    run: Path,
    resume: bool = False,
    workers: int = 1,
    demonstrator=None,
    tensorboard: Path | None = None,
    on_validation=None,
) -> str:
    """One SAC run on one thread (``Family.trainer``), its summary line."""
    return td3_train_run(
        config,
        run,
        resume,
        workers,
        algorithm=SAC,
        demonstrator=demonstrator,
        tensorboard=tensorboard,
        on_validation=on_validation,
    )
