"""The shared mechanics of the two shooting skills: starting on the ball, the decision to kick,
and simulating the shot to its outcome once the robot has no further say."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from benchmark.skills.base import SSLSkillEnv, angle_between, wrap_angle


class ShootingEnv(SSLSkillEnv):
    """A robot with the ball on its dribbler turns in place and kicks at the +x goal."""

    has_goalie = False
    shoots = True

    def __init__(self, profile: str = "default", render_mode: str | None = None, **kwargs):
        super().__init__(profile, render_mode, **kwargs)
        self._max_omega = self.sim_params.robot.max_omega_radps
        self._max_kick = self.sim_params.kicker.max_speed_mps

    def _place(self, options: dict[str, Any]) -> None:
        k = self.skill
        x = self._uniform(*k.shooter_x_m)
        y = self._uniform(*k.shooter_y_m)
        heading = self._start_heading(x, y, options)
        self.world.place_robot(x, y, heading)
        self.world.place_ball_on_dribbler()
        if self.has_goalie:
            self.world.place_goalie(0.0)

    def _start_heading(self, x: float, y: float, options: dict[str, Any]) -> float:
        raise NotImplementedError

    def _goal_features(self, m) -> list[float]:
        """Turn-and-shoot's 10 features from a measurement (robot frame)."""
        c, s = math.cos(m.heading), math.sin(m.heading)
        dx, dy = m.ball_x - m.robot_x, m.ball_y - m.robot_y
        gx, gh = self.field.half_length_m, self.field.goal_half_width_m
        left = wrap_angle(math.atan2(gh - m.robot_y, gx - m.robot_x) - m.heading)
        right = wrap_angle(math.atan2(-gh - m.robot_y, gx - m.robot_x) - m.heading)
        return [
            c * dx + s * dy,
            -s * dx + c * dy,
            c * m.ball_vx + s * m.ball_vy,
            -s * m.ball_vx + c * m.ball_vy,
            m.robot_omega,
            math.hypot(gx - m.robot_x, m.robot_y),
            math.sin(left),
            math.cos(left),
            math.sin(right),
            math.cos(right),
        ]

    def _observe(self) -> np.ndarray:
        return np.array(self._goal_features(self.world.observe()), dtype=np.float32)

    def _decide(self, omega_radps: float, dribble: float, kick_speed_mps: float):
        """Send one decision; a kick ends the robot's say and plays the shot out."""
        w = self.world
        w.command(0.0, 0.0, omega_radps, dribble, kick_speed_mps)
        self._world_step()
        if kick_speed_mps > 0.0:
            return self._play_out_shot()
        if not w.ball_on_dribbler():
            return self._outcome(None, "ball_lost", None)
        return 0.0, False, None, None, False

    def _play_out_shot(self):
        w, k = self.world, self.skill
        wait_steps = self.sim_params.fidelity.latency_steps + 1
        while True:
            if w.kicked:
                self._kick_reward_value = self._kick_reward()
                break
            if not w.ball_on_dribbler():
                return self._outcome(None, "ball_lost", None)
            if wait_steps <= 0 or w.time_s >= k.time_limit_s - 1e-9:
                # The kick command was lost on the radio (or time ran out): the ball is still
                # on the dribbler, so the decision goes back to the agent (or the time limit).
                return 0.0, False, None, None, False
            w.command(0.0, 0.0, 0.0)
            self._world_step()
            wait_steps -= 1
        hx, hy = self.field.half_length_m, self.field.half_width_m
        w.command(0.0, 0.0, 0.0)
        while True:
            if w.goal_crossing_y is not None:
                y = w.goal_crossing_y
                if abs(y) > self.field.goal_half_width_m:
                    return self._outcome(True, "missed", y)
                return self._outcome(True, self._goal_reason(y), y)
            if w.ball_touched_goalie:
                return self._outcome(True, "blocked", None)
            bx, by = w.ball_position()
            if abs(bx) > hx or abs(by) > hy:
                return self._outcome(True, "out_of_field", None)
            if math.hypot(*w.ball_velocity()) < k.ball_stopped_mps:
                return self._outcome(True, "ball_stopped", None)
            if w.time_s >= k.time_limit_s - 1e-9:
                return self._outcome(True, "timeout", None)
            self._world_step()

    def _goal_reason(self, crossing_y: float) -> str:
        """How a ball that crossed the goal line between the posts ends the episode."""
        return "success"

    def _kick_reward(self) -> float:
        """Paper §III-C: exp((alpha - beta - 0.05) |V_B| / 5) - 1 at the kick."""
        x, y, _ = self.world.robot_pose()
        vx, vy = self.world.kick_velocity
        gx, gh = self.field.half_length_m, self.field.goal_half_width_m
        to_left = math.atan2(gh - y, gx - x)
        to_right = math.atan2(-gh - y, gx - x)
        kick_dir = math.atan2(vy, vx)
        alpha = angle_between(to_left, to_right)
        beta = max(angle_between(kick_dir, to_left), angle_between(kick_dir, to_right))
        k = self.skill
        margin = alpha - beta - k.kick_reward_margin_rad
        return math.exp(margin * math.hypot(vx, vy) / k.kick_reward_speed_scale_mps) - 1.0

    def _outcome(self, kicked: bool | None, reason: str, crossing_y: float | None):
        """Translate how the decision ended into (reward, terminated, reason, crossing, success)."""
        raise NotImplementedError
