"""The one interface every controller implements (built in or outside), its check, and the two
trivial controllers.

Controllers see observations only (never the simulator) and emit actions in [-1, 1] (the
environments clip anything outside). The protocol:

- ``reset(seed)`` is called before every episode with that episode's seed;
- ``act(obs)`` answers one observation ``(obs_dim,)`` with one action ``(action_dim,)``;
- ``batchable`` (optional, default False) declares the controller memoryless: the harness may
  then call ``act`` on a batch ``(n, obs_dim)`` of unrelated episodes, answered ``(n,
  action_dim)``, and skips ``reset``. A controller with memory (a recurrent policy, a state
  machine) leaves it False and plays one episode at a time;
- ``episode_notes()`` (optional, a controller with memory) answers, at an episode's end, a dict
  of what it did (a play: the stage that ended the episode), which the harness keeps as extra
  columns of the per-episode records;
- ``lanes(n)`` (optional, a controller with memory) answers an object that plays ``n``
  episodes side by side, each lane with its own memory: ``reset(lane, seed)`` before each
  episode, ``act(lanes, obs)`` with one observation row per lane, ``episode_notes(lane)`` at
  its end; or None when it cannot. The harness then plays a batch of episodes as it does a
  memoryless controller's (a play of memoryless primitives calls each primitive once per
  decision, on the lanes in its stage), and every lane must play as the controller alone would;
- ``name`` (optional, an outside controller) names its table row and files in place of its
  ``module:factory`` (``baselines.registry.declared_name`` says which names are taken).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from benchmark.core.errors import BadInput
from benchmark.skills import skill_spec


@runtime_checkable
class Controller(Protocol):
    """What the harness calls. A class may also set ``batchable = True`` (memoryless: ``act``
    on a batch of unrelated episodes, no ``reset``); without it, it plays one episode at a time.
    ``check_controller`` checks all three before any episode is played."""

    def reset(self, seed: int | None = None) -> None:
        """Called before every episode, with that episode's seed."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Action(s) in [-1, 1] for one observation or a batch of them."""


class RandomController:
    """Uniform random actions: the floor every family should beat."""

    def __init__(self, skill: str):
        self.skill = skill
        self._dim = skill_spec(skill).action_dim
        self._rng = np.random.default_rng(0)

    def reset(self, seed: int | None = None) -> None:
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        shape = (*obs.shape[:-1], self._dim)
        return self._rng.uniform(-1.0, 1.0, shape).astype(np.float32)

    def lanes(self, n: int) -> RandomLanes:
        """``n`` episodes side by side, each drawing from its own generator."""
        return RandomLanes(self._dim, n)


class RandomLanes:
    """Random actions for ``n`` episodes side by side: each lane's generator is seeded by its
    episode's seed, as ``RandomController.reset`` seeds one, and draws that lane's action only,
    so each lane plays the controller's episode alone."""

    def __init__(self, action_dim: int, n: int):
        self._dim = action_dim
        self._rngs = [np.random.default_rng(0) for _ in range(n)]

    def reset(self, lane: int, seed: int | None = None) -> None:
        self._rngs[lane] = np.random.default_rng(seed)

    def act(self, lanes, obs: np.ndarray) -> np.ndarray:
        rows = [self._rngs[k].uniform(-1.0, 1.0, self._dim) for k in lanes]
        return np.array(rows).astype(np.float32)

    def episode_notes(self, lane: int) -> dict[str, object]:
        return {}


class ScriptedController:
    """The demonstration action, always (drive straight on; or full kick without turning)."""

    def __init__(self, skill: str):
        demo_action = skill_spec(skill).demo_action
        if demo_action is None:
            raise BadInput(f"no scripted policy for {skill}; use random or handcoded")
        self.skill = skill
        self._action = np.asarray(demo_action, dtype=np.float32)

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        return np.broadcast_to(self._action, (*obs.shape[:-1], len(self._action))).copy()


def check_controller(controller: object, skill: str, name: str = "the controller") -> None:
    """BadInput unless ``controller`` follows the protocol for ``skill``: ``reset`` and ``act``
    callable, ``batchable`` a bool if given, and the answers' shapes right on a probe input."""
    for method in ("reset", "act"):
        if not callable(getattr(controller, method, None)):
            raise BadInput(f"{name} has no {method}() method (see baselines.base.Controller)")
    batchable = getattr(controller, "batchable", False)
    if not isinstance(batchable, bool):
        raise BadInput(f"{name}: batchable must be True or False, got {batchable!r}")
    spec = skill_spec(skill)
    probe = np.zeros((2, spec.obs_dim), np.float32)
    controller.reset(0)
    one = np.asarray(controller.act(probe[0]))
    if one.shape != (spec.action_dim,):
        raise BadInput(
            f"{name}: act(obs) must answer shape ({spec.action_dim},) for {skill}, got {one.shape}"
        )
    if batchable:
        many = np.asarray(controller.act(probe))
        if many.shape != (2, spec.action_dim):
            raise BadInput(
                f"{name} declares batchable, but act on a batch of 2 answered {many.shape}, not "
                f"(2, {spec.action_dim})"
            )
