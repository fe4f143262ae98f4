"""``SSL/ShootMovingGoalie-v0``: score past a goalie that moves (ours; the paper's open
question, §IV-B and §V)."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmark.core.config import bounded, check_ranges
from benchmark.core.errors import BadInput
from benchmark.sim.messages import GoalieCol as G
from benchmark.sim.messages import MeasurementCol as M
from benchmark.skills.observations import SHOOT_GOALIE_SCALES, ShootGoalieObs, float32_columns
from benchmark.skills.shoot_goalie import ShootGoalieEnv
from benchmark.skills.shooting import ShotDecisions
from benchmark.skills.spec import SkillSpec

BEHAVIOURS = ("placed", "reactive")


@dataclass(frozen=True)
class MovingGoalieParams:
    """How the goalie of shoot-moving-goalie moves (ours; the paper's goalie is static). Its
    speed and acceleration are an SSL robot's, from ``SimParams.robot``."""

    behaviour: str = bounded("reactive", choices=BEHAVIOURS)
    """placed: its y is drawn uniformly over its range at reset, then it stands still (a goalie
    the shooter cannot predict from the start); reactive: it starts at the goal's centre and
    each control step moves toward where the attacker's heading line (after a kick, the ball's
    path) meets the goal line, as it saw them ``reaction_delay_s`` ago"""
    reaction_delay_s: float = bounded(0.05, ge=0.0)
    """what it sees is this old, on top of the profile's command latency (ours: three 60 Hz
    frames, a vision frame and its processing, about what an SSL team's AI takes)"""
    range_m: float = bounded(0.51, ge=0.0)
    """its centre stays within +-this of the goal's centre: 0.6 m (half the mouth) less its
    0.09 m radius, so that it covers the corners without leaving the mouth"""
    kicked_speed_mps: float = bounded(1.0, gt=0.0)
    """a ball seen moving toward the goal faster than this has been kicked: the goalie follows
    its path instead of the attacker's heading (ours: a held ball moves at most at the robot's
    turning speed times its 0.09 m reach, well below this)"""


class ShootMovingGoalieEnv(ShootGoalieEnv):
    """Shoot past a goalie that moves along its goal line (ours; not in the paper).

    ## Description
    Shoot-goalie's task, observation, action, reward and success test, with a goalie that moves:
    a kinematic SSL robot on the +x goal line, facing the field, limited by an SSL robot's top
    speed and acceleration (``SimParams.robot``). Its behaviour (``MovingGoalieParams``):
    ``placed`` (a random spot, then still) or ``reactive`` (it moves toward where the attacker
    aims, and after a kick toward where the ball will cross, seeing both through the profile's
    vision noise, its reaction delay and the profile's latency).

    ## Action Space
    As ``SSL/ShootGoalie-v0``: ``Box(-1, 1, (2,))``, (omega, kick).

    ## Observation Space
    As ``SSL/ShootGoalie-v0`` (16 values, ``ShootGoalieObs``): the goalie's centre and edges
    are where the attacker sees it now (its position with the profile's robot-position noise).

    ## Rewards
    As ``SSL/ShootGoalie-v0``: +1 on success, -1 on failure, 0 otherwise.

    ## Starting State
    Attacker at rest at x in [0, 4.5] m, y in [-3, 3] m, heading straight at the goalie, ball
    on the dribbler. The goalie starts at the goal's centre (reactive) or at y uniform in
    [-0.51, 0.51] m (placed), at rest.

    ## Episode End
    As ``SSL/ShootGoalie-v0``; the clearance from the goalie is measured from where it stands
    when the ball crosses the line.

    ## Arguments
    ``gymnasium.make("SSL/ShootMovingGoalie-v0", profile="default", goalie="reactive")``;
    ``goalie`` is ``MovingGoalieParams.behaviour``, ``goalie_params`` a whole
    ``MovingGoalieParams``.

    ## Version History
    * v0: the initial version (ours).
    """

    plays_on_batched_world = True
    moving_goalie = True  # its BatchedWorld gives each scene a goalie of its own
    harness_world = "batched"

    def __init__(
        self,
        profile: str = "default",
        render_mode: str | None = None,
        goalie: str | None = None,
        goalie_params: MovingGoalieParams | None = None,
        **kwargs,
    ):
        super().__init__(profile, render_mode, **kwargs)
        params = goalie_params or MovingGoalieParams()
        check_ranges(params, "goalie_params")
        if goalie is not None:
            if goalie not in BEHAVIOURS:  # named as the caller wrote it, not as a flag
                raise BadInput(f"goalie must be one of {', '.join(BEHAVIOURS)}, got {goalie!r}")
            params = MovingGoalieParams(**{**params.__dict__, "behaviour": goalie})
        self.goalie_params = params
        dt = self.sim_params.timing.control_dt_s
        self._delay_steps = round(params.reaction_delay_s / dt)
        self._delay_steps += self.sim_params.fidelity.latency_steps
        self._seen: deque[tuple[float, ...]] = deque()
        self._start_y = 0.0
        self._seen_y = 0.0

    # -- the goalie's place and view ------------------------------------------------------------

    def _goalie_y_now(self) -> float:
        y = self.world.goalie_state()[1]  # NaN before the first reset places it
        return self._start_y if math.isnan(y) else y

    def _goalie_y_seen(self) -> float:
        return self._seen_y

    def _place(self, options: dict[str, Any]) -> None:
        k = self.skill
        x = self._uniform(*k.shooter_x_m)
        y = self._uniform(*k.shooter_y_m)
        reach = self.goalie_params.range_m
        self._start_y = (
            self._uniform(-reach, reach) if self.goalie_params.behaviour == "placed" else 0.0
        )
        self.world.place_goalie(self._start_y, moving=True)
        self.world.place_robot(x, y, self._start_heading(x, y, options))
        self.world.place_ball_on_dribbler()
        self._seen.clear()
        self._look()

    def _look(self) -> None:
        """The goalie's and the attacker's views of this moment, each with the profile's
        vision noise (the goalie's lands in its delay line)."""
        f = self.sim_params.fidelity
        rng = self.np_random
        s = self.world.state()
        rs, hs, bs = f.robot_position_sigma_m, f.heading_sigma_rad, f.ball_position_sigma_m
        noisy = rs > 0 or hs > 0 or bs > 0
        n = rng.standard_normal(6).tolist() if noisy else [0.0] * 6
        self._seen.append(
            (s[0] + rs * n[0], s[1] + rs * n[1], s[2] + hs * n[2])
            + (s[6] + bs * n[3], s[7] + bs * n[4], s[8], s[9])
        )
        self._seen_y = self.world.goalie_state()[1] + rs * n[5]

    def _target_y(self) -> float:
        """Where the reactive goalie heads: the crossing of the ball's path if it saw a kick,
        else of the attacker's heading line, else the centre; within its range."""
        rx, ry, heading, bx, by, bvx, bvy = self._seen[0]
        gx = self.field.half_length_m
        if bvx > 0.0 and math.hypot(bvx, bvy) > self.goalie_params.kicked_speed_mps:
            y = by + bvy / bvx * (gx - bx)
        elif math.cos(heading) > 0.0:
            y = ry + math.tan(heading) * (gx - rx)
        else:
            y = 0.0
        return max(-self.goalie_params.range_m, min(self.goalie_params.range_m, y))

    def _world_step(self) -> None:
        self._move_goalie()
        super()._world_step()
        self._watch()

    def _move_goalie(self) -> None:
        """Before a world step: the reactive goalie's velocity for it."""
        if self.goalie_params.behaviour == "reactive":
            self.world.move_goalie(self._goalie_velocity())

    def _watch(self) -> None:
        """After a world step: the oldest view leaves the delay line, this moment's joins."""
        if len(self._seen) > self._delay_steps:
            self._seen.popleft()
        self._look()

    def _goalie_velocity(self) -> float:
        """The next step's velocity: toward the target, as fast as it can still stop there in
        whole steps of its braking (sqrt(2 a d) less one step's change, and no more than the
        distance in one step), within the robot's top speed and acceleration."""
        r, dt = self.sim_params.robot, self.sim_params.timing.control_dt_s
        _, y, vy = self.world.goalie_state()
        error = self._target_y() - y
        step = r.max_accel_mps2 * dt
        stoppable = max(0.0, math.sqrt(2 * r.max_accel_mps2 * abs(error)) - step)
        wanted = math.copysign(min(r.max_speed_mps, stoppable, abs(error) / dt), error)
        return vy + max(-step, min(step, wanted - vy))

    def batch_decisions(self, world, envs: list) -> MovingGoalieDecisions:
        return MovingGoalieDecisions(envs, world)


class MovingGoalieDecisions(ShotDecisions):
    """``ShotDecisions`` with a goalie of each scene's own: ``ShootMovingGoalieEnv``'s goalie
    over arrays. Before each world step the reactive goalies take their velocities
    (``_goalie_velocity``), after it each goalie's view of the moment joins its delay line
    (``_watch``), its noise drawn from the scene's generator where its environment draws it;
    the clearance and the observations read each scene's goalie. Each scene starts from its
    environment's reset (its first view), and the arithmetic is the environment's, operation
    for operation (math's hypot, cos and tan per element, where NumPy's could round
    differently)."""

    def __init__(self, envs: list, world):
        super().__init__(envs[0], world)
        env = self.env
        self.envs = envs
        self._reactive = env.goalie_params.behaviour == "reactive"
        self._delay = env._delay_steps
        # each scene's views (the attacker's x, y, heading, the ball's x, y, vx, vy) in a ring:
        # view t in slot t mod (delay + 1), the goalie acting on the oldest it still holds
        self.seen = np.zeros((world.n, self._delay + 1, 7))
        self.views = np.zeros(world.n, dtype=np.int64)  # views taken since the reset
        self.seen_y = np.zeros(world.n)  # where the attacker sees the goalie (m)

    def start(self, scene: int) -> None:
        super().start(scene)
        env = self.envs[scene]
        self.seen[scene, 0] = env._seen[-1]  # its reset's one view
        self.views[scene] = 1
        self.seen_y[scene] = env._seen_y

    def before_step(self, scenes: np.ndarray) -> None:
        if not self._reactive:
            return
        env, w = self.env, self.world
        r, dt = env.sim_params.robot, env.sim_params.timing.control_dt_s
        goalie = w.goalie_states(scenes)
        y, vy = goalie[:, G.Y_M], goalie[:, G.VY_MPS]
        error = self._target_y(scenes) - y
        step = r.max_accel_mps2 * dt
        stoppable = np.maximum(0.0, np.sqrt(2 * r.max_accel_mps2 * np.abs(error)) - step)
        fastest = np.minimum(np.minimum(r.max_speed_mps, stoppable), np.abs(error) / dt)
        wanted = np.copysign(fastest, error)
        w.move_goalie(scenes, vy + np.maximum(-step, np.minimum(step, wanted - vy)))

    def _target_y(self, scenes: np.ndarray) -> np.ndarray:
        """``ShootMovingGoalieEnv._target_y`` of each scene's oldest view."""
        env = self.env
        oldest = (np.maximum(self.views[scenes] - 1 - self._delay, 0)) % (self._delay + 1)
        rx, ry, heading, bx, by, bvx, bvy = self.seen[scenes, oldest].T
        gx, fast = env.field.half_length_m, env.goalie_params.kicked_speed_mps
        toward = (bvx > 0.0).nonzero()[0]
        kicked = np.zeros(len(scenes), dtype=bool)
        kicked[toward] = [
            math.hypot(u, v) > fast
            for u, v in zip(bvx[toward].tolist(), bvy[toward].tolist(), strict=True)
        ]
        facing = (np.array(list(map(math.cos, heading.tolist()))) > 0.0) & ~kicked
        y = np.zeros(len(scenes))
        k, f = kicked.nonzero()[0], facing.nonzero()[0]
        y[k] = by[k] + bvy[k] / bvx[k] * (gx - bx[k])
        tan = np.array(list(map(math.tan, heading[f].tolist())))
        y[f] = ry[f] + tan * (gx - rx[f])
        reach = env.goalie_params.range_m
        return np.maximum(-reach, np.minimum(reach, y))

    def after_step(self, scenes: np.ndarray):
        self._watch(scenes)
        return super().after_step(scenes)

    def _watch(self, scenes: np.ndarray) -> None:
        """``ShootMovingGoalieEnv._look`` after a world step, for ``scenes``."""
        w, f = self.world, self.env.sim_params.fidelity
        rs, hs, bs = f.robot_position_sigma_m, f.heading_sigma_rad, f.ball_position_sigma_m
        if rs > 0 or hs > 0 or bs > 0:  # six normals in _look's order: robot x, y, heading,
            # ball x, y, then the goalie's y
            n = np.array([w.rngs[k].standard_normal(6) for k in scenes.tolist()])
        else:
            n = np.zeros((len(scenes), 6))
        s = w.state[scenes]
        views = np.column_stack(
            [
                s[:, M.ROBOT_X] + rs * n[:, 0],
                s[:, M.ROBOT_Y] + rs * n[:, 1],
                s[:, M.HEADING] + hs * n[:, 2],
                s[:, M.BALL_X] + bs * n[:, 3],
                s[:, M.BALL_Y] + bs * n[:, 4],
                s[:, M.BALL_VX],
                s[:, M.BALL_VY],
            ]
        )
        self.seen[scenes, self.views[scenes] % (self._delay + 1)] = views
        self.views[scenes] += 1
        self.seen_y[scenes] = w.goalie_states(scenes)[:, G.Y_M] + rs * n[:, 5]

    def goal_reason(self, scene: int, crossing_y: float) -> str:
        return self.envs[scene]._goal_reason(crossing_y)

    def observe(self, scenes: np.ndarray) -> np.ndarray:
        m, env = self.world.observe(scenes), self.env
        seen = self.seen_y[scenes]
        return float32_columns(env.batch_goal_features(m) + env.batch_goalie_features(m, seen))


SPEC = SkillSpec(
    name="shoot-moving-goalie",
    env_id="SSL/ShootMovingGoalie-v0",
    env=ShootMovingGoalieEnv,
    observation=ShootGoalieObs,
    actions=("omega", "kick"),
    obs_scales=SHOOT_GOALIE_SCALES,
    demo_action=None,  # as shoot-goalie
)
