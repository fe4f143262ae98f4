"""What goes into a world and what comes out: the radio command in the robot frame, and the
vision measurement in the world frame."""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

NOISE_BLOCK = 256  # vision noise is drawn this many frames at a time


class Command(NamedTuple):
    """A radio command in the robot frame: m/s, m/s, rad/s, strength in [0, 1], m/s."""

    vx_mps: float = 0.0
    vy_mps: float = 0.0
    omega_radps: float = 0.0
    dribble: float = 0.0
    kick_speed_mps: float = 0.0


STOP = Command()


class Measurement(NamedTuple):
    """What vision and the state estimator report: noisy poses, estimated velocities (world)."""

    robot_x: float
    robot_y: float
    heading: float
    robot_vx: float
    robot_vy: float
    robot_omega: float
    ball_x: float
    ball_y: float
    ball_vx: float
    ball_vy: float


def _columns(name: str, fields: tuple[str, ...]) -> type[IntEnum]:
    columns = IntEnum(name, [(f.upper(), i) for i, f in enumerate(fields)], module=__name__)
    columns.__doc__ = f"The columns of a batch of rows of {', '.join(fields)}, by field."
    return columns


CommandCol = _columns("CommandCol", Command._fields)
"""A batch of commands' columns (``BatchedWorld.command``'s rows): ``CommandCol.KICK_SPEED_MPS``."""
MeasurementCol = _columns("MeasurementCol", Measurement._fields)
"""A batch of measurements' or true states' columns (``BatchedWorld.observe``'s and ``state``'s
rows): ``MeasurementCol.BALL_X``."""
GoalieCol = _columns("GoalieCol", ("x_m", "y_m", "vy_mps"))
"""A batch of moving goalies' columns (``BatchedWorld.goalie_states``' rows): ``GoalieCol.Y_M``."""
