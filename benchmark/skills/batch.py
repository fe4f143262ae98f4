"""A skill's decisions for many scenes of one ``BatchedWorld``, as arrays over the scenes.

A skill environment plays one decision per ``step``: go-to-ball's takes one world step, a
shooting skill's kick takes as many as the shot needs (``ShootingEnv._play_out_shot``). Here
every scene of a batch goes through the same world steps in the same order as its own
environment would, but the batch steps all scenes together: a scene whose decision needs more
world steps is *busy* (it takes no new decision) until its decision ends. The environments'
own starting-state and observation code runs at resets, on a ``SceneView``; the per-step work
is the skill's ``batch_commands``, ``batch_observe`` and its ``batch_decisions`` tracker, whose
``before_step`` and ``after_step`` bracket each world step and whose ``observe`` gives the
observations of the scenes whose decision ended.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from benchmark.sim.batched import BatchedWorld
from benchmark.sim.scene_view import SceneView
from benchmark.skills.registry import skill_class


@dataclass
class Decided:
    """The decisions that ended with a world step: arrays over ``scenes`` (an index array)."""

    scenes: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    success: np.ndarray
    crossing_y: np.ndarray
    """m, where the ball crossed the goal line (NaN where it did not)"""
    end_reason: np.ndarray
    """object array: the episode's end reason, "" where it goes on"""


class OneStepDecisions:
    """Every decision is one world step (go-to-ball): the skill's ``batch_outcome`` says how
    each ended; the time limit truncates as ``SSLSkillEnv.step`` does."""

    def __init__(self, env, world: BatchedWorld):
        self.env, self.world = env, world

    @property
    def deciding(self) -> np.ndarray:
        """Which scenes take a decision at the next step (bool per scene)."""
        return np.ones(self.world.n, dtype=bool)

    def start(self, scene: int) -> None:
        """Scene ``scene`` begins an episode."""

    def decide(self, scenes: np.ndarray, actions: np.ndarray) -> None:
        """Send the clipped actions of the deciding ``scenes`` as their world commands."""
        self.world.command(self.env.batch_commands(actions), scenes)

    def before_step(self, scenes: np.ndarray) -> None:
        """What the skill does before each world step of ``scenes`` (besides the robot)."""

    def observe(self, scenes: np.ndarray) -> np.ndarray:
        """The observations of ``scenes`` (float32 rows), as each environment's ``_observe``."""
        return self.env.batch_observe(self.world.observe(scenes))

    def after_step(self, scenes: np.ndarray) -> Decided:
        """The decisions of the stepped ``scenes`` that ended with this step."""
        reward, ended, success = self.env.batch_outcome(self.world, scenes)
        reason = np.where(ended, "success", "").astype(object)
        return limit_time(self.env, self.world, scenes, reward, ended, success, reason)


def clip_actions(actions: np.ndarray) -> np.ndarray:
    """Float64 actions clipped to [-1, 1] as ``SSLSkillEnv._check_action`` clips them
    (``np.clip``'s values for finite actions, without its wrapper's cost)."""
    return np.minimum(np.maximum(actions, -1.0), 1.0)


def limit_time(env, world, scenes, reward, terminated, success, reason, crossing_y=None):
    """``SSLSkillEnv.step``'s time limit over decided scenes: a shot still rolling at the limit
    (``timeout``) is truncated; an open episode past it is truncated with the timeout reward."""
    late = world.time_s[scenes] >= env.skill.time_limit_s - 1e-9
    rolling = reason == "timeout"
    over = (reason == "") & late
    reason[over] = "timeout"
    reward = reward + np.where(over, env._timeout_reward(), 0.0)
    terminated = terminated & ~rolling
    crossing = np.full(len(scenes), np.nan) if crossing_y is None else crossing_y
    return Decided(scenes, reward, terminated, rolling | over, success, crossing, reason)


def batched_envs(
    skill: str, n: int, profile: str, scenes_per_space: int | None = None
) -> tuple[list, BatchedWorld]:
    """``n`` environments of a skill whose worlds are the scenes of one ``BatchedWorld``
    (``scenes_per_space``: the world's; default its own)."""
    cls = skill_class(skill)
    envs = [cls(profile=profile) for _ in range(n)]
    moving = getattr(cls, "moving_goalie", False)
    static = getattr(cls, "has_goalie", False) and not moving
    world = BatchedWorld(envs[0].sim_params, n, static, scenes_per_space, moving)
    for i, env in enumerate(envs):
        env.world = SceneView(world, i)
    return envs, world
