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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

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


@dataclass
class PlayEpisode:
    """One episode's place in the play: what ``episode_notes`` reports at its end."""

    stage: str = STAGES[0]
    """the stage that chose the last action"""
    returns: int = 0
    """how often the play went back to go-to-ball after losing the ball"""
    stage_steps: dict[str, int] = field(default_factory=lambda: dict.fromkeys(STAGES, 0))
    """the decisions each stage took"""
    run: int = 0
    """decisions in a row that saw the ball held (> 0) or loose (< 0)"""

    def notes(self) -> dict[str, object]:
        return {
            "stage": self.stage,
            "returns": self.returns,
            **{f"steps_{s.replace('-', '_')}": self.stage_steps[s] for s in STAGES},
        }


class Play:
    """The attack play of three primitive controllers (``STAGES``), one episode at a time; or,
    through ``lanes(n)``, n episodes side by side when every primitive is memoryless.

    ``stage`` is the stage that chose the last action, ``returns`` how often the play has gone
    back to go-to-ball this episode after losing the ball, and ``stage_steps`` the decisions
    each stage took: ``episode_notes`` gives them at each episode's end (the per-episode
    records' extra columns, which ``results/composition.md`` reads).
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

    @property
    def stage(self) -> str:
        return self.episode.stage

    @property
    def returns(self) -> int:
        return self.episode.returns

    @property
    def stage_steps(self) -> dict[str, int]:
        return self.episode.stage_steps

    def reset(self, seed: int | None = None) -> None:
        self.episode = PlayEpisode()
        for controller in self.primitives.values():
            controller.reset(seed)

    def episode_notes(self) -> dict[str, object]:
        return self.episode.notes()

    def lanes(self, n: int) -> PlayLanes | None:
        """The play over ``n`` episodes side by side, or None if a primitive has memory (it
        would need a copy per episode)."""
        if not all(getattr(c, "batchable", False) for c in self.primitives.values()):
            return None
        return PlayLanes(self, n)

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

    def next_stage(self, episode: PlayEpisode, obs: np.ndarray) -> str:
        """The stage that acts on ``obs`` (attack observation, float32), counted in
        ``episode``."""
        held = self.held(obs)
        episode.run = max(episode.run, 0) + 1 if held else min(episode.run, 0) - 1
        settled = abs(episode.run) >= self.params.settle_steps
        stage = episode.stage
        if stage == "go-to-ball":
            stage = "turn" if held and settled else "go-to-ball"
        elif not held and settled:
            episode.returns += 1
            stage = "go-to-ball"
        elif stage == "turn" and self.aimed(obs):
            stage = "shoot"
        episode.stage = stage
        episode.stage_steps[stage] += 1
        return stage

    def view(self, stage: str, obs: np.ndarray) -> np.ndarray:
        """What the stage's primitive sees of attack observation(s)."""
        return obs[..., self._views[PRIMITIVES[stage]]]

    def widened(self, stage: str, obs: np.ndarray, a: np.ndarray) -> np.ndarray:
        """The attack's action for the stage's primitive action ``a`` (float32)."""
        if stage == "go-to-ball":  # (vx, vy, omega): drive, no kick
            vx, vy = self._capturing(obs, float(a[0]), float(a[1]))
            return np.array([vx, vy, a[2], -1.0], np.float32)
        vx, vy = self._braking(obs)  # the shooting skills only turn: come to a stop
        if stage == "turn":  # (omega, dribble, kick): turn, kick withheld
            return np.array([vx, vy, a[0], -1.0], np.float32)
        return np.array([vx, vy, a[0], a[1]], np.float32)  # (omega, kick)

    def act(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, np.float32)
        stage = self.next_stage(self.episode, obs)
        primitive = self.primitives[PRIMITIVES[stage]]
        return self.widened(
            stage, obs, np.asarray(primitive.act(self.view(stage, obs)), np.float32)
        )


class PlayLanes:
    """A play's ``n`` episodes side by side (memoryless primitives only): each lane keeps its
    own ``PlayEpisode``, and each decision calls a stage's primitive once, on the block of
    lanes in that stage. A primitive's answer to a row does not depend on the other rows of
    its block (the batchable protocol), so every lane plays as ``Play`` plays it alone."""

    def __init__(self, play: Play, n: int):
        self.play = play
        self.episodes = [PlayEpisode() for _ in range(n)]

    def reset(self, lane: int, seed: int | None = None) -> None:
        self.episodes[lane] = PlayEpisode()

    def act(self, lanes: Sequence[int], obs: np.ndarray) -> np.ndarray:
        """Actions (one row per lane in ``lanes``) for their attack observations."""
        play, obs = self.play, np.asarray(obs, np.float32)
        stages = [play.next_stage(self.episodes[k], row) for k, row in zip(lanes, obs, strict=True)]
        out = np.empty((len(obs), 4), np.float32)
        for stage in STAGES:
            rows = [i for i, s in enumerate(stages) if s == stage]
            if not rows:
                continue
            primitive = play.primitives[PRIMITIVES[stage]]
            answers = np.asarray(primitive.act(play.view(stage, obs[rows])), np.float32)
            for i, a in zip(rows, answers, strict=True):
                out[i] = play.widened(stage, obs[i], a)
        return out

    def episode_notes(self, lane: int) -> dict[str, object]:
        return self.episodes[lane].notes()
