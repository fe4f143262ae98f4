"""Named observation indices of the three skills, shared by the environments (which build the
vectors in this order) and by the controllers that read them."""

from __future__ import annotations

from enum import IntEnum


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
