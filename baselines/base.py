"""The one interface every controller family implements, and the two trivial controllers.

Controllers see observations only (never the simulator) and emit actions in [-1, 1].
``act`` takes one observation ``(obs_dim,)`` or a batch ``(n, obs_dim)`` and answers in kind.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from benchmark.errors import BadInput
from benchmark.skills.demonstrations import DEMO_ACTIONS

ACTION_DIMS = {"go-to-ball": 3, "turn-and-shoot": 3, "shoot-goalie": 2}


@runtime_checkable
class Controller(Protocol):
    skill: str

    def reset(self, seed: int | None = None) -> None:
        """Called before every episode, with that episode's seed."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Action(s) in [-1, 1] for one observation or a batch of them."""


class RandomController:
    """Uniform random actions: the floor every family should beat."""

    def __init__(self, skill: str):
        self.skill = skill
        self._dim = ACTION_DIMS[skill]
        self._rng = np.random.default_rng(0)

    def reset(self, seed: int | None = None) -> None:
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        shape = (*obs.shape[:-1], self._dim)
        return self._rng.uniform(-1.0, 1.0, shape).astype(np.float32)


class ScriptedController:
    """The demonstration action, always (drive straight on; or full kick without turning)."""

    def __init__(self, skill: str):
        if skill not in DEMO_ACTIONS:
            raise BadInput(f"no scripted policy for {skill}; use random or handcoded")
        self.skill = skill
        self._action = np.asarray(DEMO_ACTIONS[skill], dtype=np.float32)

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        return np.broadcast_to(self._action, (*obs.shape[:-1], len(self._action))).copy()
