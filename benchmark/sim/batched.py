"""Many SSL scenes stepped together and read in bulk (design §7).

``World`` builds one space per episode and touches its bodies one Python call at a time; at this
scene size Python, not the physics, sets its speed. ``BatchedWorld`` holds N copies of the scene
and does each control step's work as NumPy arithmetic over the scenes that step: commands,
latency queues, the drive and carpet forces and the reads (one ``pymunk.batch`` get per space);
the commanded velocities are set on each scene's control body, as ``World`` sets its own.

Two layouts (``scenes_per_space``). **One scene per space** is exact: the space holds the walls
(and goalie) and the scene's bodies, added in ``World``'s order with a ``World``'s shape hash
ids, so Chipmunk's spatial index, contact hashes and solver order are its ``World``'s, and the
scene's states equal the same seed's in its own ``World`` bit for bit (the harness's layout:
``benchmark.skills.rollout``; 6,000 protocol episodes, record for record). A space that no active
scene is in does not step, so a scene can wait for others exactly (``step``).

**Shared spaces** (the default, ``SCENES_PER_SPACE``) step faster: one ``cpSpaceStep`` for
several scenes, which lie on top of each other at the field's own coordinates, kept apart by
collision filters (scene k of a space collides with its own shapes and the space's one set of
walls and goalie; a filter has 32 bits, one for the walls: at most 31 scenes per space). Nothing
is shifted, so no rounding differs from a ``World`` at the origin. Two rules keep a scene's
numbers independent of its space-mates, both found by measurement (``tests/test_batched.py``):

* Chipmunk solves a body's joints in the space's order, and removes a joint by moving the
  space's last one into the gap, which can put one scene's dribbler before its drive. A
  scene's drive, turn and carpet joints act on different bodies or axes and commute; its
  dribbler must come after them, as in ``World``, and is moved back to the end when a
  removal put it before them (``_remove_joints``).
* One ``Space.step`` serves every scene of a space, but a fast ball near a goal needs finer
  substeps (``TimingParams.goal_zone_*``, which keep the 2 cm posts from being tunnelled
  through). Such a scene moves into a space of its own for the rest of its episode
  (``_move_out``), carrying its bodies, joints and contacts (cached impulses) as they are.

So an episode depends on its seed only at any layout, and in shared spaces it equals its
``World``'s but, rarely, after a move: the scene's shapes then sit in a fresh spatial index,
which can find two simultaneous contacts in the other order than the ``World``'s index (with
its own history) did, and Chipmunk's solver is order-dependent (measured: 1 of 6,000 protocol
episodes, docs/performance.md, "The batched world").

Each scene is reset in place with new bodies, shapes and joints (a reused body would carry its
last solve's bias velocity into its next step; no cached contact or impulse of an earlier
episode warm-starts the next).

A **moving goalie** (``moving_goalie``, one scene per space only) is a kinematic body of each
scene's own, placed after the scene's robot and ball as ``World.place_goalie`` places it (so its
shape takes a ``World``'s hash id and its body comes after theirs) and driven by
``move_goalie``; whoever decides its velocity is the task's, as with ``World``.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from benchmark.sim import bodies, rules
from benchmark.sim import chipmunk as cp
from benchmark.sim.field import (
    BALL_TYPE,
    GOALIE_TYPE,
    ROBOT_TYPE,
    make_wall,
    wall_segments,
)
from benchmark.sim.messages import NOISE_BLOCK, Measurement
from benchmark.sim.params import SimParams

MAX_SCENES_PER_SPACE = 31  # a shape filter's 32 category bits: one per scene, one for walls
# ours: records are the same at any value (a scene that needs finer substeps moves out); of 4,
# 16 and 31 a space, 4 ran the hand-coded cells fastest (bench notes in docs/performance.md:
# fuller spaces pay for more overlapping boxes in the broadphase)
SCENES_PER_SPACE = 4
_WALL_BIT = 1 << MAX_SCENES_PER_SPACE
_ALL_BITS = (1 << 32) - 1


def _hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``math.hypot`` element by element: NumPy's rounds differently, and World uses math's."""
    return np.array(list(map(math.hypot, x.tolist(), y.tolist())))


class BatchedWorld:
    """N independent SSL scenes (one robot, a ball, optionally a static or a moving goalie each).

    Arrays are indexed by scene; positions are metres in the field frame (as ``World``'s),
    headings radians, velocities m/s and rad/s. ``command`` takes robot-frame arrays, ``step``
    advances every scene one control step of 1/60 s. ``rngs[i]`` is scene i's generator (vision
    noise, lost commands, kick noise), drawn in the order ``World`` draws.
    """

    def __init__(
        self,
        params: SimParams,
        n_scenes: int,
        goalie: bool = False,
        scenes_per_space: int | None = None,
        moving_goalie: bool = False,
    ):
        if n_scenes < 1:
            raise ValueError(f"n_scenes must be >= 1, got {n_scenes}")
        if scenes_per_space is None:
            scenes_per_space = SCENES_PER_SPACE
        if not 1 <= scenes_per_space <= MAX_SCENES_PER_SPACE:
            raise ValueError(f"scenes_per_space must lie in [1, {MAX_SCENES_PER_SPACE}]")
        if moving_goalie and (goalie or scenes_per_space != 1):
            # a scene that moved out would have to carry its goalie and its contacts with it
            raise ValueError("a moving goalie needs one scene per space, and no static goalie")
        self.scenes_per_space = per = scenes_per_space
        self.params = params
        self.n = n = n_scenes
        self.goalie = goalie
        self.moving_goalie = moving_goalie
        f, t = params.fidelity, params.timing
        self._noisy = (
            max(f.robot_position_sigma_m, f.ball_position_sigma_m, f.heading_sigma_rad) > 0
        )
        self._dt_s = t.control_dt_s
        self._goal_zone_x, self._goal_zone_y = rules.goal_zone(params)
        self.rngs = [np.random.default_rng(i) for i in range(n)]
        self._every_scene = np.arange(n)

        self.spaces: list[pymunk.Space] = []
        self._statics: list[list[pymunk.Shape]] = []  # each space's walls (and goalie)
        # A World adds its robot and ball after its walls, its goalie after them: the hash ids
        # a lone scene's shapes take (and its space's goalie)
        self._world_first_id = len(wall_segments(params.field))
        self._filters: list[pymunk.ShapeFilter] = []
        self._scene_of_shape: dict[pymunk.Shape, int] = {}
        self.robots: list = [None] * n
        self.controls: list = [None] * n
        self.balls: list = [None] * n
        self._goalies: list = [None] * n  # each scene's moving goalie (body, shape), once placed
        self._goalie_ptrs: list = [None] * n  # its body's Chipmunk handle
        for first in range(0, n, per):
            for k in range(min(per, n - first)):
                self._filters.append(
                    pymunk.ShapeFilter(categories=1 << k, mask=(1 << k) | _WALL_BIT)
                )
            self.spaces.append(self._new_space())
        self._space_of = np.arange(n) // per
        self._home = self._space_of.copy()
        self._joint_order: list[list] = [[] for _ in self.spaces]  # each space's, as Chipmunk's
        self._robot_shapes: list = [None] * n
        self._ball_shapes: list = [None] * n
        self._joints: list[tuple[pymunk.Constraint, ...]] = [()] * n
        self._dribblers: list[pymunk.PivotJoint | None] = [None] * n
        self._holding = np.zeros(n, dtype=bool)  # whether scene i's dribbler joint is in its space
        self._robot_ptrs: list = [None] * n
        self._control_ptrs: list = [None] * n
        self._ball_ptrs: list = [None] * n
        self._drive_ptrs: list = [None] * n
        self._carpet_ptrs: list = [None] * n
        self._dribbler_ptrs: list = [None] * n
        for i in range(n):
            self._build_scene(i)

        self._stride, self._cols = cp.body_columns()
        self._robot_row = np.zeros(n, dtype=np.intp)
        self._control_row = np.zeros(n, dtype=np.intp)
        self._ball_row = np.zeros(n, dtype=np.intp)
        self._goalie_row = np.zeros(n, dtype=np.intp)
        self._state_rows = np.zeros((n, 10), dtype=np.intp)

        latency = f.latency_steps
        self._latency = latency
        self._queue = np.zeros((n, latency, 5))  # per scene a ring of commands on their way
        self._head = np.zeros(n, dtype=np.intp)  # per scene its ring's oldest entry
        self._pending = np.zeros((n, 5))
        self._applied = np.zeros((n, 5))
        self._braking = np.zeros(n, dtype=bool)
        self._carpet_decel = np.full(n, -1.0)
        self._held_strength = np.zeros(n)
        self._sliding = np.zeros(n, dtype=bool)
        self._roll_below_mps = np.zeros(n)
        self._noise = np.zeros((n, NOISE_BLOCK, 5))
        self._noise_row = np.full(n, NOISE_BLOCK)
        self.steps = np.zeros(n, dtype=np.int64)
        self.kicked = np.zeros(n, dtype=bool)
        self.kick_velocity = np.zeros((n, 2))
        self.dribbler_touched = np.zeros(n, dtype=bool)
        self.ball_touched_goalie = np.zeros(n, dtype=bool)
        self.goal_crossing_y = np.full(n, math.nan)
        self.state = np.zeros((n, 10))
        """(robot x, y, heading, vx, vy, omega, ball x, y, vx, vy) per scene, true values"""
        self.on_dribbler = np.zeros(n, dtype=bool)
        # state[:, k] = bodies[state_rows[:, k], state_cols[k]]: one gather for the state
        c = self._cols
        self._state_cols = np.array(
            [c["pos"], c["pos"] + 1, c["angle"], c["vel"], c["vel"] + 1, c["omega"]]
            + [c["pos"], c["pos"] + 1, c["vel"], c["vel"] + 1]
        )
        self._layout_io()
        self._read_state()
        for i in range(n):
            self._start_scene(i)

    def _new_space(self) -> pymunk.Space:
        """A space with the field's walls (and goalie) and the touch callbacks."""
        p = self.params
        space = bodies.new_space(p)
        walls = pymunk.ShapeFilter(categories=_WALL_BIT, mask=_ALL_BITS)
        statics = []  # in the same order (and so with the same hash ids) in every space
        for a, c in wall_segments(p.field):
            wall = make_wall(space.static_body, a, c, p)
            wall.filter = walls
            space.add(wall)
            statics.append(wall)
        if self.goalie:
            if self.scenes_per_space == 1:
                cp.set_shape_id_counter(cp.handle(space), self._world_first_id + 2)
            keeper, shape = bodies.goalie(p)
            shape.filter = walls
            space.add(keeper, shape)
            statics.append(shape)
        self._statics.append(statics)
        space.on_collision(BALL_TYPE, GOALIE_TYPE, begin=self._on_goalie_touch)
        space.on_collision(BALL_TYPE, ROBOT_TYPE, begin=self._on_robot_touch)
        return space

    def _layout_io(self) -> None:
        """Row blocks in one body buffer: each home space's and, after them, each scene's own
        space's (``_move_out``), sized for the most bodies the space can hold, so that a move
        changes the rows of the two spaces it touches only."""
        home_spaces = len(self.spaces)
        movable = self.n if self.scenes_per_space > 1 else 0  # a lone scene never moves
        for _ in range(movable):
            self.spaces.append(self._new_space())
            self._joint_order.append([])
        self._space_ptrs = [cp.handle(space) for space in self.spaces]
        self._own_space = np.arange(self.n) + home_spaces
        statics = len(cp.body_ids(self.spaces[-1]))
        goalie = 1 if self.moving_goalie else 0  # placed after the scene is built
        capacity = [len(cp.body_ids(space)) + goalie for space in self.spaces[:home_spaces]]
        capacity += [statics + 3] * movable  # robot, its control body, ball
        # Python ints: each step slices the buffer by them once a space, and a NumPy integer
        # costs ~2 us more a slice (a tenth of a lone scene's step)
        self._space_start = [0, *np.cumsum(capacity).tolist()]
        self._io = [
            cp.BulkRead(space, b - a, self._stride)
            for space, a, b in zip(
                self.spaces, self._space_start[:-1], self._space_start[1:], strict=True
            )
        ]
        self._bodies = np.zeros((int(self._space_start[-1]), self._stride))
        self._occupied = list(range(home_spaces))  # the spaces that hold a scene
        for j in self._occupied:
            self._index_space(j)

    def _relayout(self, *spaces: int) -> None:
        """After scenes moved between these spaces: their sizes, rows and buffer blocks."""
        for j in spaces:
            self._io[j].resize(len(cp.body_ids(self.spaces[j])))
            self._index_space(j)
            start = self._space_start[j]
            self._bodies[start : start + self._io[j].n_bodies] = self._io[j].read()
        self._occupied = sorted({*self._home.tolist(), *self._space_of.tolist()})

    def _index_space(self, j: int) -> None:
        """The rows of space j's scenes' bodies, from the order pymunk iterates them in."""
        start = int(self._space_start[j])
        row_of = {body_id: start + k for k, body_id in enumerate(cp.body_ids(self.spaces[j]))}
        scenes = (self._space_of == j).nonzero()[0]
        for i in scenes:
            self._robot_row[i] = row_of[self.robots[i].id]
            self._control_row[i] = row_of[self.controls[i].id]
            self._ball_row[i] = row_of[self.balls[i].id]
            if self._goalies[i] is not None:
                self._goalie_row[i] = row_of[self._goalies[i][0].id]
        self._state_rows[scenes, :6] = self._robot_row[scenes, None]
        self._state_rows[scenes, 6:] = self._ball_row[scenes, None]

    # -- resetting and placing ----------------------------------------------------------------

    def reset_scene(self, i: int) -> None:
        """Scene i as ``World.reset`` leaves a world: robot at the centre facing +x, ball at rest
        1 m ahead, clock at 0, nothing in flight. Its bodies, shapes and joints are made anew:
        no contact, joint impulse or bias velocity of the last episode carries into this one
        (a body keeps the position correction of its last solve until its next step)."""
        was = int(self._space_of[i])
        self._build_scene(i)
        # rows moved, and the body buffer holds the old order until the next read
        self._relayout(*{was, int(self._home[i])})
        self._start_scene(i)

    def _scene_bodies(self, i: int) -> list:
        """Scene i's bodies and shapes in World's order of adding them."""
        return [self.robots[i], self._robot_shapes[i], self.controls[i]] + [
            self.balls[i],
            self._ball_shapes[i],
        ]

    def _scene_joints(self, i: int) -> list:
        """Scene i's joints in World's order (drive, turn, carpet, the dribbler if holding)."""
        return [*self._joints[i], *([self._dribblers[i]] if self._holding[i] else [])]

    def _add_joints(self, j: int, joints: list) -> None:
        self.spaces[j].add(*joints)
        self._joint_order[j].extend(joints)

    def _remove_joints(self, j: int, joints: list) -> None:
        """Remove joints from space j as Chipmunk does (the last one fills the gap, in
        ``_joint_order[j]``, which mirrors the space's array). If that put a dribbler before
        its own scene's other joints, the space's joints are re-added with the dribblers last
        (taken off from the end, so that no removal moves another)."""
        order = self._joint_order[j]
        for joint in joints:
            self.spaces[j].remove(joint)
            k = order.index(joint)
            last = order.pop()
            if k < len(order):
                order[k] = last
        position = {id(x): k for k, x in enumerate(order)}
        held = [i for i in (self._space_of == j).nonzero()[0] if self._holding[i]]
        if all(
            position[id(self._dribblers[i])] > max(position[id(x)] for x in self._joints[i])
            for i in held
        ):
            return
        dribblers = [self._dribblers[i] for i in held]
        ids = {id(x) for x in dribblers}
        rest = [x for x in order if id(x) not in ids]
        for joint in reversed(order):
            self.spaces[j].remove(joint)
        order.clear()
        self._add_joints(j, rest + dribblers)

    def _build_scene(self, i: int) -> None:
        p, space = self.params, self.spaces[self._home[i]]
        left = int(self._space_of[i]) if self.robots[i] is not None else None
        if left is not None:
            joints = self._scene_joints(i)
            self._holding[i] = False
            self._remove_joints(left, joints)
            self.spaces[left].remove(*self._scene_bodies(i))
            self._scene_of_shape.pop(self._robot_shapes[i])
            self._scene_of_shape.pop(self._ball_shapes[i])
            self._remove_goalie(i)
            self._space_of[i] = self._home[i]
        robot, shape = bodies.robot(p)
        control = bodies.control_body()
        ball, ball_shape = bodies.ball(p)
        shape.filter = ball_shape.filter = self._filters[i]
        drive, turn = bodies.drive_joints(control, robot, p)
        carpet = bodies.carpet_joint(space.static_body, ball)
        if self.scenes_per_space == 1:
            # A lone scene's shapes take the hash ids a new World's would (after the walls),
            # so its spatial index and contact hashes are its World's.
            cp.set_shape_id_counter(cp.handle(space), self._world_first_id)
        space.add(robot, shape, control, ball, ball_shape)
        self.robots[i], self.controls[i], self.balls[i] = robot, control, ball
        self._robot_ptrs[i], self._ball_ptrs[i] = cp.handle(robot), cp.handle(ball)
        self._control_ptrs[i] = cp.handle(control)
        self._scene_of_shape[shape] = i
        self._scene_of_shape[ball_shape] = i
        self._robot_shapes[i], self._ball_shapes[i] = shape, ball_shape
        self._joints[i] = (drive, turn, carpet)
        # One dribbler joint an episode, as World's: re-adding it after a release warm-starts
        # the hold with the impulse it last carried.
        dribbler = bodies.dribbler_joint(robot, ball, p)
        self._dribblers[i], self._dribbler_ptrs[i] = dribbler, cp.handle(dribbler)
        self._holding[i] = False
        self._drive_ptrs[i] = cp.handle(drive)
        self._carpet_ptrs[i] = cp.handle(carpet)
        self._add_joints(int(self._home[i]), [drive, turn, carpet])

    def _start_scene(self, i: int) -> None:
        self._braking[i] = False
        self._carpet_decel[i] = -1.0
        self._held_strength[i] = 0.0
        self._queue[i] = 0.0
        self._pending[i] = 0.0
        self._applied[i] = 0.0
        self._noise_row[i] = NOISE_BLOCK
        self.steps[i] = 0
        self.kicked[i] = False
        self.kick_velocity[i] = 0.0
        self.dribbler_touched[i] = False
        self.ball_touched_goalie[i] = False
        self.goal_crossing_y[i] = math.nan
        self.place_robot(i, 0.0, 0.0, 0.0)
        self.place_ball(i, 1.0, 0.0)

    def place_robot(self, i: int, x: float, y: float, heading: float) -> None:
        for body in (self.robots[i], self.controls[i]):
            body.position = (x, y)
            body.angle = heading
            body.velocity = (0.0, 0.0)
            body.angular_velocity = 0.0
        self.spaces[self._space_of[i]].reindex_shapes_for_body(self.robots[i])
        self._read_scene(i)

    def place_ball(self, i: int, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        self._hold(i, False)
        ball = self.balls[i]
        ball.position = (x, y)
        ball.velocity = (vx, vy)
        ball.angular_velocity = 0.0
        self.spaces[self._space_of[i]].reindex_shapes_for_body(ball)
        self._launch(i, math.hypot(vx, vy))
        self._read_scene(i)

    def place_ball_on_dribbler(self, i: int) -> None:
        x, y, heading = self.state[i, :3]
        d = self.params.robot.front_m + self.params.ball.radius_m
        self.place_ball(i, x + d * math.cos(heading), y + d * math.sin(heading))

    def place_goalie(self, i: int, y: float) -> None:
        """Scene i's moving goalie, at rest at ``y`` m on the +x goal line: a new body, as
        ``World.place_goalie(y, moving=True)`` makes one (the last one goes)."""
        if not self.moving_goalie:
            raise ValueError("place_goalie needs a BatchedWorld built with moving_goalie=True")
        j = int(self._space_of[i])
        self._remove_goalie(i)
        keeper, shape = bodies.goalie(self.params, y, moving=True)
        self.spaces[j].add(keeper, shape)
        self._goalies[i] = keeper, shape
        self._goalie_ptrs[i] = cp.handle(keeper)
        self._relayout(j)

    def _remove_goalie(self, i: int) -> None:
        if self._goalies[i] is not None:
            self.spaces[self._space_of[i]].remove(*self._goalies[i])
            self._goalies[i] = self._goalie_ptrs[i] = None

    def move_goalie(self, scenes: np.ndarray, vy_mps: np.ndarray) -> None:
        """The moving goalies' velocities along their line (m/s) for ``scenes`` (an index
        array), in force until the next call, as ``World.move_goalie``."""
        vy_mps = np.asarray(vy_mps, dtype=float)
        if not np.isfinite(vy_mps).all():
            raise ValueError("goalie velocities must be finite")
        ptrs = [self._goalie_ptrs[i] for i in scenes.tolist()]
        if any(ptr is None for ptr in ptrs):
            raise ValueError("move_goalie needs each scene's goalie placed")
        vel = self._cols["vel"]
        rows = self._goalie_row[scenes]
        self._bodies[rows, vel] = 0.0
        self._bodies[rows, vel + 1] = vy_mps
        for ptr, vy in zip(ptrs, vy_mps.tolist(), strict=True):
            cp.set_body_velocity(ptr, (0.0, vy))

    def goalie_state(self, i: int) -> tuple[float, float, float]:
        """Scene i's moving goalie's (x, y, vy), true values; NaN without one."""
        if self._goalies[i] is None:
            return math.nan, math.nan, math.nan
        return tuple(self.goalie_states(np.array([i]))[0].tolist())

    def goalie_states(self, scenes: np.ndarray) -> np.ndarray:
        """The (x, y, vy) rows of the placed moving goalies of ``scenes``, true values."""
        pos, vel = self._cols["pos"], self._cols["vel"]
        return self._bodies[self._goalie_row[scenes]][:, [pos, pos + 1, vel + 1]]

    # -- commanding and stepping --------------------------------------------------------------

    def command(self, commands: np.ndarray, scenes: np.ndarray | None = None) -> None:
        """Robot-frame commands, one row (vx m/s, vy m/s, omega rad/s, dribble 0..1, kick m/s)
        per scene (or per scene of ``scenes``); as ``World.command``, in force until the next."""
        commands = np.asarray(commands, dtype=float)
        if not np.isfinite(commands).all():
            raise ValueError("commands must be finite")
        if ((commands[:, 3] < 0.0) | (commands[:, 3] > 1.0)).any():
            raise ValueError("dribble strength must lie in [0, 1]")
        if (commands[:, 4] < 0.0).any():
            raise ValueError("kick speed must be >= 0 m/s")
        if scenes is None:
            self._pending[:] = commands
        else:
            self._pending[scenes] = commands

    def step(self, active: np.ndarray | None = None) -> None:
        """Advance every scene, or those of ``active`` (a bool mask), one control step (1/60 s).

        A scene outside ``active`` takes no command, draws no random number, keeps its clock
        and its commands in flight, and sets no space's substeps. If no scene of its space is
        active its space is not stepped and it is paused exactly (with one scene per space,
        always); otherwise its bodies drift with the space's step, uncommanded, and it waits
        to be reset. The work is over the active scenes only, so a step of a few costs less."""
        p = self.params
        robot_p = p.robot
        if active is None:
            scenes = self._every_scene
        else:
            scenes = np.asarray(active, dtype=bool).nonzero()[0]
        cmd = self._deliver(scenes)
        s = self.state[scenes]
        # The firmware turns the robot-frame command into the world frame at mid-step heading.
        tvx, tvy, omega_cmd, braking = rules.firmware_targets(robot_p, self._dt_s, cmd, s)
        for j in (braking != self._braking[scenes]).nonzero()[0]:
            force = rules.drive_force(robot_p, bool(braking[j]))
            cp.set_max_force(self._drive_ptrs[scenes[j]], force)
        self._braking[scenes] = braking

        bodies = self._bodies
        vel, om = self._cols["vel"], self._cols["omega"]
        rows = self._control_row[scenes]
        bodies[rows, vel] = tvx
        bodies[rows, vel + 1] = tvy
        bodies[rows, om] = omega_cmd
        # the control bodies take the commanded velocities, as World's does (every other
        # body's velocity is Chipmunk's own until the step)
        for i, vx, vy, w in zip(
            scenes.tolist(), tvx.tolist(), tvy.tolist(), omega_cmd.tolist(), strict=True
        ):
            cp.set_body_velocity(self._control_ptrs[i], (vx, vy))
            cp.set_body_angular_velocity(self._control_ptrs[i], w)

        on = self.on_dribbler[scenes]
        self.kicked[scenes] = False
        self.dribbler_touched[scenes] = False
        kicking = (cmd[:, 4] > 0.0) & on
        for j in kicking.nonzero()[0]:
            self._kick(scenes[j], cmd[j, 4])
        hold = on & (cmd[:, 3] > 0.0) & ~kicking
        strength = np.where(hold, cmd[:, 3], 0.0)
        for j in (strength != self._held_strength[scenes]).nonzero()[0]:
            self._hold(scenes[j], bool(hold[j]), float(strength[j]))
        bx, by = s[:, 6], s[:, 7]
        zone = (np.abs(bx) > self._goal_zone_x) & (np.abs(by) < self._goal_zone_y)
        # the ball's speed where a rule reads it: a sliding ball's friction, a ball near a goal
        ball_speed = np.zeros(len(scenes))
        needed = (self._sliding[scenes] | zone).nonzero()[0]
        ball_v = bodies[self._ball_row[scenes[needed]], vel : vel + 2]
        ball_speed[needed] = _hypot(ball_v[:, 0], ball_v[:, 1])
        self._set_carpet_friction(scenes, ball_speed)

        # Only the spaces of active scenes step: the others' scenes are paused (or wait).
        running = np.zeros(len(self.spaces), dtype=bool)
        running[self._space_of[scenes]] = True

        base = p.timing.substeps
        fine, moved = {}, False
        for j in zone.nonzero()[0]:  # World's rule: finer substeps for a fast ball
            need = rules.substeps(p.timing, float(ball_speed[j]))
            if need > base:
                i = scenes[j]
                if self._space_of[i] == self._home[i] and self.scenes_per_space > 1:
                    self._move_out(i)  # its bodies carry the velocities just written
                    moved = True
                fine[int(self._space_of[i])] = need
        if moved:
            running[:] = False
            running[self._space_of[scenes]] = True
        stepped = running.nonzero()[0]
        for j in stepped.tolist():
            n_sub = fine.get(j, base)
            space, dt = self._space_ptrs[j], self._dt_s / n_sub
            for _ in range(n_sub):
                cp.step_space(space, dt)
        self.steps[scenes] += 1
        self._read_state(stepped, running[self._space_of].nonzero()[0])
        self._track_goal_line(scenes, bx, by)

    def _move_out(self, i: int) -> None:
        """Scene i into its own space, for the rest of its episode: its fast ball near a goal
        needs finer substeps (``goal_zone_*``), which in its home space would change its
        space-mates' numbers. Its bodies, shapes and joints move as they are (velocities, bias
        velocities and joint impulses with them), the space takes over the home space's clock
        and last time step (Chipmunk scales cached impulses by the ratio of time steps), and
        the scene's contacts move with it (``_take_contacts``): the shapes keep their hash ids,
        so that the next step matches each contact to its cached impulse as the home space
        would have."""
        home, own = int(self._home[i]), int(self._own_space[i])
        joints, bodies = self._scene_joints(i), self._scene_bodies(i)
        contacts = self._take_contacts(i, home, own)
        hash_ids = {s: cp.hash_id(s) for s in bodies if isinstance(s, pymunk.Shape)}
        self._space_of[i] = own
        self._remove_joints(home, joints)
        self.spaces[home].remove(*bodies)
        cp.move_bodies(self.spaces[home], self.spaces[own], bodies, contacts, hash_ids)
        self._add_joints(own, joints)
        cp.add_contacts(self.spaces[own], contacts)
        self._relayout(home, own)

    def _take_contacts(self, i: int, home: int, own: int) -> list:
        """Copies, for space ``own``, of the contacts between scene i's shapes and anything in
        space ``home`` that the last step used: the ones the next step starts from, which
        removing the shapes drops. Own's walls and goalie stand in for home's."""
        mine = {cp.handle(self._robot_shapes[i]), cp.handle(self._ball_shapes[i])}
        stand_in = {
            cp.handle(a): cp.handle(b)
            for a, b in zip(self._statics[home], self._statics[own], strict=True)
        }
        return cp.copy_contacts(self.spaces[home], mine, stand_in)

    def _deliver(self, scenes: np.ndarray) -> np.ndarray:
        """The commands that reach the robots of ``scenes`` this step: each scene's latency
        queue is a ring with its own head, so a paused scene's commands stay in flight."""
        pending = self._pending[scenes]
        self._pending[scenes, 4] = 0.0  # a kick is sent once; the rest of the command stays
        if self._latency:
            head = self._head[scenes]
            out = self._queue[scenes, head]
            self._queue[scenes, head] = pending
            self._head[scenes] = (head + 1) % self._latency
            pending = out
        loss = self.params.fidelity.command_loss_prob
        if loss > 0.0:
            for j, i in enumerate(scenes.tolist()):
                if rules.command_lost(self.rngs[i], loss):
                    pending[j] = self._applied[i]
                    pending[j, 4] = 0.0
        self._applied[scenes] = pending
        return pending

    def _kick(self, i: int, kick_speed: float) -> None:
        state = self.state[i].tolist()
        kvx, kvy = rules.kick_velocity(
            self.params.kicker, self.rngs[i], kick_speed, state[:6], state[6:8]
        )
        self._hold(i, False)
        vel = self._cols["vel"]
        self._bodies[self._ball_row[i], vel : vel + 2] = (kvx, kvy)
        cp.set_body_velocity(self._ball_ptrs[i], (kvx, kvy))
        self._launch(i, math.hypot(kvx, kvy))
        self.kicked[i] = True
        self.kick_velocity[i] = (kvx, kvy)

    def _hold(self, i: int, hold: bool, strength: float = 0.0) -> None:
        if hold:
            force = strength * self.params.dribbler.max_accel_mps2 * self.params.ball.mass_kg
            cp.set_max_force(self._dribbler_ptrs[i], force)
            if not self._holding[i]:
                self._add_joints(int(self._space_of[i]), [self._dribblers[i]])
                self._holding[i] = True
        elif self._holding[i]:
            self._holding[i] = False
            self._remove_joints(int(self._space_of[i]), [self._dribblers[i]])
        self._held_strength[i] = strength if hold else 0.0

    def _launch(self, i: int, speed_mps: float) -> None:
        self._sliding[i] = speed_mps > 0.0
        self._roll_below_mps[i] = rules.roll_below(self.params.ball, speed_mps)

    def _set_carpet_friction(self, scenes: np.ndarray, speed: np.ndarray) -> None:
        """The carpet joints of ``scenes`` for their balls' ``speed`` (m/s, where sliding)."""
        b = self.params.ball
        decel = np.full(len(scenes), b.roll_decel_mps2)
        for j in self._sliding[scenes].nonzero()[0]:  # few at a time: World's arithmetic
            i = scenes[j]
            decel[j], self._sliding[i] = rules.carpet_deceleration(
                b, self._dt_s, float(speed[j]), True, float(self._roll_below_mps[i])
            )
        for j in (decel != self._carpet_decel[scenes]).nonzero()[0]:
            cp.set_max_force(self._carpet_ptrs[scenes[j]], b.mass_kg * float(decel[j]))
        self._carpet_decel[scenes] = decel

    # -- reading the state --------------------------------------------------------------------

    def _read_state(self, spaces=None, scenes: np.ndarray | slice | None = None) -> None:
        """The body buffer's rows of ``spaces`` (default: every space holding a scene), then
        the state of ``scenes`` (default: all). A copy: a space's array is refilled by its next
        read."""
        bodies, start, io = self._bodies, self._space_start, self._io
        for j in self._occupied if spaces is None else spaces.tolist():
            rows = io[j].read()
            bodies[start[j] : start[j] + len(rows)] = rows
        self._fill_state(slice(None) if scenes is None else scenes)

    def _fill_state(self, scenes: np.ndarray | slice) -> None:
        """The state rows of ``scenes`` from the body buffer."""
        self.state[scenes] = self._bodies[self._state_rows[scenes], self._state_cols]
        self.on_dribbler[scenes] = self._on_dribbler(self.state[scenes])

    def _read_scene(self, i: int) -> None:
        """After a placement: scene i's rows of the state and of the body buffer."""
        b, c = self._bodies, self._cols
        pos, ang, vel, om = c["pos"], c["angle"], c["vel"], c["omega"]
        for row, body in zip(
            (self._robot_row[i], self._control_row[i], self._ball_row[i]),
            (self.robots[i], self.controls[i], self.balls[i]),
            strict=True,
        ):
            ptr = cp.handle(body)
            p, v = cp.body_position(ptr), cp.body_velocity(ptr)
            b[row, pos : pos + 2] = (p.x, p.y)
            b[row, ang] = cp.body_angle(ptr)
            b[row, vel : vel + 2] = (v.x, v.y)
            b[row, om] = cp.body_angular_velocity(ptr)
        self._fill_state(np.array([i]))

    def _on_dribbler(self, s: np.ndarray) -> np.ndarray:
        return rules.balls_on_dribbler(self.params, s)

    def _track_goal_line(
        self, scenes: np.ndarray, prev_bx: np.ndarray, prev_by: np.ndarray
    ) -> None:
        """Where the balls of ``scenes`` (at ``prev_bx``, ``prev_by`` before the step) first
        crossed the +x goal line, by linear interpolation over the step."""
        line = self.params.field.half_length_m
        # the scenes whose ball crossed the line this step and not before (few): each by the rule
        ahead = np.isnan(self.goal_crossing_y[scenes]) & (self.state[scenes, 6] >= line)
        for j in ahead.nonzero()[0]:
            i = scenes[j]
            now = (float(self.state[i, 6]), float(self.state[i, 7]))
            crossing = rules.goal_line_crossing(line, (float(prev_bx[j]), float(prev_by[j])), now)
            if crossing is not None:
                self.goal_crossing_y[i] = crossing

    def _on_goalie_touch(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        i = self._scene_of(arbiter)
        if i is not None:
            self.ball_touched_goalie[i] = True

    def _on_robot_touch(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        # A fast robot can touch the ball and push it away between two control steps.
        i = self._scene_of(arbiter)
        if i is None:
            return
        rp = cp.body_position(self._robot_ptrs[i])
        bp = cp.body_position(self._ball_ptrs[i])
        heading = cp.body_angle(self._robot_ptrs[i])
        if rules.ball_on_dribbler(self.params, rp.x, rp.y, heading, bp.x, bp.y):
            self.dribbler_touched[i] = True

    def _scene_of(self, arbiter: pymunk.Arbiter) -> int | None:
        for shape in arbiter.shapes:
            i = self._scene_of_shape.get(shape)
            if i is not None:
                return i
        return None

    # -- what vision reports --------------------------------------------------------------------

    @property
    def time_s(self) -> np.ndarray:
        return self.steps * self._dt_s

    def ball_touched_dribbler(self) -> np.ndarray:
        return self.on_dribbler | self.dribbler_touched

    def observe(self, scenes: np.ndarray) -> np.ndarray:
        """Vision frames of the given scenes (an index array), rows as ``Measurement``'s fields:
        poses with the profile's Gaussian noise, velocities as estimated. Each scene draws its
        noise in ``World``'s blocks, from its own generator."""
        s = self.state[scenes].copy()
        if not self._noisy or len(scenes) == 0:
            return s
        for i in scenes[self._noise_row[scenes] >= NOISE_BLOCK]:
            self._noise[i] = self.rngs[i].standard_normal((NOISE_BLOCK, 5))
            self._noise_row[i] = 0
        n = self._noise[scenes, self._noise_row[scenes]]
        self._noise_row[scenes] += 1
        f = self.params.fidelity
        rs, hs, bs = f.robot_position_sigma_m, f.heading_sigma_rad, f.ball_position_sigma_m
        s[:, 0] += rs * n[:, 0]
        s[:, 1] += rs * n[:, 1]
        s[:, 2] += hs * n[:, 2]
        s[:, 6] += bs * n[:, 3]
        s[:, 7] += bs * n[:, 4]
        return s

    def measurement(self, i: int) -> Measurement:
        return Measurement(*self.observe(np.array([i]))[0].tolist())
