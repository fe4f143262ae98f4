"""The SAC family's trainer: TD3's loop (``baselines.td3.train``) with SAC's learner, which
explores by drawing from its policy, and its mean action as the snapshot controller that the
validation choice and the curve play (SAC papers report the mean)."""

from __future__ import annotations

from pathlib import Path

from baselines.sac.config import SacConfig
from baselines.sac.learner import SacLearner
from baselines.td3.policy import load_actor
from baselines.td3.train import Algorithm
from baselines.td3.train import train_run as td3_train_run

SAC = Algorithm(SacLearner, load_actor)


def train_run(config: SacConfig, run: Path, resume: bool = False, workers: int = 1) -> str:
    """One SAC run on one thread (``Family.trainer``), its summary line."""
    return td3_train_run(config, run, resume, workers, algorithm=SAC)
