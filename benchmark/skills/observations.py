"""Named observation indices of the skills, shared by the environments (which build the
vectors in this order) and by the controllers that read them, and each dimension's physical
scale (a skill's ``SkillSpec`` holds both)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np


@dataclass(frozen=True)
class ObsField:
    """One observation value: its enum name, what it is, its unit, its bounds (the ``Box``'s)
    and its physical scale (dividing by it makes the input of order one: CMA-ES's
    normalisation, and TD3's with ``obs_scale = physical``)."""

    name: str
    about: str
    unit: str
    low: float
    high: float
    scale: float


# Each observation's bounds, the observation spaces' (and the docstrings' Min / Max): what the
# field and the robot allow, with room for vision noise (millimetres).
_ANY_GAP_M = 16.0  # two points inside the walls (12.6 x 9.6 m) are at most 15.84 m apart
_ROBOT_SPEED_BOUND_MPS = 3.0  # the 2.5 m/s limit, and room for a collision's push
_OMEGA_BOUND_RADPS = 15.0  # the 10 rad/s limit, and room for the spin a collision gives
_BALL_SPEED_BOUND_MPS = 10.0  # a 6.5 m/s kick, reality-gap's kick noise, the face's own speed
_SIDE_LINE_M = 9.5  # a top or bottom line from a robot inside the walls: 9 + 0.3 + 0.09 m
_END_LINE_M = 12.5  # a left or right line: 12 + 0.3 + 0.09 m

# The physical range each observation spans (its scale).
_BALL_START_M = 2.5  # go-to-ball: the ball starts at most 2.5 m away (design §4)
_MAX_SPEED_MPS = 2.5  # the robot's speed limit (design §2)
_MAX_OMEGA_RADPS = 10.0  # the robot's turn-rate limit (design §2)
_HALF_WIDTH_M = 4.5  # a top or bottom line is at most 9 m away; its typical distance
_HALF_LENGTH_M = 6.0  # a left or right line is at most 12 m away; its typical distance
_HELD_BALL_M = 0.1  # a ball on the dribbler sits 0.0945 m ahead of the robot centre
_HELD_BALL_MPS = 1.0  # a held ball moves at omega x 0.0945 m, below 1 m/s
_GOAL_DISTANCE_M = 6.0  # the shooting region lies 1.5 to 7.2 m from the goal centre


def _field(name: str, about: str, unit: str, bound: float, scale: float, low=None) -> ObsField:
    return ObsField(name, about, unit, -bound if low is None else low, bound, scale)


def _unit_circle(name: str, about: str) -> tuple[ObsField, ObsField]:
    """The (sin, cos) pair of an angle from the heading."""
    return (
        ObsField(f"{name}_SIN", f"sin of {about} from the heading", "", -1.0, 1.0, 1.0),
        ObsField(f"{name}_COS", f"cos of {about}", "", -1.0, 1.0, 1.0),
    )


def _line(name: str, about: str, bound: float, scale: float) -> tuple[ObsField, ObsField]:
    """The closest point of a field line, x and y."""
    return (
        _field(f"{name}_X", f"closest point of {about}, x", "m", bound, scale),
        _field(f"{name}_Y", f"closest point of {about}, y", "m", bound, scale),
    )


_OMEGA = _field("OMEGA", "robot angular velocity", "rad/s", _OMEGA_BOUND_RADPS, _MAX_OMEGA_RADPS)
GO_TO_BALL_FIELDS: tuple[ObsField, ...] = (
    _field("BALL_X", "ball x", "m", _ANY_GAP_M, _BALL_START_M),
    _field("BALL_Y", "ball y", "m", _ANY_GAP_M, _BALL_START_M),
    _field("VEL_X", "robot velocity x", "m/s", _ROBOT_SPEED_BOUND_MPS, _MAX_SPEED_MPS),
    _field("VEL_Y", "robot velocity y", "m/s", _ROBOT_SPEED_BOUND_MPS, _MAX_SPEED_MPS),
    _OMEGA,
    _field(
        "BALL_DISTANCE",
        "robot-ball distance (centre to centre)",
        "m",
        _ANY_GAP_M,
        _BALL_START_M,
        low=0.0,
    ),  # fmt: skip
    *_line("TOP_LINE", "the top line (+y)", _SIDE_LINE_M, _HALF_WIDTH_M),
    *_line("BOTTOM_LINE", "the bottom line (-y)", _SIDE_LINE_M, _HALF_WIDTH_M),
    *_line("LEFT_LINE", "the left line (-x)", _END_LINE_M, _HALF_LENGTH_M),
    *_line("RIGHT_LINE", "the right line (+x)", _END_LINE_M, _HALF_LENGTH_M),
)
"""``SSL/GoToBall-v0``: robot frame (x ahead, y to the left), metres and m/s."""
TURN_AND_SHOOT_FIELDS: tuple[ObsField, ...] = (
    _field("BALL_X", "ball x (0.0945 on the dribbler)", "m", _ANY_GAP_M, _HELD_BALL_M),
    _field("BALL_Y", "ball y", "m", _ANY_GAP_M, _HELD_BALL_M),
    _field("BALL_VX", "ball velocity x", "m/s", _BALL_SPEED_BOUND_MPS, _HELD_BALL_MPS),
    _field("BALL_VY", "ball velocity y", "m/s", _BALL_SPEED_BOUND_MPS, _HELD_BALL_MPS),
    _OMEGA,
    _field(
        "GOAL_DISTANCE",
        "robot distance to the goal-line centre (6, 0)",
        "m",
        _ANY_GAP_M,
        _GOAL_DISTANCE_M,
        low=0.0,
    ),  # fmt: skip
    *_unit_circle("LEFT_POST", "the left post's angle"),
    *_unit_circle("RIGHT_POST", "the right post's angle"),
)
"""``SSL/TurnAndShoot-v0``: robot frame; post angles relative to the heading."""
SHOOT_GOALIE_FIELDS: tuple[ObsField, ...] = (
    *TURN_AND_SHOOT_FIELDS,
    *_unit_circle("GOALIE", "the goalie centre's angle"),
    *_unit_circle("GOALIE_LEFT_EDGE", "the goalie's left edge angle"),
    *_unit_circle("GOALIE_RIGHT_EDGE", "the goalie's right edge angle"),
)
"""``SSL/ShootGoalie-v0``: turn-and-shoot's, then the goalie's centre and edges."""
_GO_TO_BALL_NAMES = {f.name for f in GO_TO_BALL_FIELDS}
# The shooting skills' indices (in SHOOT_GOALIE_FIELDS) of the fields go-to-ball lacks, in order:
# the ball's position and the turn rate are the same computation in both (robot frame).
ATTACK_SHOOTING_EXTRA = tuple(
    i for i, f in enumerate(SHOOT_GOALIE_FIELDS) if f.name not in _GO_TO_BALL_NAMES
)
ATTACK_FIELDS: tuple[ObsField, ...] = (
    *GO_TO_BALL_FIELDS,
    *(SHOOT_GOALIE_FIELDS[i] for i in ATTACK_SHOOTING_EXTRA),
)
"""``SSL/Attack-v0``: go-to-ball's, then the shooting skills' fields go-to-ball lacks (the
ball's velocity, the goal and the goalie; robot frame)."""


def _obs_enum(name: str, fields: Sequence[ObsField], doc: str) -> type[IntEnum]:
    enum = IntEnum(name, [(f.name, i) for i, f in enumerate(fields)], module=__name__)
    enum.__doc__ = doc
    return enum


GoToBallObs = _obs_enum("GoToBallObs", GO_TO_BALL_FIELDS, "``SSL/GoToBall-v0``'s indices.")
TurnAndShootObs = _obs_enum(
    "TurnAndShootObs", TURN_AND_SHOOT_FIELDS, "``SSL/TurnAndShoot-v0``'s indices."
)
ShootGoalieObs = _obs_enum(
    "ShootGoalieObs", SHOOT_GOALIE_FIELDS, "``SSL/ShootGoalie-v0``'s indices."
)
AttackObs = _obs_enum("AttackObs", ATTACK_FIELDS, "``SSL/Attack-v0``'s indices.")

# Where each primitive's observation lies in the attack's, in the primitive's order, by name:
# ``attack_obs[..., ATTACK_VIEWS[skill]]`` is that skill's observation, value for value.
ATTACK_VIEWS: dict[str, tuple[int, ...]] = {
    skill: tuple(int(AttackObs[f.name]) for f in fields)
    for skill, fields in (
        ("go-to-ball", GO_TO_BALL_FIELDS),
        ("turn-and-shoot", TURN_AND_SHOOT_FIELDS),
        ("shoot-goalie", SHOOT_GOALIE_FIELDS),
    )
}


def scales(fields: Sequence[ObsField]) -> tuple[float, ...]:
    return tuple(f.scale for f in fields)


def bounds(fields: Sequence[ObsField]) -> tuple[np.ndarray, np.ndarray]:
    """The observation space's (low, high), float32."""
    return (
        np.array([f.low for f in fields], np.float32),
        np.array([f.high for f in fields], np.float32),
    )


GO_TO_BALL_SCALES = scales(GO_TO_BALL_FIELDS)
TURN_AND_SHOOT_SCALES = scales(TURN_AND_SHOOT_FIELDS)
SHOOT_GOALIE_SCALES = scales(SHOOT_GOALIE_FIELDS)
ATTACK_SCALES = scales(ATTACK_FIELDS)
GO_TO_BALL_BOUNDS = bounds(GO_TO_BALL_FIELDS)
TURN_AND_SHOOT_BOUNDS = bounds(TURN_AND_SHOOT_FIELDS)
SHOOT_GOALIE_BOUNDS = bounds(SHOOT_GOALIE_FIELDS)
ATTACK_BOUNDS = bounds(ATTACK_FIELDS)


def observation_table(fields: Sequence[ObsField]) -> str:
    """The Gymnasium-style table of an observation (Num, Observation, Min, Max, Unit)."""
    rows = [("Num", "Observation", "Min", "Max", "Unit")]
    rows += [(str(i), f.about, f"{f.low:g}", f"{f.high:g}", f.unit) for i, f in enumerate(fields)]
    widths = [max(len(r[k]) for r in rows) for k in range(5)]
    line = lambda r: "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"
    rule = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(rows[0]), rule, *map(line, rows[1:])])


def with_observation_table(fields: Sequence[ObsField]):
    """A class decorator: the environment's docstring gets the table of its declared fields
    where it says ``{observation table}`` (one declaration, so the table cannot drift)."""

    def decorate(cls: type) -> type:
        doc = cls.__doc__ or ""
        marker = next(line for line in doc.splitlines() if "{observation table}" in line)
        indent = marker[: len(marker) - len(marker.lstrip())]
        table = "\n".join(indent + row for row in observation_table(fields).splitlines())
        cls.__doc__ = doc.replace(marker, table)
        return cls

    return decorate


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
