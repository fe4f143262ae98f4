"""``Play``: primitive skills composed by switching rules, in the spirit of STP (Browning, Bruce,
Bowling, Veloso 2005: skills, tactics, plays), as one controller of ``SSL/Attack-v0``.

A play is a declared sequence of stages, each a primitive skill's controller with the
condition that hands over to the next. Each primitive sees exactly its own observation, picked
out of the attack's (``ATTACK_VIEWS``: the same computation as in its own environment), and its
action is widened to the attack's (vx, vy, omega, kick). The attack's play:

1. ``go-to-ball`` drives to the ball (no kick) until the ball is on the dribbler;
2. ``turn`` is turn-and-shoot's controller turning toward the goal with the ball held (its
   dribbler component is dropped: the attack's dribbler is always on; its kick is withheld)
   until the robot is aimed at the goal's centre and turning slowly;
3. ``shoot`` is shoot-goalie's controller, which picks the open angle and kicks.

Whenever the ball is seen off the dribbler in stage 2 or 3, the play goes back to stage 1.
Every condition reads the attack's observation only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from baselines.base import Controller
from baselines.handcoded.common import ROBOT  # the robot's speed limit: attack's velocity scale
from benchmark.core.config import bounded, check_ranges
from benchmark.skills.observations import ATTACK_VIEWS, AttackObs

STAGES = ("go-to-ball", "turn", "shoot")
"""The attack play's stages, in order."""
PRIMITIVES = {"go-to-ball": "go-to-ball", "turn": "turn-and-shoot", "shoot": "shoot-goalie"}
"""The primitive skill whose controller plays each stage."""


@dataclass(frozen=True)
class PlayParams:
    """The switching rules' thresholds (ours: from the robot's geometry and the profile's
    vision noise, set before any episode was played; none is tuned on evaluation seeds)."""

    held_distance_m: float = bounded(0.105, gt=0.0)
    """the ball is seen held when its centre is at most this far from the robot's: 0.0945 m on
    the dribbler, 0.005 m of contact tolerance and about three sigmas of vision noise"""
    held_side_m: float = bounded(0.045, gt=0.0)
    """... and at most this far to the side: the dribbler's half-width (0.04 m) and noise"""
    settle_steps: int = bounded(3, ge=1)
    """a hand-over on the ball (taken, or lost) needs this many decisions in a row that see it
    so (50 ms: the dribbler draws a ball it has just met onto its face, and one noisy frame
    should not send the play back)"""
    capture_distance_m: float = bounded(0.3, ge=0.0)
    """within this of the ball (centre to centre) the play caps go-to-ball's speed ..."""
    capture_speed_mps: float = bounded(0.2, gt=0.0)
    """... at this, so that the dribbler catches the ball instead of bouncing it away: the
    go-to-ball skill ends at a touch, a play needs the ball held (ours: the dribbler's 0.2 m/s
    pull-in speed, design §2)"""
    aimed_rad: float = bounded(0.15, gt=0.0)
    """the turn hands over to the shot once the goal's centre is within this of the heading:
    shoot-goalie's episodes start facing the goalie (its controllers know that start), and
    0.15 rad leaves the shot's own controller a small turn to the open side"""
    aimed_omega_radps: float = bounded(1.0, ge=0.0)
    """... and the robot turns slower than this (shoot-goalie starts at rest)"""
    aimed_speed_mps: float = bounded(0.1, ge=0.0)
    """... and drives slower than this (the shooting skills only turn)"""
    hold_brake_mps2: float = bounded(2.0, gt=0.0)
    """with the ball held the play slows the robot at most this hard: the dribbler holds the
    ball back at up to 5 m/s^2 at full strength, the robot's brakes reach 6 (design §2), so
    a stop commanded at once would roll the ball off the dribbler"""
    decision_period_s: float = bounded(1.0 / 60.0, gt=0.0)
    """the time between two decisions (design §2: 60 Hz)"""


class Play:
    """The attack play of three primitive controllers (``STAGES``), one episode at a time.

    ``stage`` is the stage that chose the last action, ``returns`` how often the play has gone
    back to go-to-ball this episode after losing the ball, and ``stage_steps`` the decisions
    each stage took: the composition report reads them after each episode.
    """

    batchable = False  # a state machine: it has memory
    skill = "attack"

    def __init__(self, primitives: Mapping[str, Controller], params: PlayParams | None = None):
        missing = sorted(set(PRIMITIVES.values()) - set(primitives))
        if missing:
            raise ValueError(f"a play needs a controller for {', '.join(missing)}")
        params = params or PlayParams()
        check_ranges(params)
        self.primitives = dict(primitives)
        self.params = params
        self._views = {s: np.asarray(ATTACK_VIEWS[s]) for s in PRIMITIVES.values()}
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.stage = STAGES[0]
        self.returns = 0
        self.stage_steps = dict.fromkeys(STAGES, 0)
        self._run = 0  # decisions in a row that saw the ball held (> 0) or loose (< 0)
        for controller in self.primitives.values():
            controller.reset(seed)

    def held(self, obs: np.ndarray) -> bool:
        """Whether the attack observation shows the ball on the dribbler."""
        p = self.params
        ahead, side = float(obs[AttackObs.BALL_X]), float(obs[AttackObs.BALL_Y])
        return (
            ahead > 0.0
            and math.hypot(ahead, side) <= p.held_distance_m
            and (abs(side) <= p.held_side_m)
        )

    def aimed(self, obs: np.ndarray) -> bool:
        """Whether the robot faces the goal's centre and turns slowly (attack observation)."""
        sin_aim = float(obs[AttackObs.LEFT_POST_SIN] + obs[AttackObs.RIGHT_POST_SIN])
        cos_aim = float(obs[AttackObs.LEFT_POST_COS] + obs[AttackObs.RIGHT_POST_COS])
        aim = math.atan2(sin_aim, cos_aim)  # the bisector of the posts: the goal's centre
        speed = math.hypot(float(obs[AttackObs.VEL_X]), float(obs[AttackObs.VEL_Y]))
        return (
            abs(aim) <= self.params.aimed_rad
            and abs(float(obs[AttackObs.OMEGA])) <= self.params.aimed_omega_radps
            and speed <= self.params.aimed_speed_mps
        )

    def _capturing(self, obs: np.ndarray, vx: float, vy: float) -> tuple[float, float]:
        """Go-to-ball's velocity command, capped near the ball."""
        p = self.params
        if float(obs[AttackObs.BALL_DISTANCE]) > p.capture_distance_m:
            return vx, vy
        cap = p.capture_speed_mps / ROBOT.max_speed_mps
        speed = math.hypot(vx, vy)
        scale = min(1.0, cap / speed) if speed > 0.0 else 1.0
        return vx * scale, vy * scale

    def _braking(self, obs: np.ndarray) -> tuple[float, float]:
        """The velocity command (robot frame, in [-1, 1]) that slows the robot gently."""
        vx, vy = float(obs[AttackObs.VEL_X]), float(obs[AttackObs.VEL_Y])
        speed = math.hypot(vx, vy)
        if speed == 0.0:
            return 0.0, 0.0
        p = self.params
        keep = max(0.0, 1.0 - p.hold_brake_mps2 * p.decision_period_s / speed)
        return keep * vx / ROBOT.max_speed_mps, keep * vy / ROBOT.max_speed_mps

    def _next_stage(self, obs: np.ndarray) -> str:
        held = self.held(obs)
        self._run = max(self._run, 0) + 1 if held else min(self._run, 0) - 1
        settled = abs(self._run) >= self.params.settle_steps
        if self.stage == "go-to-ball":
            return "turn" if held and settled else "go-to-ball"
        if not held and settled:
            self.returns += 1
            return "go-to-ball"
        if self.stage == "turn" and self.aimed(obs):
            return "shoot"
        return self.stage

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, np.float32)
        self.stage = self._next_stage(obs)
        self.stage_steps[self.stage] += 1
        skill = PRIMITIVES[self.stage]
        a = np.asarray(self.primitives[skill].act(obs[self._views[skill]]), np.float32)
        if self.stage == "go-to-ball":  # (vx, vy, omega): drive, no kick
            vx, vy = self._capturing(obs, float(a[0]), float(a[1]))
            return np.array([vx, vy, a[2], -1.0], np.float32)
        vx, vy = self._braking(obs)  # the shooting skills only turn: come to a stop
        if self.stage == "turn":  # (omega, dribble, kick): turn, kick withheld
            return np.array([vx, vy, a[0], -1.0], np.float32)
        return np.array([vx, vy, a[0], a[1]], np.float32)  # (omega, kick)
