"""A hand-written controller per skill, to copy and change: each reads its observation by the
environment's own named fields (``benchmark.skills.observations``) and scales its action as
the environment's docstring says (``help(benchmark.skills.GoToBallEnv)``: Action Space). They
are deliberately simple proportional controllers, not the tuned hand-coded skills
(``baselines/handcoded``)::

    python -m benchmark evaluate --skill go-to-ball --controller examples.templates:make \\
        --episodes 50
    python -m benchmark compare --controller examples.templates:make --skill turn-and-shoot

``make(skill)`` is the factory the benchmark calls with the skill name; each class has the two
methods the harness calls (``baselines.base.Controller``) and ``name``, which names its files.
"""

from __future__ import annotations

import math

import numpy as np

from benchmark.skills.observations import GoToBallObs, ShootGoalieObs, TurnAndShootObs

MAX_SPEED_MPS = 2.5  # go-to-ball's action scale for vx and vy (a = 1 is 2.5 m/s)
MAX_OMEGA_RADPS = 10.0  # every skill's action scale for omega (a = 1 is 10 rad/s)


def _angle(sin: float, cos: float) -> float:
    return math.atan2(sin, cos)


class GoToBallTemplate:
    """Drive at the ball and turn the dribbler to it, slowing as it comes close (a fast
    arrival knocks the ball away). Action: (vx, vy, omega) in the robot frame, each / scale."""

    name = "template"
    approach_mps: float = 1.5
    slow_within_m: float = 0.5
    turn_gain: float = 4.0  # rad/s per rad of bearing

    def reset(self, seed: int | None = None) -> None:
        pass  # memoryless

    def act(self, obs: np.ndarray) -> np.ndarray:
        x, y = obs[GoToBallObs.BALL_X], obs[GoToBallObs.BALL_Y]
        distance = obs[GoToBallObs.BALL_DISTANCE]
        bearing = math.atan2(y, x)
        speed = self.approach_mps * min(1.0, distance / self.slow_within_m)
        vx, vy = speed * math.cos(bearing), speed * math.sin(bearing)
        omega = self.turn_gain * bearing
        action = np.array([vx / MAX_SPEED_MPS, vy / MAX_SPEED_MPS, omega / MAX_OMEGA_RADPS])
        return np.clip(action, -1.0, 1.0)  # the environment would clip it, and warn


class TurnAndShootTemplate:
    """Hold the ball on the dribbler, turn toward the middle of the goal, and kick at full
    speed once both posts lie on either side of the heading. Action: (omega, dribble, kick):
    omega / 10 rad/s, a dribbler strength of (a + 1) / 2, a kick when a > 0 at a × 6.5 m/s."""

    name = "template"
    turn_gain: float = 3.0
    aimed_rad: float = 0.05

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        left = _angle(obs[TurnAndShootObs.LEFT_POST_SIN], obs[TurnAndShootObs.LEFT_POST_COS])
        right = _angle(obs[TurnAndShootObs.RIGHT_POST_SIN], obs[TurnAndShootObs.RIGHT_POST_COS])
        aim = (left + right) / 2
        omega = float(np.clip(self.turn_gain * aim, -MAX_OMEGA_RADPS, MAX_OMEGA_RADPS))
        kick = 1.0 if left > 0 > right and abs(aim) < self.aimed_rad else -1.0
        return np.array([omega / MAX_OMEGA_RADPS, 1.0, kick])


class ShootGoalieTemplate:
    """Aim at the middle of the wider gap between a post and the goalie, and kick once the
    heading is inside it. Action: (omega, kick): omega / 10 rad/s, a kick when a > 0."""

    name = "template"
    turn_gain: float = 3.0
    aimed_rad: float = 0.03

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        o = ShootGoalieObs
        left = _angle(obs[o.LEFT_POST_SIN], obs[o.LEFT_POST_COS])
        right = _angle(obs[o.RIGHT_POST_SIN], obs[o.RIGHT_POST_COS])
        goalie_left = _angle(obs[o.GOALIE_LEFT_EDGE_SIN], obs[o.GOALIE_LEFT_EDGE_COS])
        goalie_right = _angle(obs[o.GOALIE_RIGHT_EDGE_SIN], obs[o.GOALIE_RIGHT_EDGE_COS])
        # the gaps between each post and the goalie's near edge (angles grow to the left)
        gaps = [(left, goalie_left), (goalie_right, right)]
        high, low = max(gaps, key=lambda g: g[0] - g[1])
        aim = (high + low) / 2
        omega = float(np.clip(self.turn_gain * aim, -MAX_OMEGA_RADPS, MAX_OMEGA_RADPS))
        kick = 1.0 if abs(aim) < self.aimed_rad and high - low > 2 * self.aimed_rad else -1.0
        return np.array([omega / MAX_OMEGA_RADPS, kick])


TEMPLATES = {
    "go-to-ball": GoToBallTemplate,
    "turn-and-shoot": TurnAndShootTemplate,
    "shoot-goalie": ShootGoalieTemplate,
}


def make(skill: str):
    """The template controller of ``skill`` (the benchmark calls it with the skill's name)."""
    if skill not in TEMPLATES:
        raise ValueError(f"no template for {skill}; there are {', '.join(TEMPLATES)}")
    return TEMPLATES[skill]()
