"""The pymunk objects of a scene, made one way for both worlds: the space, the robot and the
kinematic control body it follows, the ball, the static goalie, and the joints that carry the
robot's drive, the carpet's friction and the dribbler (their force limits come from
``rules``). Each world adds them to its spaces in its own order."""

from __future__ import annotations

import math

import pymunk

from benchmark.sim.field import BALL_TYPE, GOALIE_TYPE, ROBOT_TYPE, robot_vertices
from benchmark.sim.params import SimParams


def new_space(p: SimParams) -> pymunk.Space:
    space = pymunk.Space()
    space.iterations = p.timing.solver_iterations
    space.collision_slop = p.timing.collision_slop_m
    return space


def robot_moment(p: SimParams) -> float:
    """The robot's moment of inertia, kg m²: a uniform disc of its radius."""
    return pymunk.moment_for_circle(p.robot.mass_kg, 0.0, p.robot.radius_m)


def _robot_shape(body: pymunk.Body, p: SimParams, collision_type: int) -> pymunk.Poly:
    r = p.robot
    shape = pymunk.Poly(body, robot_vertices(r.radius_m, r.front_m, r.arc_vertices))
    shape.elasticity = r.elasticity
    shape.friction = r.friction
    shape.collision_type = collision_type
    return shape


def robot(p: SimParams) -> tuple[pymunk.Body, pymunk.Poly]:
    body = pymunk.Body(p.robot.mass_kg, robot_moment(p))
    return body, _robot_shape(body, p, ROBOT_TYPE)


def control_body() -> pymunk.Body:
    """The kinematic body that moves at the commanded velocity; the robot follows it."""
    return pymunk.Body(body_type=pymunk.Body.KINEMATIC)


def drive_joints(
    control: pymunk.Body, body: pymunk.Body, p: SimParams
) -> tuple[pymunk.PivotJoint, pymunk.GearJoint]:
    """The robot's low-level controller (the Chipmunk "tank" pattern): a pivot and a gear joint
    to the control body whose forces are limited to mass x acceleration (the drive's limit is
    set each step by ``rules.drive_force``) and moment x angular acceleration."""
    drive = pymunk.PivotJoint(control, body, (0, 0), (0, 0))
    drive.max_bias = 0.0
    drive.max_force = p.robot.mass_kg * p.robot.max_accel_mps2
    turn = pymunk.GearJoint(control, body, 0.0, 1.0)
    turn.max_bias = 0.0
    turn.max_force = robot_moment(p) * p.robot.max_alpha_radps2
    return drive, turn


def ball(p: SimParams) -> tuple[pymunk.Body, pymunk.Circle]:
    b = p.ball
    body = pymunk.Body(b.mass_kg, pymunk.moment_for_circle(b.mass_kg, 0, b.radius_m))
    shape = pymunk.Circle(body, b.radius_m)
    shape.elasticity = 1.0  # pymunk multiplies elasticities: the partner's value rules
    shape.friction = b.friction
    shape.collision_type = BALL_TYPE
    return body, shape


def carpet_joint(static: pymunk.Body, ball_body: pymunk.Body) -> pymunk.PivotJoint:
    """A pivot to the static body whose force limit is the carpet's friction (a Coulomb
    friction that never reverses the ball; ``rules.carpet_deceleration`` sets it)."""
    carpet = pymunk.PivotJoint(static, ball_body, (0, 0), (0, 0))
    carpet.max_bias = 0.0
    return carpet


def dribbler_joint(
    robot_body: pymunk.Body, ball_body: pymunk.Body, p: SimParams
) -> pymunk.PivotJoint:
    """A pivot between the front face and the ball, in force only while the dribbler holds it
    (its limit: the strength times the dribbler's acceleration times the ball's mass)."""
    joint = pymunk.PivotJoint(
        robot_body, ball_body, (p.robot.front_m + p.ball.radius_m, 0.0), (0.0, 0.0)
    )
    joint.max_bias = p.dribbler.pull_in_speed_mps
    return joint


def goalie(p: SimParams, y: float = 0.0, moving: bool = False) -> tuple[pymunk.Body, pymunk.Poly]:
    """A goalie of the robot's shape, centred at ``y`` on the +x goal line, facing the field:
    static, or (``moving``) kinematic, moved by the velocity it is given."""
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC if moving else pymunk.Body.STATIC)
    body.position = (p.field.half_length_m, y)
    body.angle = math.pi
    return body, _robot_shape(body, p, GOALIE_TYPE)
