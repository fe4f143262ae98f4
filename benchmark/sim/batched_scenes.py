"""``BatchedWorld``'s scenes: the spaces and the rows of the body buffer that hold each scene,
building and resetting a scene, placing its bodies, and reading its state back (see
``benchmark.sim.batched`` for the layouts and the rules that keep a scene's numbers its own)."""

from __future__ import annotations

import math

import numpy as np
import pymunk

from benchmark.sim import bodies, rules
from benchmark.sim import chipmunk as cp
from benchmark.sim.field import BALL_TYPE, GOALIE_TYPE, ROBOT_TYPE, make_wall, wall_segments
from benchmark.sim.messages import NOISE_BLOCK

MAX_SCENES_PER_SPACE = 31  # a shape filter's 32 category bits: one per scene, one for walls
WALL_BIT = 1 << MAX_SCENES_PER_SPACE
ALL_BITS = (1 << 32) - 1


class Scenes:
    """``BatchedWorld``'s scenes: where each scene's bodies are, and how they get there."""

    def _init_scenes(self, n: int) -> None:
        """The spaces, each scene's bodies built in its home space, and the rows of the body
        buffer they will be read into."""
        per = self.scenes_per_space
        self.spaces: list[pymunk.Space] = []
        self._statics: list[list[pymunk.Shape]] = []  # each space's walls (and goalie)
        # A World adds its robot and ball after its walls, its goalie after them: the hash ids
        # a lone scene's shapes take (and its space's goalie)
        self._world_first_id = len(wall_segments(self.params.field))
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
                    pymunk.ShapeFilter(categories=1 << k, mask=(1 << k) | WALL_BIT)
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

    def _new_space(self) -> pymunk.Space:
        """A space with the field's walls (and goalie) and the touch callbacks."""
        p = self.params
        space = bodies.new_space(p)
        walls = pymunk.ShapeFilter(categories=WALL_BIT, mask=ALL_BITS)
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
        """The rows of the placed moving goalies of ``scenes`` (``GoalieCol``), true values."""
        pos, vel = self._cols["pos"], self._cols["vel"]
        return self._bodies[self._goalie_row[scenes]][:, [pos, pos + 1, vel + 1]]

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
