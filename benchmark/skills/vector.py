"""Batched stepping: many skill environments behind gymnasium's ``VectorEnv`` interface.

On a ``BatchedWorld`` (``batched=True``; any skill with ``plays_on_batched_world``) the
sub-environments are the scenes of one world: the physics, reads and writes in bulk, NumPy
arithmetic for the lot, the skill's own Python only at resets. A step is one decision of each
sub-environment, and a shooting skill's kick takes as many world steps as its shot needs: the
world steps every deciding scene once, then only the scenes whose decision goes on, until each
has decided. Such a world has one scene per space, so that a scene waiting for the others is
paused exactly (``BatchedWorld.step``). Otherwise (``batched=False``) each sub-environment
steps its own ``World``, one after another.

The default is the faster: the batched world for go-to-ball, whose decisions are one world
step each; the ``World``s for the shooting skills. There, every vector step lasts as long as
its longest shot, and those world steps move one or two scenes each at the cost of a world step
over a batch (``make bench`` prints both). Sub-environment ``i`` keeps its own random
generator, and reset with seed ``s`` it plays the episodes a single environment reset with
``s`` plays (bit for bit where ``benchmark.sim.batched`` says so; tests hold them side by
side). The batch skips gymnasium's per-step wrappers and info merging, which cost more than the
physics.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from benchmark.sim.batched import BatchedWorld
from benchmark.skills.batch import batched_envs, clip_actions
from benchmark.skills.registry import skill_class


class SSLVectorEnv(VectorEnv):
    """``num_envs`` copies of one skill, stepped in lockstep, autoreset on the next step.

    ``infos`` always holds arrays ``success`` (bool), ``is_success`` (bool: ``success`` where
    an episode ended this step, as the single env's key Stable-Baselines3 reads, False
    elsewhere), ``time_s`` (float), ``crossing_y`` (float; NaN where the single env gives
    None: no crossing, or a skill without a goal line to cross) and ``end_reason`` (str, ""
    while an episode runs).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self, skill: str, num_envs: int, profile: str = "default", batched: bool | None = None
    ):
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        cls = skill_class(skill)
        can = getattr(cls, "plays_on_batched_world", False)  # an outside skill need not say
        one_step = getattr(cls, "one_step_decisions", True)
        if batched and not can:
            raise ValueError(f"{skill} cannot run on a BatchedWorld yet")
        if batched is None:  # the faster, as bench-sim measures: see the module docstring
            batched = can and one_step
        self.world: BatchedWorld | None = None
        if batched:
            per = None if one_step else 1  # a lone scene can pause (see above)
            self.envs, self.world = batched_envs(skill, num_envs, profile, per)
            self._decisions = self.envs[0].batch_decisions(self.world, self.envs)
        else:
            self.envs = [cls(profile=profile) for _ in range(num_envs)]
        self.num_envs = num_envs
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._obs = np.zeros((num_envs, *self.single_observation_space.shape), np.float32)
        self._needs_reset = np.zeros(num_envs, dtype=bool)

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ):
        if seed is None or isinstance(seed, int | np.integer):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"need {self.num_envs} seeds, got {len(seeds)}")
        infos = self._empty_infos()
        for i, (env, s) in enumerate(zip(self.envs, seeds, strict=True)):
            self._obs[i], info = env.reset(seed=s, options=options)
            if self.world is not None:
                self._decisions.start(i)
            infos["time_s"][i] = info["time_s"]
        self._needs_reset[:] = False
        return self._obs.copy(), infos

    def step(self, actions):
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(
                f"actions must have shape {self.action_space.shape}, got {actions.shape}"
            )
        if self.world is not None:
            return self._step_world(actions)
        n = self.num_envs
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        infos = self._empty_infos()
        success, time_s, crossing, reason = (
            infos["success"],
            infos["time_s"],
            infos["crossing_y"],
            infos["end_reason"],
        )
        obs = self._obs
        for i, env in enumerate(self.envs):
            if self._needs_reset[i]:
                obs[i], info = env.reset()
            else:
                obs[i], rewards[i], terminated[i], truncated[i], info = env.step(actions[i])
                if terminated[i] or truncated[i]:
                    reason[i] = info["end_reason"]
            success[i] = info["success"]
            time_s[i] = info["time_s"]
            y = info.get("crossing_y")
            crossing[i] = math.nan if y is None else y
        self._needs_reset = terminated | truncated
        infos["is_success"][:] = success & self._needs_reset
        return obs.copy(), rewards, terminated, truncated, infos

    def _step_world(self, actions: np.ndarray):
        """Every running scene decides, and the world steps the scenes whose decision goes on
        until none does; the ended ones are reset after the step (so no physics step moves
        their starting state)."""
        if not np.isfinite(actions).all():
            raise ValueError(f"actions must be finite, got {actions}")
        world, n, decisions = self.world, self.num_envs, self._decisions
        going = (~self._needs_reset).nonzero()[0]
        decisions.decide(going, clip_actions(actions[going].astype(np.float64)))
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        infos = self._empty_infos()
        obs = self._obs
        stepping = np.zeros(n, dtype=bool)
        while len(going):
            stepping[going] = True
            decisions.before_step(going)
            world.step(stepping)
            stepping[going] = False
            d = decisions.after_step(going)
            rewards[d.scenes] = d.reward
            terminated[d.scenes] = d.terminated
            truncated[d.scenes] = d.truncated
            infos["success"][d.scenes] = d.success
            infos["crossing_y"][d.scenes] = d.crossing_y
            infos["end_reason"][d.scenes] = d.end_reason
            obs[d.scenes] = decisions.observe(d.scenes)
            going = going[~decisions.deciding[going]]
        infos["time_s"][:] = world.time_s
        for i in self._needs_reset.nonzero()[0]:
            obs[i], info = self.envs[i].reset()
            self._decisions.start(i)
            infos["time_s"][i] = info["time_s"]
        self._needs_reset = terminated | truncated
        infos["is_success"][:] = infos["success"] & self._needs_reset
        return obs.copy(), rewards, terminated, truncated, infos

    def _empty_infos(self) -> dict[str, np.ndarray]:
        n = self.num_envs
        return {
            "success": np.zeros(n, dtype=bool),
            "is_success": np.zeros(n, dtype=bool),
            "time_s": np.zeros(n),
            "crossing_y": np.full(n, math.nan),
            "end_reason": np.full(n, "", dtype=object),
        }

    def render(self):
        if self.world is not None:
            return None  # draw_world draws a World; a batch has no single one to draw
        return self.envs[0].render()

    def close(self, **kwargs) -> None:
        self.envs.clear()


def vector_entry_point(skill: str) -> Callable[..., SSLVectorEnv]:
    """The ``vector_entry_point`` of a skill's id: ``make_vec(id, n, "vector_entry_point")``."""

    def make(num_envs: int, profile: str = "default", **kwargs: Any) -> SSLVectorEnv:
        if kwargs:
            raise TypeError(f"SSLVectorEnv takes profile only, not {', '.join(kwargs)}")
        return SSLVectorEnv(skill, num_envs, profile)

    return make
