"""Hand-coded go-to-ball: face the ball while driving at it on an acceleration-limited profile."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.handcoded.common import ROBOT, HandcodedController, as_batch, finish, turn_command
from benchmark.skills.observations import GoToBallObs as Obs


@dataclass(frozen=True)
class GoToBallParams:
    turn_gain: float = 8.0
    """rad/s of turn per rad of bearing error"""
    max_turn_radps: float = 10.0
    """the robot's limit"""
    approach_decel_mps2: float = 2.0
    """plan the approach so that braking at this rate ends at the touch speed"""
    touch_speed_mps: float = 0.4
    """speed at which the dribbler meets the ball: firm, but no push-away"""
    face_before_touch_rad: float = 0.3
    """closer than ``stand_off_m`` the robot waits until it faces the ball this well"""
    stand_off_m: float = 0.12
    """gap between dribbler and ball where the robot waits to face the ball"""


class GoToBallHandcoded(HandcodedController):
    skill = "go-to-ball"

    def __init__(self, params: GoToBallParams = GoToBallParams()):
        self.params = params

    def act(self, obs: np.ndarray) -> np.ndarray:
        o, single = as_batch(obs)
        p = self.params
        bx, by, omega = o[:, Obs.BALL_X], o[:, Obs.BALL_Y], o[:, Obs.OMEGA]
        dist = np.maximum(o[:, Obs.BALL_DISTANCE], 1e-6)
        bearing = np.arctan2(by, bx)
        gap = np.maximum(dist - ROBOT.reach_m, 0.0)
        speed = np.minimum(
            ROBOT.max_speed_mps, np.sqrt(2 * p.approach_decel_mps2 * gap + p.touch_speed_mps**2)
        )
        # Not facing the ball yet: stop at the stand-off distance, so the side never touches it.
        unaligned = np.abs(bearing) > p.face_before_touch_rad
        wait = np.maximum(gap - p.stand_off_m, 0.0)
        speed = np.where(
            unaligned, np.minimum(speed, np.sqrt(2 * p.approach_decel_mps2 * wait)), speed
        )
        predicted = bearing - omega * ROBOT.latency_s
        omega_cmd = turn_command(predicted, p.turn_gain, p.max_turn_radps)
        actions = np.column_stack(
            [
                speed * bx / dist / ROBOT.max_speed_mps,
                speed * by / dist / ROBOT.max_speed_mps,
                omega_cmd / ROBOT.max_omega_radps,
            ]
        )
        return finish(actions, single)
