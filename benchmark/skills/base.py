"""What the skill environments share: parameters, angle helpers, action checks, time limit."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from benchmark.sim import World, make_params
from benchmark.sim.randomisation import Randomisation, episode_rng
from benchmark.sim.render import draw_world
from benchmark.skills.batch import OneStepDecisions

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class SkillParams:
    """Episode settings of ours (design §4 leaves them to us), shared by the skills (attack
    sets its own time limit)."""

    time_limit_s: float = 10.0  # design §4: the paper's three skills and the moving goalie
    spawn_margin_m: float = 0.3  # design §4: go-to-ball robot at least this far inside the lines
    ball_distance_min_m: float = 0.5  # design §4: go-to-ball
    ball_distance_max_m: float = 2.5  # design §4: go-to-ball
    shooter_x_m: tuple[float, float] = (0.0, 4.5)  # design §4: turn-and-shoot / shoot-goalie region
    shooter_y_m: tuple[float, float] = (-3.0, 3.0)
    ball_stopped_mps: float = 0.01  # ours: a shot whose ball is slower than this has ended
    goalie_clearance_m: float = 0.10  # paper §III-C: ball surface to each side of the goalie
    kick_reward_margin_rad: float = 0.05  # paper §III-C, turn-and-shoot reward
    kick_reward_speed_scale_mps: float = 5.0  # paper §III-C, turn-and-shoot reward
    ball_lost_reward: float = -0.5  # paper §III-C, turn-and-shoot reward
    contact_reward: float = 100.0  # paper §III-C, go-to-ball reward


def wrap_angle(a: float) -> float:
    """The angle in [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


def wrap_angles(a: np.ndarray) -> np.ndarray:
    """``wrap_angle`` element by element (NumPy's remainder rounds as Python's %)."""
    return (a + math.pi) % TWO_PI - math.pi


def to_robot_frame(c, s, x, y) -> tuple:
    """The field-frame vector (x, y) in the frame of a robot whose heading has cosine ``c`` and
    sine ``s`` (x ahead, y to the left): floats or arrays alike, rounded the same either way."""
    return c * x + s * y, -s * x + c * y


def angle_between(a: float, b: float) -> float:
    """The inferior (unsigned, <= pi) angle between two directions."""
    return abs(wrap_angle(a - b))


class SSLSkillEnv(gym.Env):
    """Base of the skill environments: one ``World``, fidelity profile, time limit, rendering.

    Subclasses define ``_place`` (the starting state), ``_observe`` and ``_act`` (one decision).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 60}
    shoots = False  # whether info carries ``crossing_y`` (m, where the ball crossed the goal line)
    kick_index: int | None = None  # the action component that fires the kicker (a > 0), if any
    # whether batch_commands, batch_observe and batch_decisions play it on a BatchedWorld
    plays_on_batched_world = False
    # whether every decision is one world step (a shooting skill's kick plays its shot out)
    one_step_decisions = True
    # where the harness plays a memoryless controller's cells: "batched" where the batched
    # world (the same records) was measured faster (docs/performance.md, "The batched world")
    harness_world = "reference"

    def __init__(
        self,
        profile: str = "default",
        render_mode: str | None = None,
        skill_params: SkillParams | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; only 'rgb_array' is supported")
        self.profile = profile
        self.sim_params = make_params(profile)
        self.skill = skill_params or SkillParams()
        self.render_mode = render_mode
        self.world = World(self.sim_params, rng=self.np_random)
        self.field = self.sim_params.field
        self.on_world_step: Callable[[], None] | None = None  # e.g. to record every frame
        self._episode_over = True  # until the first reset
        self._randomisation: tuple[Randomisation, int] | None = None

    def randomise(self, randomisation: Randomisation, training_seed: int) -> None:
        """Train over randomised worlds: every reset with a seed draws this episode's physical
        and sensing parameters (from the training seed and the episode seed). Only trainers
        call this; evaluation never randomises."""
        self._randomisation = (randomisation, training_seed)

    def _world_step(self) -> None:
        self.world.step()
        if self.on_world_step is not None:
            self.on_world_step()

    # -- gymnasium API ------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        if self._randomisation is not None and seed is not None:
            randomisation, training_seed = self._randomisation
            self.sim_params = randomisation.draw(episode_rng(training_seed, seed))
            self.world = World(self.sim_params, rng=self.np_random)  # built and reset
        else:
            self.world.rng = self.np_random
            self.world.reset()
        self._place(options or {})
        self._episode_over = False
        return self._observe(), self._info(False, None)

    def step(self, action):
        if self._episode_over:
            raise ResetNeeded(
                f"{type(self).__name__}: the episode has ended (terminated or truncated); "
                "call reset() before step()"
            )
        a = self._check_action(action)
        reward, terminated, reason, crossing_y, success = self._act(a)
        truncated = False
        if reason == "timeout":  # the limit struck while a shot was still on its way
            terminated, truncated = False, True
        elif reason is None and self.world.time_s >= self.skill.time_limit_s - 1e-9:
            truncated, reason = True, "timeout"
            reward += self._timeout_reward()
        info = self._info(success, crossing_y)
        if terminated or truncated:
            info["end_reason"] = reason
            info["is_success"] = bool(success)  # the key Stable-Baselines3 reads
            self._episode_over = True
        return self._observe(), float(reward), terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return draw_world(self.world)

    def batch_decisions(self, world, envs: list) -> OneStepDecisions:
        """This skill's decisions over the scenes of a ``BatchedWorld`` (skills.batch), whose
        scenes' environments are ``envs`` (scene k's ``envs[k]``: where a skill that keeps
        state of its own per episode keeps it)."""
        return OneStepDecisions(self, world)

    # -- helpers for subclasses ---------------------------------------------------------------

    def _check_action(self, action) -> list[float]:
        """The action as floats clipped to [-1, 1]; wrong shapes and non-finite values raise."""
        a = np.asarray(action)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"{type(self).__name__}: action must have shape {self.action_space.shape}, "
                f"got {a.shape}"
            )
        values = a.tolist()
        for v in values:
            if not math.isfinite(v):
                raise ValueError(f"{type(self).__name__}: action must be finite, got {values}")
        return [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]

    def _info(self, success: bool, crossing_y: float | None) -> dict[str, Any]:
        info = {"success": bool(success), "time_s": self.world.time_s}
        if self.shoots:
            info["crossing_y"] = None if crossing_y is None else float(crossing_y)
        return info

    def _timeout_reward(self) -> float:
        return 0.0

    def _uniform(self, low: float, high: float) -> float:
        return float(self.np_random.uniform(low, high))

    def _place(self, options: dict[str, Any]) -> None:
        raise NotImplementedError

    def _observe(self) -> np.ndarray:
        raise NotImplementedError

    def _act(self, a: list[float]) -> tuple[float, bool, str | None, float | None, bool]:
        """One decision: (reward, terminated, end reason or None, crossing y or None, success)."""
        raise NotImplementedError
