"""One scene of a ``BatchedWorld`` seen through ``World``'s probe and placement API."""

from __future__ import annotations

import math

import numpy as np

from benchmark.sim.batched import BatchedWorld
from benchmark.sim.messages import Measurement


class SceneView:
    """One scene of a ``BatchedWorld`` behind ``World``'s probe and placement API, so that a
    skill's own starting-state and observation code can run on it unchanged."""

    def __init__(self, batch: BatchedWorld, scene: int):
        self.batch = batch
        self.scene = scene
        self.params = batch.params

    @property
    def rng(self) -> np.random.Generator:
        return self.batch.rngs[self.scene]

    @rng.setter
    def rng(self, generator: np.random.Generator) -> None:
        self.batch.rngs[self.scene] = generator

    def reset(self) -> None:
        self.batch.reset_scene(self.scene)

    def place_robot(self, x: float, y: float, heading: float) -> None:
        self.batch.place_robot(self.scene, x, y, heading)

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        self.batch.place_ball(self.scene, x, y, vx, vy)

    def place_ball_on_dribbler(self) -> None:
        self.batch.place_ball_on_dribbler(self.scene)

    def place_goalie(self, y: float = 0.0, moving: bool = False) -> None:
        if moving != self.batch.moving_goalie:
            raise ValueError("a BatchedWorld's goalies are all moving or all static")
        if moving:
            self.batch.place_goalie(self.scene, y)
        elif not self.batch.goalie or y != 0.0:
            raise ValueError("a BatchedWorld has its static goalie (if any) at the goal centre")

    def move_goalie(self, vy_mps: float) -> None:
        self.batch.move_goalie(np.array([self.scene]), np.array([vy_mps]))

    def goalie_state(self) -> tuple[float, float, float]:
        return self.batch.goalie_state(self.scene)

    def state(self) -> tuple[float, ...]:
        return tuple(self.batch.state[self.scene].tolist())

    def robot_pose(self) -> tuple[float, float, float]:
        return self.state()[:3]

    def ball_position(self) -> tuple[float, float]:
        return self.state()[6:8]

    def ball_velocity(self) -> tuple[float, float]:
        return self.state()[8:10]

    def ball_on_dribbler(self) -> bool:
        return bool(self.batch.on_dribbler[self.scene])

    def observe(self) -> Measurement:
        return self.batch.measurement(self.scene)

    @property
    def time_s(self) -> float:
        return float(self.batch.time_s[self.scene])

    @property
    def steps(self) -> int:
        return int(self.batch.steps[self.scene])

    # Stepping one scene through its view steps the whole batch (the others hold their last
    # commands): for probes and tests; SSLVectorEnv steps the batch itself.
    def command(
        self, vx: float, vy: float, omega: float, dribble: float = 0.0, kick_speed: float = 0.0
    ) -> None:
        self.batch.command(np.array([[vx, vy, omega, dribble, kick_speed]]), np.array([self.scene]))

    def step(self) -> None:
        self.batch.step()

    @property
    def kicked(self) -> bool:
        return bool(self.batch.kicked[self.scene])

    @property
    def kick_velocity(self) -> tuple[float, float]:
        return tuple(self.batch.kick_velocity[self.scene].tolist())

    @property
    def ball_touched_goalie(self) -> bool:
        return bool(self.batch.ball_touched_goalie[self.scene])

    @property
    def goal_crossing_y(self) -> float | None:
        y = float(self.batch.goal_crossing_y[self.scene])
        return None if math.isnan(y) else y
