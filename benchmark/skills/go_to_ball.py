"""``SSL/GoToBall-v0``: drive to a resting ball and touch it with the dribbler."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from benchmark.core import paper
from benchmark.sim.messages import CommandCol as C
from benchmark.sim.messages import Measurement
from benchmark.sim.messages import MeasurementCol as M
from benchmark.sim.params import FieldParams
from benchmark.skills.base import TWO_PI, SSLSkillEnv, to_robot_frame
from benchmark.skills.observations import (
    GO_TO_BALL_BOUNDS,
    GO_TO_BALL_FIELDS,
    GO_TO_BALL_SCALES,
    GoToBallObs,
    float32_columns,
    with_observation_table,
)
from benchmark.skills.spec import SkillSpec

_GAUSS_PEAK = 5.0 / math.sqrt(2.0 * math.pi)


def go_to_ball_distance_reward(distance_m: float, bearing_rad: float) -> float:
    """Paper §III-C: r_distance = 5/sqrt(2 pi) exp(-(d^2 + theta^2) / 2) - 2."""
    return (
        _GAUSS_PEAK * math.exp(-0.5 * (distance_m * distance_m + bearing_rad * bearing_rad)) - 2.0
    )


def go_to_ball_features(m: Measurement, field: FieldParams) -> list[float]:
    """Go-to-ball's 14 observations (``GoToBallObs``) of a measurement, robot frame: the one
    computation its environment and any composed task (``SSL/Attack-v0``) share."""
    c, s = math.cos(m.heading), math.sin(m.heading)
    hx, hy = field.half_length_m, field.half_width_m
    dx, dy = m.ball_x - m.robot_x, m.ball_y - m.robot_y
    # Closest points of the lines, relative to the robot: (0, +-hy - y) and (+-hx - x, 0).
    top, bottom = hy - m.robot_y, -hy - m.robot_y
    left, right = -hx - m.robot_x, hx - m.robot_x
    return [
        *to_robot_frame(c, s, dx, dy),
        *to_robot_frame(c, s, m.robot_vx, m.robot_vy),
        m.robot_omega,
        math.hypot(dx, dy),
        *_line_features(c, s, top, bottom, left, right),
    ]


def _line_features(c, s, top, bottom, left, right) -> list:
    """The closest points of the four lines, (0, top), (0, bottom), (left, 0) and (right, 0)
    from the robot, in its frame: ``to_robot_frame`` without its zero terms (floats or arrays)."""
    return [s * top, c * top, s * bottom, c * bottom, c * left, -s * left, c * right, -s * right]


def batch_go_to_ball_features(m: np.ndarray, field: FieldParams) -> list:
    """``go_to_ball_features``' 14 columns for measurement rows (``Measurement``'s fields), bit
    for bit: NumPy's cos and sin round as math's do, its hypot does not (so math's)."""
    heading = m[:, M.HEADING]
    c, s = np.cos(heading), np.sin(heading)
    hx, hy = field.half_length_m, field.half_width_m
    dx, dy = m[:, M.BALL_X] - m[:, M.ROBOT_X], m[:, M.BALL_Y] - m[:, M.ROBOT_Y]
    top, bottom = hy - m[:, M.ROBOT_Y], -hy - m[:, M.ROBOT_Y]
    left, right = -hx - m[:, M.ROBOT_X], hx - m[:, M.ROBOT_X]
    vx, vy = m[:, M.ROBOT_VX], m[:, M.ROBOT_VY]
    return [
        *to_robot_frame(c, s, dx, dy),
        *to_robot_frame(c, s, vx, vy),
        m[:, M.ROBOT_OMEGA],
        list(map(math.hypot, dx.tolist(), dy.tolist())),
        *_line_features(c, s, top, bottom, left, right),
    ]


def place_robot_and_ball(
    env: SSLSkillEnv, demo: bool = False, ball_clear_of: tuple[float, float, float] | None = None
) -> None:
    """Go-to-ball's start in ``env``'s world: the robot uniform on the field at least the spawn
    margin inside the lines, heading uniform; the ball at rest at a uniform distance and bearing
    (straight ahead for a demonstration), inside the field and, if ``ball_clear_of`` = (x, y,
    gap m) is given, more than the gap from that point (a goalie). Redrawn until it fits."""
    f, k, world = env.field, env.skill, env.world
    hx, hy = f.half_length_m, f.half_width_m
    x = env._uniform(-hx + k.spawn_margin_m, hx - k.spawn_margin_m)
    y = env._uniform(-hy + k.spawn_margin_m, hy - k.spawn_margin_m)
    heading = env._uniform(-math.pi, math.pi)
    world.place_robot(x, y, heading)
    ball_margin = env.sim_params.ball.radius_m
    while True:
        d = env._uniform(k.ball_distance_min_m, k.ball_distance_max_m)
        bearing = 0.0 if demo else env._uniform(0.0, TWO_PI)
        bx = x + d * math.cos(heading + bearing)
        by = y + d * math.sin(heading + bearing)
        inside = abs(bx) <= hx - ball_margin and abs(by) <= hy - ball_margin
        if inside and (
            ball_clear_of is None
            or math.hypot(bx - ball_clear_of[0], by - ball_clear_of[1]) > ball_clear_of[2]
        ):
            break
        if demo:
            heading = env._uniform(-math.pi, math.pi)
            world.place_robot(x, y, heading)
    world.place_ball(bx, by)


@with_observation_table(GO_TO_BALL_FIELDS)
class GoToBallEnv(SSLSkillEnv):
    """Go to the ball (paper §III-C-1).

    ## Description
    An omnidirectional SSL robot starts anywhere on the field and must touch a resting ball with
    its dribbler (the flat front face, 0.08 m wide).

    ## Action Space
    ``Box(-1, 1, (3,))``: robot-frame velocity command (vx, vy, omega) scaled by (2.5 m/s,
    2.5 m/s, 10 rad/s); the robot's low-level controller tracks it under its speed and
    acceleration limits. Values outside [-1, 1] are clipped.

    ## Observation Space
    ``Box(low, high, (14,))``, in the robot frame (x ahead, y to the left), from the profile's
    noisy vision; indices are named in ``benchmark.skills.observations.GoToBallObs``.

    {observation table}

    ## Rewards
    ``r_distance = 5/sqrt(2 pi) exp(-(d^2 + theta^2)/2) - 2`` every step (d: robot-ball distance,
    theta: bearing of the ball, true state), plus 100 when the ball touches the dribbler.

    ## Starting State
    Robot uniform on the field at least 0.3 m inside the lines, heading uniform; ball at rest at
    a uniform distance in [0.5, 2.5] m and uniform bearing, inside the field.
    ``options={"demo": True}`` puts the ball straight ahead (the demonstrations' start).

    ## Episode End
    Terminates when the ball touches the dribbler (success). Truncated at 10 s. ``info`` holds
    ``success`` and ``time_s`` at every step, and ``end_reason`` (``success``, ``timeout``) and
    ``is_success`` (for Stable-Baselines3) at the last. Stepping after the end raises
    ``gymnasium.error.ResetNeeded``.

    ## Arguments
    ``gymnasium.make("SSL/GoToBall-v0", profile="default", render_mode=None)``:
    ``profile`` is the fidelity profile (``ideal``, ``default``, ``reality-gap``; design §3),
    ``render_mode`` ``None`` or ``"rgb_array"`` (the whole field), ``skill_params`` a
    ``SkillParams`` (time limit, spawn region). ``gymnasium.make_vec(id, n,
    vectorization_mode="vector_entry_point")`` gives an ``SSLVectorEnv``.

    ## Version History
    * v0: the paper's go-to-ball (§III-C-1); the initial version.
    """

    def __init__(self, profile: str = "default", render_mode: str | None = None, **kwargs):
        super().__init__(profile, render_mode, **kwargs)
        r = self.sim_params.robot
        self._scale = (r.max_speed_mps, r.max_speed_mps, r.max_omega_radps)
        self.action_space = spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = spaces.Box(*GO_TO_BALL_BOUNDS, dtype=np.float32)

    def _place(self, options: dict[str, Any]) -> None:
        place_robot_and_ball(self, bool(options.get("demo")))

    def _observe(self) -> np.ndarray:
        return np.array(go_to_ball_features(self.world.observe(), self.field), dtype=np.float32)

    def _act(self, a: list[float]):
        sx, sy, sw = self._scale
        self.world.command(a[0] * sx, a[1] * sy, a[2] * sw)
        self._world_step()
        x, y, heading, *_, bx, by, _, _ = self.world.state()
        dx, dy = bx - x, by - y
        bearing = math.atan2(
            -math.sin(heading) * dx + math.cos(heading) * dy,
            math.cos(heading) * dx + math.sin(heading) * dy,
        )
        reward = go_to_ball_distance_reward(math.hypot(dx, dy), bearing)
        if self.world.ball_touched_dribbler():
            return reward + self.skill.contact_reward, True, "success", None, True
        return reward, False, None, None, False

    # -- the same decision for many scenes of a BatchedWorld (SSLVectorEnv) -----------------
    # Bit for bit what _act and _observe compute one scene at a time: NumPy's cos and sin
    # round as math's do; its hypot, atan2 and exp do not, so those go through math.

    plays_on_batched_world = True
    harness_world = "batched"

    def batch_commands(self, a: np.ndarray) -> np.ndarray:
        """World commands (vx, vy, omega, dribble, kick) for clipped actions, one row each."""
        sx, sy, sw = self._scale
        out = np.zeros((len(a), 5))
        out[:, C.VX_MPS] = a[:, 0] * sx
        out[:, C.VY_MPS] = a[:, 1] * sy
        out[:, C.OMEGA_RADPS] = a[:, 2] * sw
        return out

    def batch_outcome(self, world, scenes: np.ndarray):
        """(reward, terminated, success) of the scenes just stepped."""
        s = world.state[scenes]
        x, y, heading = s[:, M.ROBOT_X], s[:, M.ROBOT_Y], s[:, M.HEADING]
        bx, by = s[:, M.BALL_X], s[:, M.BALL_Y]
        dx, dy = bx - x, by - y
        c, sn = np.cos(heading), np.sin(heading)
        fwd, side = c * dx + sn * dy, -sn * dx + c * dy
        distance = map(math.hypot, dx.tolist(), dy.tolist())
        bearing = map(math.atan2, side.tolist(), fwd.tolist())
        reward = np.array(list(map(go_to_ball_distance_reward, distance, bearing)))
        touched = world.ball_touched_dribbler()[scenes]
        reward[touched] += self.skill.contact_reward
        return reward, touched.copy(), touched.copy()

    def batch_observe(self, m: np.ndarray) -> np.ndarray:
        """Observations of measurement rows (``Measurement``'s fields)."""
        return float32_columns(batch_go_to_ball_features(m, self.field))


SPEC = SkillSpec(
    name="go-to-ball",
    env_id="SSL/GoToBall-v0",
    env=GoToBallEnv,
    observation=GoToBallObs,
    actions=("vx", "vy", "omega"),
    obs_scales=GO_TO_BALL_SCALES,
    demo_action=(1.0, 0.0, 0.0),  # paper §III-C: the demonstration action
    paper_rows=paper.PAPER_SKILLS["go-to-ball"].rows,
    real_robot=paper.PAPER_SKILLS["go-to-ball"].real_robot,
)
