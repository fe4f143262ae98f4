"""Named observation indices of the skills, shared by the environments (which build the
vectors in this order) and by the controllers that read them, and each dimension's physical
scale (a skill's ``SkillSpec`` holds both)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from enum import IntEnum

import numpy as np


class GoToBallObs(IntEnum):
    """``SSL/GoToBall-v0``: robot frame, metres and m/s."""

    BALL_X = 0
    BALL_Y = 1
    VEL_X = 2
    VEL_Y = 3
    OMEGA = 4
    BALL_DISTANCE = 5
    TOP_LINE_X = 6
    TOP_LINE_Y = 7
    BOTTOM_LINE_X = 8
    BOTTOM_LINE_Y = 9
    LEFT_LINE_X = 10
    LEFT_LINE_Y = 11
    RIGHT_LINE_X = 12
    RIGHT_LINE_Y = 13


class TurnAndShootObs(IntEnum):
    """``SSL/TurnAndShoot-v0``: robot frame; post angles relative to the heading."""

    BALL_X = 0
    BALL_Y = 1
    BALL_VX = 2
    BALL_VY = 3
    OMEGA = 4
    GOAL_DISTANCE = 5
    LEFT_POST_SIN = 6
    LEFT_POST_COS = 7
    RIGHT_POST_SIN = 8
    RIGHT_POST_COS = 9


class ShootGoalieObs(IntEnum):
    """``SSL/ShootGoalie-v0``: turn-and-shoot's ten, then the goalie's centre and edges."""

    BALL_X = 0
    BALL_Y = 1
    BALL_VX = 2
    BALL_VY = 3
    OMEGA = 4
    GOAL_DISTANCE = 5
    LEFT_POST_SIN = 6
    LEFT_POST_COS = 7
    RIGHT_POST_SIN = 8
    RIGHT_POST_COS = 9
    GOALIE_SIN = 10
    GOALIE_COS = 11
    GOALIE_LEFT_EDGE_SIN = 12
    GOALIE_LEFT_EDGE_COS = 13
    GOALIE_RIGHT_EDGE_SIN = 14
    GOALIE_RIGHT_EDGE_COS = 15


class AttackObs(IntEnum):
    """``SSL/Attack-v0``: go-to-ball's fourteen, then the shooting skills' fields go-to-ball
    lacks (the ball's velocity, the goal and the goalie; robot frame)."""

    BALL_X = 0
    BALL_Y = 1
    VEL_X = 2
    VEL_Y = 3
    OMEGA = 4
    BALL_DISTANCE = 5
    TOP_LINE_X = 6
    TOP_LINE_Y = 7
    BOTTOM_LINE_X = 8
    BOTTOM_LINE_Y = 9
    LEFT_LINE_X = 10
    LEFT_LINE_Y = 11
    RIGHT_LINE_X = 12
    RIGHT_LINE_Y = 13
    BALL_VX = 14
    BALL_VY = 15
    GOAL_DISTANCE = 16
    LEFT_POST_SIN = 17
    LEFT_POST_COS = 18
    RIGHT_POST_SIN = 19
    RIGHT_POST_COS = 20
    GOALIE_SIN = 21
    GOALIE_COS = 22
    GOALIE_LEFT_EDGE_SIN = 23
    GOALIE_LEFT_EDGE_COS = 24
    GOALIE_RIGHT_EDGE_SIN = 25
    GOALIE_RIGHT_EDGE_COS = 26


# Where each primitive's observation lies in the attack's, in the primitive's order: the ball's
# position and the turn rate are the same computation in both (robot frame), so they are kept
# once. ``attack_obs[..., ATTACK_VIEWS[skill]]`` is that skill's observation, value for value.
_SHOOTING_VIEW = (
    AttackObs.BALL_X,
    AttackObs.BALL_Y,
    AttackObs.BALL_VX,
    AttackObs.BALL_VY,
    AttackObs.OMEGA,
    AttackObs.GOAL_DISTANCE,
    AttackObs.LEFT_POST_SIN,
    AttackObs.LEFT_POST_COS,
    AttackObs.RIGHT_POST_SIN,
    AttackObs.RIGHT_POST_COS,
)
ATTACK_VIEWS: dict[str, tuple[int, ...]] = {
    "go-to-ball": tuple(int(i) for i in GoToBallObs),
    "turn-and-shoot": tuple(int(i) for i in _SHOOTING_VIEW),
    "shoot-goalie": tuple(int(i) for i in _SHOOTING_VIEW) + tuple(range(21, 27)),
}
# The shooting skills' indices (ShootGoalieObs) that go-to-ball's observation lacks, in order.
ATTACK_SHOOTING_EXTRA = (2, 3, *range(5, 16))


# The physical range each observation spans, in the observation order of each environment (see
# its docstring): dividing by it makes every input of order one (CMA-ES's normalisation, and
# TD3's with obs_scale = physical).
_BALL_START_M = 2.5  # go-to-ball: the ball starts at most 2.5 m away (design §4)
_MAX_SPEED_MPS = 2.5  # the robot's speed limit (design §2)
_MAX_OMEGA_RADPS = 10.0  # the robot's turn-rate limit (design §2)
_HALF_WIDTH_M = 4.5  # a top or bottom line is at most 9 m away; its typical distance
_HALF_LENGTH_M = 6.0  # a left or right line is at most 12 m away; its typical distance
_HELD_BALL_M = 0.1  # a ball on the dribbler sits 0.0945 m ahead of the robot centre
_HELD_BALL_MPS = 1.0  # a held ball moves at omega x 0.0945 m, below 1 m/s
_GOAL_DISTANCE_M = 6.0  # the shooting region lies 1.5 to 7.2 m from the goal centre

_SHOOTING = [_HELD_BALL_M] * 2 + [_HELD_BALL_MPS] * 2 + [_MAX_OMEGA_RADPS, _GOAL_DISTANCE_M]
GO_TO_BALL_SCALES = (
    *[_BALL_START_M] * 2,
    *[_MAX_SPEED_MPS] * 2,
    _MAX_OMEGA_RADPS,
    _BALL_START_M,
    *[_HALF_WIDTH_M] * 4,  # top and bottom lines
    *[_HALF_LENGTH_M] * 4,  # left and right lines
)
TURN_AND_SHOOT_SCALES = (*_SHOOTING, *[1.0] * 4)  # (sin, cos) of the post angles
SHOOT_GOALIE_SCALES = (*_SHOOTING, *[1.0] * 10)  # and of the goalie's centre and edges
ATTACK_SCALES = (*GO_TO_BALL_SCALES, *(SHOOT_GOALIE_SCALES[i] for i in ATTACK_SHOOTING_EXTRA))


# Each observation's bounds, the observation spaces' (and the docstrings' Min / Max): what the
# field and the robot allow, with room for vision noise (millimetres).
_ANY_GAP_M = 16.0  # two points inside the walls (12.6 x 9.6 m) are at most 15.84 m apart
_ROBOT_SPEED_BOUND_MPS = 3.0  # the 2.5 m/s limit, and room for a collision's push
_OMEGA_BOUND_RADPS = 15.0  # the 10 rad/s limit, and room for the spin a collision gives
_BALL_SPEED_BOUND_MPS = 10.0  # a 6.5 m/s kick, reality-gap's kick noise, the face's own speed
_SIDE_LINE_M = 9.5  # a top or bottom line from a robot inside the walls: 9 + 0.3 + 0.09 m
_END_LINE_M = 12.5  # a left or right line: 12 + 0.3 + 0.09 m


def _bounds(pairs: Sequence[tuple[float, float]]) -> tuple[np.ndarray, np.ndarray]:
    low, high = zip(*pairs, strict=True)
    return np.array(low, np.float32), np.array(high, np.float32)


_SHOOTING_BOUNDS = [
    *[(-_ANY_GAP_M, _ANY_GAP_M)] * 2,
    *[(-_BALL_SPEED_BOUND_MPS, _BALL_SPEED_BOUND_MPS)] * 2,
    (-_OMEGA_BOUND_RADPS, _OMEGA_BOUND_RADPS),
    (0.0, _ANY_GAP_M),
]
GO_TO_BALL_BOUNDS = _bounds(
    [
        *[(-_ANY_GAP_M, _ANY_GAP_M)] * 2,
        *[(-_ROBOT_SPEED_BOUND_MPS, _ROBOT_SPEED_BOUND_MPS)] * 2,
        (-_OMEGA_BOUND_RADPS, _OMEGA_BOUND_RADPS),
        (0.0, _ANY_GAP_M),
        *[(-_SIDE_LINE_M, _SIDE_LINE_M)] * 4,
        *[(-_END_LINE_M, _END_LINE_M)] * 4,
    ]
)
TURN_AND_SHOOT_BOUNDS = _bounds([*_SHOOTING_BOUNDS, *[(-1.0, 1.0)] * 4])
SHOOT_GOALIE_BOUNDS = _bounds([*_SHOOTING_BOUNDS, *[(-1.0, 1.0)] * 10])
ATTACK_BOUNDS = tuple(
    np.concatenate([go, shoot[list(ATTACK_SHOOTING_EXTRA)]])
    for go, shoot in zip(GO_TO_BALL_BOUNDS, SHOOT_GOALIE_BOUNDS, strict=True)
)


def float32_columns(columns: Sequence) -> np.ndarray:
    """Columns of one length (arrays or lists) side by side as a float32 batch of observations:
    ``np.column_stack(columns).astype(np.float32)``'s values (each float rounded once), without
    its intermediate float64 copy and per-column checks, which cost more than the work at the
    batched world's sizes."""
    out = np.empty((len(columns[0]), len(columns)), np.float32)
    for k, column in enumerate(columns):
        out[:, k] = column
    return out


HANDOFF_FIELDS = ("ball_distance_m", "goal_distance_m", "goal_bearing_rad", "speed_mps")
"""What a play records of the state each of its stages is handed (``handoff_state``)."""


def handoff_state(obs: np.ndarray) -> np.ndarray:
    """``HANDOFF_FIELDS`` of attack observations (rows, as the play sees them): the ball's and
    the goal centre's distance, the goal centre's bearing off the heading (the bisector of the
    posts) and the robot's speed."""
    obs = np.asarray(obs, np.float64)
    sin_aim = (obs[:, AttackObs.LEFT_POST_SIN] + obs[:, AttackObs.RIGHT_POST_SIN]).tolist()
    cos_aim = (obs[:, AttackObs.LEFT_POST_COS] + obs[:, AttackObs.RIGHT_POST_COS]).tolist()
    vx, vy = obs[:, AttackObs.VEL_X].tolist(), obs[:, AttackObs.VEL_Y].tolist()
    return np.stack(
        [
            obs[:, AttackObs.BALL_DISTANCE],
            obs[:, AttackObs.GOAL_DISTANCE],
            np.array(list(map(math.atan2, sin_aim, cos_aim))),
            np.array(list(map(math.hypot, vx, vy))),
        ],
        axis=1,
    )
