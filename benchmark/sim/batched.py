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
  removal put it before them (``_remove_joints``, ``benchmark.sim.batched_scenes``).
* One ``Space.step`` serves every scene of a space, but a fast ball near a goal needs finer
  substeps (``TimingParams.goal_zone_*``, which keep the 2 cm posts from being tunnelled
  through). Such a scene moves into a space of its own for the rest of its episode
  (``_move_out``, ``benchmark.sim.goal_zone_spaces``), carrying its bodies, joints and
  contacts (cached impulses) as they are.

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

import numpy as np

from benchmark.sim import rules
from benchmark.sim.batched_scenes import MAX_SCENES_PER_SPACE, Scenes
from benchmark.sim.batched_step import Stepping
from benchmark.sim.goal_zone_spaces import GoalZoneSpaces
from benchmark.sim.messages import NOISE_BLOCK, Measurement
from benchmark.sim.params import SimParams

# ours: records are the same at any value (a scene that needs finer substeps moves out); of 4,
# 16 and 31 a space, 4 ran the hand-coded cells fastest (bench notes in docs/performance.md:
# fuller spaces pay for more overlapping boxes in the broadphase)
SCENES_PER_SPACE = 4


class BatchedWorld(Scenes, Stepping, GoalZoneSpaces):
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
        self.scenes_per_space = scenes_per_space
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

        self._init_scenes(n)
        self._init_step_state(n)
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
