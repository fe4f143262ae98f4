"""The rules of the simulated robot and ball, written once for both worlds.

``World`` (one scene) and ``BatchedWorld`` (many) hand pymunk the same forces and velocities
because both take them from here: the firmware's transform of a command, the drive's force
limit, the kick, the carpet's friction, the goal zone's finer substeps and a lost radio
command. These are plain arithmetic on floats, with no pymunk in them. A rule the batched world
applies to every scene at once has an array form beside its scalar one (``firmware_targets``,
``balls_on_dribbler``), and ``tests/test_physics.py`` holds the two equal bit for bit; a rule
that fires for a few scenes at a time (a kick, a sliding ball, a lost command) has one form,
called per scene.
"""

from __future__ import annotations

import math

import numpy as np

from benchmark.sim.params import BallParams, KickerParams, RobotParams, SimParams, TimingParams


def firmware_target(
    robot: RobotParams,
    dt_s: float,
    command: tuple[float, float, float],
    heading: float,
    omega: float,
    moving2: float,
) -> tuple[float, float, float, bool]:
    """What the robot's firmware asks of the drive this step: (world vx, vy, omega, braking).

    The robot-frame command (vx, vy m/s, omega rad/s) turns into the world frame at the
    mid-step heading, is clamped to the top speed and turn rate, and brakes (the drive's
    higher force limit) when it is slower than the robot's speed now (``moving2``, m²/s²)."""
    vx, vy, w = command
    mid = heading + 0.5 * omega * dt_s
    c, s = math.cos(mid), math.sin(mid)
    tvx = c * vx - s * vy
    tvy = s * vx + c * vy
    speed = math.hypot(tvx, tvy)
    if speed > robot.max_speed_mps:
        tvx *= robot.max_speed_mps / speed
        tvy *= robot.max_speed_mps / speed
        speed = robot.max_speed_mps
    w_max = robot.max_omega_radps
    return tvx, tvy, max(-w_max, min(w_max, w)), speed * speed < moving2


def firmware_targets(
    robot: RobotParams, dt_s: float, command: np.ndarray, state: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``firmware_target`` over scenes: ``command`` rows (vx, vy, omega, ...), ``state`` rows as
    ``World.state()``. The same numbers, element for element."""
    heading, omega = state[:, 2], state[:, 5]
    mid = heading + 0.5 * omega * dt_s
    c, sn = np.cos(mid), np.sin(mid)
    tvx = c * command[:, 0] - sn * command[:, 1]
    tvy = sn * command[:, 0] + c * command[:, 1]
    speed = np.hypot(tvx, tvy)
    fast = speed > robot.max_speed_mps
    moving2 = state[:, 3] * state[:, 3] + state[:, 4] * state[:, 4]
    # NumPy's hypot can be an ulp off math's: redo it where the ulp would matter, the clamp's
    # scale and a braking test too close to call (not a command to stand still: both give
    # exactly 0 there).
    close = np.abs(speed * speed - moving2) <= 1e-12 * (moving2 + 1e-300)
    for j in (fast | (close & (speed > 0.0))).nonzero()[0]:
        speed[j] = math.hypot(tvx[j], tvy[j])
    fast = speed > robot.max_speed_mps
    if fast.any():
        scale = robot.max_speed_mps / speed[fast]
        tvx[fast] *= scale
        tvy[fast] *= scale
        speed[fast] = robot.max_speed_mps
    w_max = robot.max_omega_radps  # np.clip's values, without its wrapper's cost
    omega_cmd = np.minimum(np.maximum(command[:, 2], -w_max), w_max)
    return tvx, tvy, omega_cmd, speed * speed < moving2


def drive_force(robot: RobotParams, braking: bool) -> float:
    """The drive joint's force limit, N: the robot's mass times its acceleration or braking."""
    return robot.mass_kg * (robot.max_brake_mps2 if braking else robot.max_accel_mps2)


def command_lost(rng: np.random.Generator, loss_prob: float) -> bool:
    """Whether the radio drops this step's command (the robot then repeats the last one it
    received, without its kick). Draws a number only where commands can be lost."""
    return loss_prob > 0.0 and rng.random() < loss_prob


def kick_velocity(
    kicker: KickerParams,
    rng: np.random.Generator,
    kick_speed_mps: float,
    robot_state: tuple[float, ...],
    ball_xy: tuple[float, float],
) -> tuple[float, float]:
    """The ball's velocity as it leaves the kicker: the kick speed (capped, with the profile's
    speed and direction noise) along the heading, relative to the moving front face.
    ``robot_state`` is (x, y, heading, vx, vy, omega)."""
    x, y, heading, vx, vy, omega = robot_state
    bx, by = ball_xy
    speed = min(kick_speed_mps, kicker.max_speed_mps)
    direction = heading
    if kicker.speed_rel_sigma > 0.0:
        speed *= 1.0 + kicker.speed_rel_sigma * rng.standard_normal()
    if kicker.direction_sigma_rad > 0.0:
        direction += kicker.direction_sigma_rad * rng.standard_normal()
    return (
        vx - omega * (by - y) + speed * math.cos(direction),
        vy + omega * (bx - x) + speed * math.sin(direction),
    )


def roll_below(ball: BallParams, speed_mps: float) -> float:
    """A kicked or placed ball slides until its speed falls below this, then rolls (m/s)."""
    return ball.slide_to_roll_ratio * speed_mps


def carpet_deceleration(
    ball: BallParams, dt_s: float, speed_mps: float, sliding: bool, roll_below_mps: float
) -> tuple[float, bool]:
    """The carpet's deceleration over the next step (m/s²) and whether the ball still slides
    after it: sliding, then rolling, integrated exactly within the step."""
    if not sliding:
        return ball.roll_decel_mps2, False
    if speed_mps - ball.slide_decel_mps2 * dt_s >= roll_below_mps:
        return ball.slide_decel_mps2, True
    # The switch to rolling falls inside this step: use the step's mean deceleration.
    t_slide = max(0.0, speed_mps - roll_below_mps) / ball.slide_decel_mps2
    end = max(0.0, min(speed_mps, roll_below_mps) - ball.roll_decel_mps2 * (dt_s - t_slide))
    return (speed_mps - end) / dt_s, False


def goal_zone(p: SimParams) -> tuple[float, float]:
    """(|x| beyond, |y| within) of the zones at both goals where a fast ball takes finer
    substeps, so that it cannot tunnel through a 2 cm post."""
    t, f = p.timing, p.field
    return f.half_length_m - t.goal_zone_m, f.goal_half_width_m + f.goal_wall_m + t.goal_zone_m


def substeps(timing: TimingParams, ball_speed_mps: float) -> int:
    """Physics substeps of a control step with the ball in a goal zone at this speed."""
    travel = ball_speed_mps * timing.control_dt_s / timing.goal_zone_max_ball_travel_m
    return max(timing.substeps, math.ceil(travel))


def ball_on_dribbler(
    p: SimParams, x: float, y: float, heading: float, bx: float, by: float
) -> bool:
    """Whether a ball at (bx, by) touches the front face of a robot at (x, y, heading), within
    the dribbler's width and contact tolerance."""
    dx, dy = bx - x, by - y
    c, s = math.cos(heading), math.sin(heading)
    fwd = c * dx + s * dy
    side = -s * dx + c * dy
    gap = fwd - p.robot.front_m - p.ball.radius_m
    return (
        fwd >= p.robot.front_m
        and gap <= p.dribbler.contact_tolerance_m
        and abs(side) <= p.dribbler.width_m / 2
    )


def balls_on_dribbler(p: SimParams, state: np.ndarray) -> np.ndarray:
    """``ball_on_dribbler`` over state rows (as ``World.state()``)."""
    dx, dy = state[:, 6] - state[:, 0], state[:, 7] - state[:, 1]
    c, sn = np.cos(state[:, 2]), np.sin(state[:, 2])
    fwd = c * dx + sn * dy
    side = -sn * dx + c * dy
    gap = fwd - p.robot.front_m - p.ball.radius_m
    return (
        (fwd >= p.robot.front_m)
        & (gap <= p.dribbler.contact_tolerance_m)
        & (np.abs(side) <= p.dribbler.width_m / 2)
    )


def goal_line_crossing(
    line_x: float, prev: tuple[float, float], now: tuple[float, float]
) -> float | None:
    """Where a ball that moved from ``prev`` to ``now`` crossed x = ``line_x`` forwards (the y
    there, by linear interpolation over the step), or None."""
    (px, py), (bx, by) = prev, now
    if px < line_x <= bx:
        return py + (line_x - px) / (bx - px) * (by - py)
    return None
