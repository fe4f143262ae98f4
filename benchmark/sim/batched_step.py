"""``BatchedWorld``'s step: commands through their latency queues, the firmware's targets, the
kick, dribbler and carpet forces, the substeps, and what each step's contacts and goal-line
crossings record (``benchmark.sim.batched``)."""

from __future__ import annotations

import math

import numpy as np
import pymunk

from benchmark.sim import chipmunk as cp
from benchmark.sim import rules
from benchmark.sim.messages import NOISE_BLOCK


def _hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``math.hypot`` element by element: NumPy's rounds differently, and World uses math's."""
    return np.array(list(map(math.hypot, x.tolist(), y.tolist())))


class Stepping:
    """The stepping half of ``BatchedWorld``: a control step over the active scenes."""

    def _init_step_state(self, n: int) -> None:
        """Per scene: its commands in flight, its drive, dribbler and carpet as last set, its
        vision noise block, its clock and what happened in its last step."""
        latency = self.params.fidelity.latency_steps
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
        to be reset. The work is over the active scenes only, so a step of a few costs less.

        One function on purpose: it is ``World.step``'s sequence (deliver, drive, kick and
        hold, carpet, substeps, read, goal line) over arrays, and reads against it line by
        line."""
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
