"""A batchable controller whose ``act`` runs a small ``torch.nn`` MLP over the batch: the
harness's check of it on a batch starts torch's OpenMP pool in the parent before the workers
fork (``tests/test_harness.py`` plays it on two workers, which hung before
``benchmark.core.workers``)."""

from __future__ import annotations

import numpy as np
import torch

from benchmark.skills import skill_spec


class TorchMlp:
    batchable = True

    def __init__(self, skill: str):
        spec = skill_spec(skill)
        torch.manual_seed(0)
        self.net = torch.nn.Sequential(
            torch.nn.Linear(spec.obs_dim, 256),
            torch.nn.ReLU(),
            torch.nn.Linear(256, 256),
            torch.nn.ReLU(),
            torch.nn.Linear(256, spec.action_dim),
            torch.nn.Tanh(),
        )

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.net(torch.as_tensor(np.asarray(obs, np.float32))).numpy()


def make(skill: str) -> TorchMlp:
    return TorchMlp(skill)
