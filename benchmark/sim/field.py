"""The shapes of the field and the robot: the walls and goals as segments, the robot's
outline (its flat front face), and the collision types the worlds' callbacks tell apart."""

from __future__ import annotations

import math

import pymunk

from benchmark.sim.params import FieldParams, SimParams

BALL_TYPE, ROBOT_TYPE, GOALIE_TYPE, WALL_TYPE = 1, 2, 3, 4


def robot_vertices(radius_m: float, front_m: float, n_arc: int) -> list[tuple[float, float]]:
    """A convex polygon: the round back of the robot, cut flat by its front face at x = front_m."""
    half_angle = math.atan2(math.sqrt(radius_m**2 - front_m**2), front_m)
    sweep = 2 * math.pi - 2 * half_angle
    return [
        (
            radius_m * math.cos(half_angle + sweep * i / (n_arc - 1)),
            radius_m * math.sin(half_angle + sweep * i / (n_arc - 1)),
        )
        for i in range(n_arc)
    ]


Segment = tuple[tuple[float, float], tuple[float, float]]


def wall_segments(f: FieldParams, dx: float = 0.0, dy: float = 0.0) -> list[Segment]:
    """The boundary walls and the two goals' posts and back walls, shifted by (dx, dy)."""
    half_t = f.boundary_wall_m / 2
    xw = f.half_length_m + f.runoff_m + half_t
    yw = f.half_width_m + f.runoff_m + half_t
    segments = [
        ((-xw, -yw), (xw, -yw)),
        ((xw, -yw), (xw, yw)),
        ((xw, yw), (-xw, yw)),
        ((-xw, yw), (-xw, -yw)),
    ]
    g = f.goal_wall_m / 2
    post_y = f.goal_half_width_m + g
    back_x = f.half_length_m + f.goal_depth_m + g
    for s in (1.0, -1.0):
        segments += [
            ((s * f.half_length_m, post_y), (s * (back_x + g), post_y)),
            ((s * f.half_length_m, -post_y), (s * (back_x + g), -post_y)),
            ((s * back_x, -post_y - g), (s * back_x, post_y + g)),
        ]
    return [((ax + dx, ay + dy), (bx + dx, by + dy)) for (ax, ay), (bx, by) in segments]


def make_wall(static: pymunk.Body, a, b, params: SimParams) -> pymunk.Segment:
    wall = pymunk.Segment(static, a, b, params.field.boundary_wall_m / 2)
    wall.elasticity = params.ball.wall_elasticity
    wall.friction = params.ball.friction
    wall.collision_type = WALL_TYPE
    return wall
