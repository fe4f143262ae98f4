"""``SSL/TurnAndShoot-v0``: turn with the ball on the dribbler and score on an empty goal."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from benchmark.core import paper
from benchmark.sim.messages import CommandCol as C
from benchmark.skills.observations import (
    TURN_AND_SHOOT_BOUNDS,
    TURN_AND_SHOOT_FIELDS,
    TURN_AND_SHOOT_SCALES,
    TurnAndShootObs,
    with_observation_table,
)
from benchmark.skills.shooting import ShootingEnv
from benchmark.skills.spec import SkillSpec


@with_observation_table(TURN_AND_SHOOT_FIELDS)
class TurnAndShootEnv(ShootingEnv):
    """Turn and shoot (paper §III-C-2).

    ## Description
    The robot holds the ball on its dribbler and may only rotate. It must control the dribbler
    strength and the turn rate (a fast turn with a weak dribbler loses the ball), then kick the
    ball between the posts of the goal at x = +6 m.

    ## Action Space
    ``Box(-1, 1, (3,))``: (omega, dribble, kick). omega is scaled by 10 rad/s; the dribbler
    strength is (a + 1) / 2; a kick fires when a > 0, at a x 6.5 m/s.

    ## Observation Space
    ``Box(low, high, (10,))``, robot frame, from the profile's noisy vision; indices are named
    in ``benchmark.skills.observations.TurnAndShootObs``.

    {observation table}

    ## Rewards
    On the kick: ``exp((alpha - beta - 0.05) |V_B| / 5) - 1`` (alpha: angle between the posts,
    beta: larger angle between the kick direction and a post, |V_B|: ball speed after the kick).
    -0.5 when the ball leaves the dribbler before a kick. 0 otherwise.

    ## Starting State
    Robot at rest at x in [0, 4.5] m, y in [-3, 3] m, heading uniform; ball resting on the
    dribbler. ``options={"demo": True}`` faces the robot at the goal centre.

    ## Episode End
    A kick decision is terminal: the environment plays the shot out (through the command
    latency) until the ball crosses the goal line, leaves the field, stops or time runs out;
    ``time_s`` includes that flight. Success: the ball crosses the goal line between the posts.
    Losing the ball before a kick terminates with failure. Truncated at 10 s, also when a
    kicked ball is still rolling then (``end_reason`` ``timeout``, the kick reward kept).
    ``end_reason`` is one of ``success``, ``missed``, ``out_of_field``, ``ball_stopped``,
    ``ball_lost``, ``timeout``. ``info`` holds ``success``, ``time_s`` and ``crossing_y`` (m,
    where the ball crossed the goal line's extension, interpolated between control steps; None
    while it has not) at every step, and ``end_reason`` and ``is_success`` (``success``, the
    key Stable-Baselines3 reads) at the last. Stepping after the end raises
    ``gymnasium.error.ResetNeeded``.

    ## Arguments
    ``gymnasium.make("SSL/TurnAndShoot-v0", profile="default", render_mode=None)``: as
    ``SSL/GoToBall-v0``.

    ## Version History
    * v0: the paper's turn-and-shoot (§III-C-2); the initial version.
    """

    kick_index = 2
    harness_world = "batched"

    def __init__(self, profile: str = "default", render_mode: str | None = None, **kwargs):
        super().__init__(profile, render_mode, **kwargs)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = spaces.Box(*TURN_AND_SHOOT_BOUNDS, dtype=np.float32)

    def _start_heading(self, x: float, y: float, options: dict[str, Any]) -> float:
        if options.get("demo"):
            return math.atan2(-y, self.field.half_length_m - x)
        return self._uniform(-math.pi, math.pi)

    def _act(self, a: list[float]):
        kick = a[2] * self._max_kick if a[2] > 0.0 else 0.0
        return self._decide(a[0] * self._max_omega, 0.5 * (a[1] + 1.0), kick)

    def batch_commands(self, a: np.ndarray) -> np.ndarray:
        """``_act``'s world commands (vx, vy, omega, dribble, kick) for clipped actions."""
        out = np.zeros((len(a), 5))
        out[:, C.OMEGA_RADPS] = a[:, 0] * self._max_omega
        out[:, C.DRIBBLE] = 0.5 * (a[:, 1] + 1.0)
        out[:, C.KICK_SPEED_MPS] = np.where(a[:, 2] > 0.0, a[:, 2] * self._max_kick, 0.0)
        return out

    def _outcome(self, kick_reward, reason, crossing_y):
        if kick_reward is None:
            reward = self.skill.ball_lost_reward if reason == "ball_lost" else 0.0
        else:
            reward = kick_reward
        return reward, True, reason, crossing_y, reason == "success"


SPEC = SkillSpec(
    name="turn-and-shoot",
    env_id="SSL/TurnAndShoot-v0",
    env=TurnAndShootEnv,
    observation=TurnAndShootObs,
    actions=("omega", "dribble", "kick"),
    obs_scales=TURN_AND_SHOOT_SCALES,
    demo_action=(0.0, -1.0, 1.0),  # paper §III-C: the demonstration action
    paper_rows=paper.PAPER_SKILLS["turn-and-shoot"].rows,
    real_robot=paper.PAPER_SKILLS["turn-and-shoot"].real_robot,
)
