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
from benchmark.skills.observations import ATTACK_VIEWS, HANDOFF_FIELDS, AttackObs, handoff_state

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
    """The attack play of three primitive controllers (``STAGES``), one episode at a time; or,
    through ``lanes(n)``, n episodes side by side when every primitive is memoryless.

    ``stage`` is the stage that chose the last action, ``returns`` how often the play has gone
    back to go-to-ball this episode after losing the ball, and ``stage_steps`` the decisions
    each stage took: ``episode_notes`` gives them at each episode's end (the per-episode
    records' extra columns, which ``results/composition.md`` reads). The rules run over rows
    of observations (``PlayLanes``); one episode is one lane of them.
    """

    batchable = False  # a state machine: it has memory
    skill = "attack"

    def __init__(
        self,
        primitives: Mapping[str, Controller],
        params: PlayParams | None = None,
        handoffs: bool = False,
    ):
        missing = sorted(set(PRIMITIVES.values()) - set(primitives))
        if missing:
            raise ValueError(f"a play needs a controller for {', '.join(missing)}")
        params = params or PlayParams()
        check_ranges(params, "params")
        self.primitives = dict(primitives)
        self.params = params
        self.handoffs = handoffs
        """also give, in each episode's notes, the state each stage was first handed
        (``handoff_notes``: the hand-off table's, never the protocol's episode files)"""
        self._views = {s: np.asarray(ATTACK_VIEWS[s]) for s in PRIMITIVES.values()}
        self.reset()

    @property
    def stage(self) -> str:
        return STAGES[self._episode.stage[0]]

    @property
    def returns(self) -> int:
        return int(self._episode.returns[0])

    @property
    def stage_steps(self) -> dict[str, int]:
        return self._episode.stage_steps_of(0)

    def reset(self, seed: int | None = None) -> None:
        self._episode = PlayLanes(self, 1)
        for controller in self.primitives.values():
            controller.reset(seed)

    def episode_notes(self) -> dict[str, object]:
        return self._episode.episode_notes(0)

    def lanes(self, n: int) -> PlayLanes | None:
        """The play over ``n`` episodes side by side, or None if a primitive has memory (it
        would need a copy per episode)."""
        if not all(getattr(c, "batchable", False) for c in self.primitives.values()):
            return None
        return PlayLanes(self, n)

    def held(self, obs: np.ndarray) -> np.ndarray:
        """Whether each attack observation (rows) shows the ball on the dribbler."""
        p = self.params
        ahead = obs[:, AttackObs.BALL_X].astype(np.float64)
        side = obs[:, AttackObs.BALL_Y].astype(np.float64)
        distance = np.array(list(map(math.hypot, ahead.tolist(), side.tolist())))
        return (ahead > 0.0) & (distance <= p.held_distance_m) & (np.abs(side) <= p.held_side_m)

    def aimed(self, obs: np.ndarray) -> np.ndarray:
        """Whether each attack observation (rows) shows the robot facing the goal's centre and
        turning and driving slowly."""
        p = self.params
        sin_aim = (obs[:, AttackObs.LEFT_POST_SIN] + obs[:, AttackObs.RIGHT_POST_SIN]).tolist()
        cos_aim = (obs[:, AttackObs.LEFT_POST_COS] + obs[:, AttackObs.RIGHT_POST_COS]).tolist()
        aim = np.array(list(map(math.atan2, sin_aim, cos_aim)))  # the bisector of the posts
        vx, vy = obs[:, AttackObs.VEL_X].tolist(), obs[:, AttackObs.VEL_Y].tolist()
        speed = np.array(list(map(math.hypot, vx, vy)))
        omega = np.abs(obs[:, AttackObs.OMEGA].astype(np.float64))
        return (
            (np.abs(aim) <= p.aimed_rad)
            & (omega <= p.aimed_omega_radps)
            & (speed <= p.aimed_speed_mps)
        )

    def _capturing(self, obs: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Go-to-ball's velocity commands (rows, float64), capped near the ball."""
        p = self.params
        v = a[:, :2].astype(np.float64)
        distance = obs[:, AttackObs.BALL_DISTANCE].astype(np.float64)
        near = (distance <= p.capture_distance_m).nonzero()[0]
        if len(near):
            cap = p.capture_speed_mps / ROBOT.max_speed_mps
            speed = np.array(list(map(math.hypot, v[near, 0].tolist(), v[near, 1].tolist())))
            moving = speed > 0.0
            scale = np.ones(len(near))
            scale[moving] = np.minimum(1.0, cap / speed[moving])
            v[near] *= scale[:, None]
        return v

    def _braking(self, obs: np.ndarray) -> np.ndarray:
        """The velocity commands (rows, robot frame, in [-1, 1]) that slow the robot gently."""
        p = self.params
        v = obs[:, [AttackObs.VEL_X, AttackObs.VEL_Y]].astype(np.float64)
        speed = np.array(list(map(math.hypot, v[:, 0].tolist(), v[:, 1].tolist())))
        out = np.zeros_like(v)
        moving = speed > 0.0
        keep = np.maximum(0.0, 1.0 - p.hold_brake_mps2 * p.decision_period_s / speed[moving])
        out[moving] = keep[:, None] * v[moving] / ROBOT.max_speed_mps
        return out

    def view(self, stage: str, obs: np.ndarray) -> np.ndarray:
        """What the stage's primitive sees of attack observation(s)."""
        return obs[..., self._views[PRIMITIVES[stage]]]

    def widened(self, stage: str, obs: np.ndarray, a: np.ndarray) -> np.ndarray:
        """The attack's actions (rows, float32) for the stage's primitive actions ``a``."""
        out = np.empty((len(a), 4), np.float32)
        if stage == "go-to-ball":  # (vx, vy, omega): drive, no kick
            out[:, :2] = self._capturing(obs, a)
            out[:, 2] = a[:, 2]
            out[:, 3] = -1.0
            return out
        out[:, :2] = self._braking(obs)  # the shooting skills only turn: come to a stop
        out[:, 2] = a[:, 0]
        out[:, 3] = -1.0 if stage == "turn" else a[:, 1]  # turn: (omega, dribble, kick) withheld
        return out

    def act(self, obs: np.ndarray) -> np.ndarray:
        rows = np.asarray(obs, np.float32)[None]
        stage = STAGES[self._episode.next_stages(np.zeros(1, np.intp), rows)[0]]
        primitive = self.primitives[PRIMITIVES[stage]]
        answer = np.asarray(primitive.act(self.view(stage, rows[0])), np.float32)
        return self.widened(stage, rows, answer[None])[0]


class PlayLanes:
    """A play's ``n`` episodes side by side: each lane keeps its own place in the play (the
    stage that chose its last action, its returns to go-to-ball, each stage's decisions and the
    decisions in a row that saw the ball held, > 0, or loose, < 0), and, with memoryless
    primitives, each decision calls a stage's primitive once, on the block of lanes in that
    stage. A primitive's answer to a row does not depend on the other rows of its block (the
    batchable protocol), so every lane plays as ``Play`` plays it alone."""

    def __init__(self, play: Play, n: int):
        self.play = play
        self.stage = np.zeros(n, np.intp)  # index into STAGES
        self.returns = np.zeros(n, np.int64)
        self.stage_steps = np.zeros((n, len(STAGES)), np.int64)
        self.run = np.zeros(n, np.int64)
        # the state each stage was first handed (NaN: never), when the play records hand-offs
        self.entry = np.full((n, len(STAGES), len(HANDOFF_FIELDS)), np.nan)

    def reset(self, lane: int, seed: int | None = None) -> None:
        self.stage[lane] = self.returns[lane] = self.run[lane] = 0
        self.stage_steps[lane] = 0
        self.entry[lane] = np.nan

    def next_stages(self, lanes: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """The stage (index into ``STAGES``) that acts on each lane's attack observation (rows,
        float32), counted in the lanes."""
        play = self.play
        held = play.held(obs)
        run = self.run[lanes]
        run = np.where(held, np.maximum(run, 0) + 1, np.minimum(run, 0) - 1)
        self.run[lanes] = run
        settled = np.abs(run) >= play.params.settle_steps
        stage = self.stage[lanes]
        driving = stage == 0
        lost = ~driving & ~held & settled
        self.returns[lanes[lost]] += 1
        stage = np.where(driving, np.where(held & settled, 1, 0), stage)
        stage[lost] = 0
        aiming = (stage == 1) & ~driving  # a turn that goes on (a lost ball is back at 0)
        stage[aiming & play.aimed(obs)] = 2
        self.stage[lanes] = stage
        if play.handoffs:
            first = np.isnan(self.entry[lanes, stage, 0]).nonzero()[0]
            if len(first):
                self.entry[lanes[first], stage[first]] = handoff_state(obs[first])
        self.stage_steps[lanes, stage] += 1
        return stage

    def act(self, lanes, obs: np.ndarray) -> np.ndarray:
        """Actions (one row per lane in ``lanes``) for their attack observations."""
        play, obs = self.play, np.asarray(obs, np.float32)
        stages = self.next_stages(np.asarray(lanes, np.intp), obs)
        out = np.empty((len(obs), 4), np.float32)
        for k, stage in enumerate(STAGES):
            rows = (stages == k).nonzero()[0]
            if not len(rows):
                continue
            primitive = play.primitives[PRIMITIVES[stage]]
            answers = np.asarray(primitive.act(play.view(stage, obs[rows])), np.float32)
            out[rows] = play.widened(stage, obs[rows], answers)
        return out

    def stage_steps_of(self, lane: int) -> dict[str, int]:
        return {s: int(n) for s, n in zip(STAGES, self.stage_steps[lane], strict=True)}

    def episode_notes(self, lane: int) -> dict[str, object]:
        notes = {
            "stage": STAGES[self.stage[lane]],
            "returns": int(self.returns[lane]),
            **{f"steps_{s.replace('-', '_')}": n for s, n in self.stage_steps_of(lane).items()},
        }
        return {**notes, **self.handoff_notes(lane)} if self.play.handoffs else notes

    def handoff_notes(self, lane: int) -> dict[str, float]:
        """``<stage>_<field>`` of the state each stage was first handed (NaN if never)."""
        return {
            f"{stage.replace('-', '_')}_{name}": float(self.entry[lane, k, j])
            for k, stage in enumerate(STAGES)
            for j, name in enumerate(HANDOFF_FIELDS)
        }
