"""The shared mechanics of the two shooting skills: starting on the ball, the decision to kick,
and simulating the shot to its outcome once the robot has no further say."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from benchmark.sim.messages import CommandCol as C
from benchmark.sim.messages import Measurement
from benchmark.sim.messages import MeasurementCol as M
from benchmark.sim.params import FieldParams
from benchmark.skills.base import (
    SSLSkillEnv,
    angle_between,
    to_robot_frame,
    wrap_angle,
    wrap_angles,
)
from benchmark.skills.batch import Decided, OneStepDecisions, limit_time
from benchmark.skills.observations import float32_columns


def goal_features(m: Measurement, field: FieldParams) -> list[float]:
    """Turn-and-shoot's 10 observations (``TurnAndShootObs``) of a measurement, robot frame:
    the one computation the shooting environments and any composed task share."""
    c, s = math.cos(m.heading), math.sin(m.heading)
    dx, dy = m.ball_x - m.robot_x, m.ball_y - m.robot_y
    gx, gh = field.half_length_m, field.goal_half_width_m
    left = wrap_angle(math.atan2(gh - m.robot_y, gx - m.robot_x) - m.heading)
    right = wrap_angle(math.atan2(-gh - m.robot_y, gx - m.robot_x) - m.heading)
    return [
        *to_robot_frame(c, s, dx, dy),
        *to_robot_frame(c, s, m.ball_vx, m.ball_vy),
        m.robot_omega,
        math.hypot(gx - m.robot_x, m.robot_y),
        math.sin(left),
        math.cos(left),
        math.sin(right),
        math.cos(right),
    ]


class ShootingEnv(SSLSkillEnv):
    """A robot with the ball on its dribbler turns in place and kicks at the +x goal."""

    has_goalie = False
    shoots = True
    plays_on_batched_world = True
    one_step_decisions = False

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
            self.world.place_goalie(self._goalie_y_now())

    def _start_heading(self, x: float, y: float, options: dict[str, Any]) -> float:
        raise NotImplementedError

    def _goal_features(self, m: Measurement) -> list[float]:
        return goal_features(m, self.field)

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
                kick_reward = self.kick_reward(*w.robot_pose()[:2], *w.kick_velocity)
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
        return self._fly(kick_reward)

    def _fly(self, kick_reward: float):
        """Play a kicked ball out to its outcome, the robot commanded still."""
        w, k = self.world, self.skill
        hx, hy = self.field.half_length_m, self.field.half_width_m
        w.command(0.0, 0.0, 0.0)
        while True:
            if w.goal_crossing_y is not None:
                y = w.goal_crossing_y
                if abs(y) > self.field.goal_half_width_m:
                    return self._outcome(kick_reward, "missed", y)
                return self._outcome(kick_reward, self._goal_reason(y), y)
            if w.ball_touched_goalie:
                return self._outcome(kick_reward, "blocked", None)
            bx, by = w.ball_position()
            if abs(bx) > hx or abs(by) > hy:
                return self._outcome(kick_reward, "out_of_field", None)
            if math.hypot(*w.ball_velocity()) < k.ball_stopped_mps:
                return self._outcome(kick_reward, "ball_stopped", None)
            if w.time_s >= k.time_limit_s - 1e-9:
                return self._outcome(kick_reward, "timeout", None)
            self._world_step()

    def _goal_reason(self, crossing_y: float) -> str:
        """How a ball that crossed the goal line between the posts ends the episode."""
        return "success"

    def kick_reward(self, x: float, y: float, vx: float, vy: float) -> float:
        """Paper §III-C: exp((alpha - beta - 0.05) |V_B| / 5) - 1 for a kick from the robot at
        (x, y) m giving the ball (vx, vy) m/s."""
        gx, gh = self.field.half_length_m, self.field.goal_half_width_m
        to_left = math.atan2(gh - y, gx - x)
        to_right = math.atan2(-gh - y, gx - x)
        kick_dir = math.atan2(vy, vx)
        alpha = angle_between(to_left, to_right)
        beta = max(angle_between(kick_dir, to_left), angle_between(kick_dir, to_right))
        k = self.skill
        margin = alpha - beta - k.kick_reward_margin_rad
        return math.exp(margin * math.hypot(vx, vy) / k.kick_reward_speed_scale_mps) - 1.0

    def _outcome(self, kick_reward: float | None, reason: str, crossing_y: float | None):
        """Translate how the decision ended (``kick_reward``: the kick's, None before a kick)
        into (reward, terminated, reason, crossing, success)."""
        raise NotImplementedError

    # -- the same decisions for many scenes of a BatchedWorld (benchmark.skills.batch) -------
    # Bit for bit what _goal_features computes one scene at a time: NumPy's cos, sin and
    # remainder round as math's and Python's do; its hypot and atan2 do not, so those go
    # through math.

    def batch_decisions(self, world, envs: list) -> ShotDecisions:
        return ShotDecisions(self, world)

    def batch_goal_features(self, m: np.ndarray) -> list:
        """``_goal_features``' ten columns for measurement rows (``Measurement``'s fields)."""
        x, y, heading = m[:, M.ROBOT_X], m[:, M.ROBOT_Y], m[:, M.HEADING]
        c, s = np.cos(heading), np.sin(heading)
        dx, dy = m[:, M.BALL_X] - x, m[:, M.BALL_Y] - y
        vx, vy = m[:, M.BALL_VX], m[:, M.BALL_VY]
        gx, gh = self.field.half_length_m, self.field.goal_half_width_m
        # math's atan2 and hypot element by element (map: no Python frame per element), on
        # differences NumPy rounds as Python does
        ahead = (gx - x).tolist()
        left = wrap_angles(np.array(list(map(math.atan2, (gh - y).tolist(), ahead))) - heading)
        right = wrap_angles(np.array(list(map(math.atan2, (-gh - y).tolist(), ahead))) - heading)
        return [
            *to_robot_frame(c, s, dx, dy),
            *to_robot_frame(c, s, vx, vy),
            m[:, M.ROBOT_OMEGA],
            list(map(math.hypot, ahead, y.tolist())),
            np.sin(left),
            np.cos(left),
            np.sin(right),
            np.cos(right),
        ]

    def batch_observe(self, m: np.ndarray) -> np.ndarray:
        return float32_columns(self.batch_goal_features(m))


DECIDING, WAITING, FLYING = 0, 1, 2
"""A shooting scene's phase: taking decisions; a kick sent, waiting for it through the latency;
the kicked ball on its way (``ShootingEnv._play_out_shot``'s two loops)."""


class ShotDecisions(OneStepDecisions):
    """``ShootingEnv._decide`` over many scenes. A turn is one world step. A kick decision
    makes its scene busy: it waits (robot commanded still) until the kick happens, the ball is
    lost, or the kick was lost on the radio (the decision goes back to the agent); then the
    ball flies until the shot's outcome. Each check comes at the world step, and in the order,
    at which ``_play_out_shot`` makes it."""

    def __init__(self, env: ShootingEnv, world):
        super().__init__(env, world)
        self.phase = np.full(world.n, DECIDING, dtype=np.int8)
        self.wait = np.zeros(world.n, dtype=np.int64)
        self.kick_reward = np.zeros(world.n)
        self._latency = env.sim_params.fidelity.latency_steps

    @property
    def deciding(self) -> np.ndarray:
        return self.phase == DECIDING

    def start(self, scene: int) -> None:
        self.phase[scene] = DECIDING

    def goal_reason(self, scene: int, crossing_y: float) -> str:
        """How scene ``scene``'s ball that crossed between the posts ends its episode."""
        return self.env._goal_reason(crossing_y)

    def decide(self, scenes: np.ndarray, actions: np.ndarray) -> None:
        commands = self.env.batch_commands(actions)
        self.world.command(commands, scenes)
        kicks = scenes[commands[:, C.KICK_SPEED_MPS] > 0.0]
        self.phase[kicks] = WAITING
        self.wait[kicks] = self._latency + 1

    def after_step(self, scenes: np.ndarray) -> Decided:
        env, w, k = self.env, self.world, self.env.skill
        n = len(scenes)
        phase = self.phase[scenes]
        on = w.on_dribbler[scenes]
        late = w.time_s[scenes] >= k.time_limit_s - 1e-9
        turning = phase == DECIDING
        waiting = phase == WAITING
        kicked = waiting & w.kicked[scenes]
        lost = ~on & (turning | (waiting & ~kicked))
        back = waiting & ~kicked & on & ((self.wait[scenes] <= 0) | late)
        still = waiting & ~kicked & on & ~back
        for i in scenes[kicked]:
            (vx, vy), (x, y) = w.kick_velocity[i].tolist(), w.state[i, :2].tolist()
            self.kick_reward[i] = env.kick_reward(x, y, vx, vy)

        flying = (phase == FLYING) | kicked
        landed, why, crossing_y = shot_landings(env, w, scenes, flying, late, self.goal_reason)

        reward = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        success = np.zeros(n, dtype=bool)
        reason = np.full(n, "", dtype=object)
        for j in (lost | landed).nonzero()[0]:
            kick_reward = None if lost[j] else float(self.kick_reward[scenes[j]])
            y = None if lost[j] or np.isnan(crossing_y[j]) else float(crossing_y[j])
            outcome = env._outcome(kick_reward, "ball_lost" if lost[j] else why[j], y)
            reward[j], terminated[j], reason[j], _, success[j] = outcome

        hold = scenes[still | (flying & ~landed)]
        if len(hold):  # _play_out_shot's command(0, 0, 0) before each of its world steps
            w.command(np.zeros((len(hold), 5)), hold)
        self.wait[scenes[still]] -= 1
        self.phase[scenes[flying & ~landed]] = FLYING
        decided = (turning & on) | lost | back | landed
        self.phase[scenes[decided]] = DECIDING
        d = decided.nonzero()[0]
        return limit_time(
            env, w, scenes[d], reward[d], terminated[d], success[d], reason[d], crossing_y[d]
        )


def shot_landings(
    env: ShootingEnv,
    w,
    scenes: np.ndarray,
    flying: np.ndarray,
    late: np.ndarray,
    goal_reason: Callable[[int, float], str] | None = None,
):
    """How the kicked balls of ``scenes`` (``flying``, a mask over them) stand after a world
    step, checked in ``ShootingEnv._fly``'s order: (landed mask, end reason per scene, "" where
    none, crossing y m per scene, NaN where the ball crossed no goal line). ``goal_reason(scene,
    crossing_y)`` judges a ball that crossed between the posts (default: ``env._goal_reason``,
    the same for every scene)."""
    k, field = env.skill, env.field
    crossing = w.goal_crossing_y[scenes]
    crossed = flying & ~np.isnan(crossing)
    blocked = flying & ~crossed & w.ball_touched_goalie[scenes]
    bx, by = w.state[scenes, 6], w.state[scenes, 7]
    hx, hy = field.half_length_m, field.half_width_m
    out = flying & ~crossed & ~blocked & ((np.abs(bx) > hx) | (np.abs(by) > hy))
    rolling = flying & ~(crossed | blocked | out)
    stopped = np.zeros(len(scenes), dtype=bool)
    for j in rolling.nonzero()[0]:
        vx, vy = w.state[scenes[j], 8:10].tolist()
        stopped[j] = math.hypot(vx, vy) < k.ball_stopped_mps
    timeout = rolling & ~stopped & late
    why = np.full(len(scenes), "", dtype=object)
    for j in crossed.nonzero()[0]:
        y = float(crossing[j])
        if abs(y) > field.goal_half_width_m:
            why[j] = "missed"
        else:
            why[j] = env._goal_reason(y) if goal_reason is None else goal_reason(scenes[j], y)
    why[blocked] = "blocked"
    why[out] = "out_of_field"
    why[stopped] = "ball_stopped"
    why[timeout] = "timeout"
    return crossed | blocked | out | stopped | timeout, why, np.where(crossed, crossing, np.nan)
