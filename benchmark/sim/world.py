"""The pymunk model of an SSL field: one controlled robot, a ball and an optional static goalie.

Everything that moves is a dynamic pymunk body. The robot's low-level controller, the ball's
carpet friction and the dribbler are force-limited pymunk constraints, so the engine enforces
them at every 240 Hz substep in C while Python touches the bodies once per 60 Hz control step:

* robot: a pivot and a gear joint to a kinematic *control body* that moves at the commanded
  velocity; their maximum force is ``mass x acceleration limit`` (the Chipmunk "tank" pattern).
  The robot therefore accelerates no faster than its limits, and pushes (and bounces off) walls
  and the ball like a real body.
* ball: a pivot joint to the static body with maximum force ``mass x deceleration`` is a
  Coulomb friction that never reverses the ball. The deceleration follows the two-phase
  (slide, then roll) model, integrated exactly within each control step.
* dribbler: a pivot joint between the front face and the ball whose force is limited by the
  dribbler strength. A turn that needs more centripetal force than that loses the ball.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
import pymunk

from benchmark.sim import bodies, rules
from benchmark.sim import chipmunk as cp  # direct C calls on the hot path; see _fast_handles
from benchmark.sim.field import (
    BALL_TYPE,
    GOALIE_TYPE,
    ROBOT_TYPE,
    make_wall,
    wall_segments,
)
from benchmark.sim.messages import NOISE_BLOCK, STOP, Command, Measurement
from benchmark.sim.params import SimParams


class World:
    """One SSL field with a controlled robot, a ball and optionally a static goalie.

    Positions are metres, headings radians, velocities m/s and rad/s, all in the world frame
    (x along the field towards the attacked goal at x = +6 m). ``command`` takes the robot frame.
    ``step`` advances one control step of 1/60 s.
    """

    def __init__(
        self, params: SimParams, seed: int | None = 0, rng: np.random.Generator | None = None
    ):
        self.params = params
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        f = params.fidelity
        self._noisy = (
            max(f.robot_position_sigma_m, f.ball_position_sigma_m, f.heading_sigma_rad) > 0
        )
        self._dt_s = params.timing.control_dt_s
        self._substeps = params.timing.substeps
        self._goal_zone_x, self._goal_zone_y = rules.goal_zone(params)
        self.reset()

    # -- construction -------------------------------------------------------------------------

    def _build_space(self) -> None:
        p = self.params
        space = self.space = bodies.new_space(p)
        self._add_walls()
        self.robot, shape = bodies.robot(p)
        self.control = bodies.control_body()
        self._drive, self._turn = bodies.drive_joints(self.control, self.robot, p)
        space.add(self.robot, shape, self.control, self._drive, self._turn)
        self.ball, ball_shape = bodies.ball(p)
        self._carpet = bodies.carpet_joint(space.static_body, self.ball)
        space.add(self.ball, ball_shape, self._carpet)
        self._dribbler = bodies.dribbler_joint(self.robot, self.ball, p)
        self._held = False

        self.goalie: pymunk.Body | None = None
        self._goalie_shape: pymunk.Poly | None = None
        space.on_collision(BALL_TYPE, GOALIE_TYPE, begin=self._on_goalie_touch)
        space.on_collision(BALL_TYPE, ROBOT_TYPE, begin=self._on_robot_touch)

    def _fast_handles(self) -> None:
        """Raw Chipmunk handles for the per-step work.

        pymunk's Python wrappers (attribute hooks, ``Space.step``'s deferred add/remove
        bookkeeping) cost more than the physics itself at this scene size. The control step never
        adds or removes anything while the engine runs, so it may call Chipmunk directly; all
        other code goes through pymunk's public API.
        """
        self._space_ptr = cp.handle(self.space)
        self._robot_ptr = cp.handle(self.robot)
        self._ball_ptr = cp.handle(self.ball)
        self._control_ptr = cp.handle(self.control)
        self._drive_ptr = cp.handle(self._drive)
        self._carpet_ptr = cp.handle(self._carpet)
        self._dribbler_ptr = cp.handle(self._dribbler)

    def _add_walls(self) -> None:
        for a, b in wall_segments(self.params.field):
            self.space.add(make_wall(self.space.static_body, a, b, self.params))

    def _on_goalie_touch(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self.ball_touched_goalie = True

    def _on_robot_touch(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        # A fast robot can touch the ball and push it away between two control steps.
        rp, bp = cp.body_position(self._robot_ptr), cp.body_position(self._ball_ptr)
        if self._on_dribbler(rp.x, rp.y, cp.body_angle(self._robot_ptr), bp.x, bp.y):
            self.dribbler_touched = True

    # -- placing things -----------------------------------------------------------------------

    def reset(self) -> None:
        """Robot at the centre facing +x, ball at rest 1 m ahead, no goalie, clock at 0.

        The pymunk space is built anew: cached contacts and shape ids of an earlier episode
        would otherwise warm-start the solver and make an episode depend on its predecessors.
        """
        self._build_space()
        self._fast_handles()
        self._steps = 0
        self._noise: list[list[float]] = []
        self._noise_row = 0
        self._pending = STOP
        self._applied = STOP
        self._queue: deque[Command] = deque([STOP] * self.params.fidelity.latency_steps)
        self.kicked = False
        self.kick_velocity = (0.0, 0.0)
        self.dribbler_touched = False
        self.ball_touched_goalie = False
        self.goal_crossing_y: float | None = None
        self.place_robot(0.0, 0.0, 0.0)
        self.place_ball(1.0, 0.0)

    def place_robot(self, x: float, y: float, heading: float) -> None:
        for body in (self.robot, self.control):
            body.position = (x, y)
            body.angle = heading
            body.velocity = (0.0, 0.0)
            body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.robot)
        self._read_state()

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        self._hold(False)
        self.ball.position = (x, y)
        self.ball.velocity = (vx, vy)
        self.ball.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.ball)
        self._launch(math.hypot(vx, vy))
        self._read_state()

    def place_ball_on_dribbler(self) -> None:
        """Put the ball at rest against the middle of the robot's front face."""
        x, y, heading = self.robot_pose()
        d = self.params.robot.front_m + self.params.ball.radius_m
        self.place_ball(x + d * math.cos(heading), y + d * math.sin(heading))

    def place_goalie(self, y: float = 0.0, moving: bool = False) -> None:
        """A goalie of the robot's shape, centred at ``y`` m on the +x goal line, facing the
        field: static, or (``moving``) a kinematic body that ``move_goalie`` drives along the
        line. Whoever moves it is the task's: the world only carries out the velocity."""
        self.remove_goalie()
        self.goalie, shape = bodies.goalie(self.params, y, moving)
        self._goalie_shape = shape
        self.space.add(self.goalie, shape)

    def move_goalie(self, vy_mps: float) -> None:
        """The moving goalie's velocity along its line (m/s), in force until the next call."""
        if self.goalie is None or self.goalie.body_type != pymunk.Body.KINEMATIC:
            raise ValueError("move_goalie needs a goalie placed with moving=True")
        if not math.isfinite(vy_mps):
            raise ValueError(f"goalie velocity must be finite, got {vy_mps}")
        self.goalie.velocity = (0.0, float(vy_mps))

    def goalie_state(self) -> tuple[float, float, float]:
        """The goalie's (x, y, vy), true values; NaN without a goalie."""
        if self.goalie is None:
            return math.nan, math.nan, math.nan
        (x, y), vy = self.goalie.position, self.goalie.velocity.y
        return x, y, vy

    def remove_goalie(self) -> None:
        if self.goalie is not None:
            self.space.remove(self.goalie, self._goalie_shape)
            self.goalie = None
            self._goalie_shape = None

    # -- commanding and stepping --------------------------------------------------------------

    def command(
        self, vx: float, vy: float, omega: float, dribble: float = 0.0, kick_speed: float = 0.0
    ) -> None:
        """Send a command in the robot frame (m/s, m/s, rad/s, dribbler strength 0..1, m/s).

        It reaches the robot after the profile's latency and stays in force until the next
        command; a kick fires once, at the first step it is in force with the ball on the kicker.
        """
        if not (
            math.isfinite(vx)
            and math.isfinite(vy)
            and math.isfinite(omega)
            and math.isfinite(kick_speed)
        ):
            raise ValueError(f"command must be finite, got {(vx, vy, omega, dribble, kick_speed)}")
        if not 0.0 <= dribble <= 1.0:  # also rejects NaN
            raise ValueError(f"dribble strength must lie in [0, 1], got {dribble}")
        if kick_speed < 0.0:
            raise ValueError(f"kick speed must be >= 0 m/s, got {kick_speed}")
        self._pending = Command(
            float(vx), float(vy), float(omega), float(dribble), float(kick_speed)
        )

    def step(self) -> None:
        """Advance one control step (1/60 s): deliver the command, then the physics substeps
        (4, or more for a fast ball near a goal)."""
        cmd = self._deliver()
        state = self._state
        x, y, heading, vx, vy, omega, bx, by, bvx, bvy = state
        # The firmware turns the robot-frame command into the world frame at mid-step heading.
        tvx, tvy, w, braking = rules.firmware_target(
            self.params.robot,
            self._dt_s,
            (cmd.vx_mps, cmd.vy_mps, cmd.omega_radps),
            heading,
            omega,
            vx * vx + vy * vy,
        )
        cp.set_max_force(self._drive_ptr, rules.drive_force(self.params.robot, braking))
        cp.set_body_velocity(self._control_ptr, (tvx, tvy))
        cp.set_body_angular_velocity(self._control_ptr, w)

        on_dribbler = self._ball_on_dribbler
        self.kicked = False
        self.dribbler_touched = False
        if cmd.kick_speed_mps > 0.0 and on_dribbler:
            self._kick(cmd.kick_speed_mps, state)
            bvx, bvy = self.kick_velocity
        else:
            self._hold(on_dribbler and cmd.dribble > 0.0, cmd.dribble)

        ball_speed = math.hypot(bvx, bvy)
        self._set_carpet_friction(ball_speed)
        substeps = self._substeps
        if abs(bx) > self._goal_zone_x and abs(by) < self._goal_zone_y:
            substeps = rules.substeps(self.params.timing, ball_speed)
        space, dt = self._space_ptr, self._dt_s / substeps
        for _ in range(substeps):
            cp.step_space(space, dt)
        self._steps += 1
        self._read_state()
        if self.goal_crossing_y is None:
            line = self.params.field.half_length_m
            self.goal_crossing_y = rules.goal_line_crossing(line, (bx, by), self._state[6:8])

    def _deliver(self) -> Command:
        """The command that reaches the robot this step, after latency and radio loss."""
        pending = self._pending
        if pending.kick_speed_mps > 0.0:  # a kick is sent once; the rest of the command stays
            self._pending = pending._replace(kick_speed_mps=0.0)
        if self._queue:
            self._queue.append(pending)
            pending = self._queue.popleft()
        if rules.command_lost(self.rng, self.params.fidelity.command_loss_prob):
            pending = self._applied._replace(kick_speed_mps=0.0)
        self._applied = pending
        return pending

    def _kick(self, kick_speed: float, state: tuple[float, ...]) -> None:
        kvx, kvy = rules.kick_velocity(
            self.params.kicker, self.rng, kick_speed, state[:6], state[6:8]
        )
        self._hold(False)
        self.ball.velocity = (kvx, kvy)
        self._launch(math.hypot(kvx, kvy))
        self.kicked = True
        self.kick_velocity = (kvx, kvy)

    def _hold(self, hold: bool, strength: float = 0.0) -> None:
        if hold:
            cp.set_max_force(
                self._dribbler_ptr,
                strength * self.params.dribbler.max_accel_mps2 * self.params.ball.mass_kg,
            )
            if not self._held:
                self.space.add(self._dribbler)
                self._held = True
        elif self._held:
            self.space.remove(self._dribbler)
            self._held = False

    def _launch(self, speed_mps: float) -> None:
        """A kick or a placement starts a new sliding phase."""
        self._sliding = speed_mps > 0.0
        self._roll_below_mps = rules.roll_below(self.params.ball, speed_mps)

    def _set_carpet_friction(self, speed_mps: float) -> None:
        b = self.params.ball
        decel, self._sliding = rules.carpet_deceleration(
            b, self._dt_s, speed_mps, self._sliding, self._roll_below_mps
        )
        cp.set_max_force(self._carpet_ptr, b.mass_kg * decel)

    # -- reading the state --------------------------------------------------------------------

    def _read_state(self) -> None:
        r, b = self._robot_ptr, self._ball_ptr
        rp, rv = cp.body_position(r), cp.body_velocity(r)
        bp, bv = cp.body_position(b), cp.body_velocity(b)
        heading = cp.body_angle(r)
        self._state = (
            rp.x,
            rp.y,
            heading,
            rv.x,
            rv.y,
            cp.body_angular_velocity(r),
            bp.x,
            bp.y,
            bv.x,
            bv.y,
        )
        self._ball_on_dribbler = self._on_dribbler(rp.x, rp.y, heading, bp.x, bp.y)

    def _on_dribbler(self, x, y, heading, bx, by) -> bool:
        return rules.ball_on_dribbler(self.params, x, y, heading, bx, by)

    @property
    def time_s(self) -> float:
        return self._steps * self._dt_s

    @property
    def steps(self) -> int:
        return self._steps

    def robot_pose(self) -> tuple[float, float, float]:
        return self._state[0], self._state[1], self._state[2]

    def robot_velocity(self) -> tuple[float, float, float]:
        return self._state[3], self._state[4], self._state[5]

    def ball_position(self) -> tuple[float, float]:
        return self._state[6], self._state[7]

    def ball_velocity(self) -> tuple[float, float]:
        return self._state[8], self._state[9]

    def ball_on_dribbler(self) -> bool:
        """True when the ball touches the front face within the dribbler's width."""
        return self._ball_on_dribbler

    def ball_touched_dribbler(self) -> bool:
        """True when the ball is on the dribbler now or touched it during the last step."""
        return self._ball_on_dribbler or self.dribbler_touched

    def state(self) -> tuple[float, ...]:
        """(robot x, y, heading, vx, vy, omega, ball x, y, vx, vy), true values."""
        return self._state

    def observe(self) -> Measurement:
        """A vision frame: poses with the profile's Gaussian noise; velocities as estimated."""
        s = self._state
        f = self.params.fidelity
        if not self._noisy:
            return Measurement(*s)
        if self._noise_row >= len(self._noise):
            # Drawing the noise in blocks is 5x cheaper than per frame, and just as reproducible.
            self._noise = self.rng.standard_normal((NOISE_BLOCK, 5)).tolist()
            self._noise_row = 0
        n = self._noise[self._noise_row]
        self._noise_row += 1
        rs, hs, bs = f.robot_position_sigma_m, f.heading_sigma_rad, f.ball_position_sigma_m
        return Measurement(
            s[0] + rs * n[0],
            s[1] + rs * n[1],
            s[2] + hs * n[2],
            s[3],
            s[4],
            s[5],
            s[6] + bs * n[3],
            s[7] + bs * n[4],
            s[8],
            s[9],
        )
