"""What every hand-coded skill knows: its robot's specification and how to read observations.

These are the robot's published numbers (design §2), as a team writing STP skills knows them;
the controllers never look into the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RobotSpec:
    max_speed_mps: float = 2.5
    max_omega_radps: float = 10.0
    reach_m: float = 0.073 + 0.0215  # robot centre to ball centre on the dribbler
    latency_s: float = 2 / 60  # the default profile's radio + vision delay, as measured


ROBOT = RobotSpec()


def angle_of(sin: np.ndarray, cos: np.ndarray) -> np.ndarray:
    return np.arctan2(sin, cos)


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def as_batch(obs: np.ndarray) -> tuple[np.ndarray, bool]:
    """The observations as a 2-D float64 batch, and whether the caller passed a single one."""
    obs = np.asarray(obs, dtype=np.float64)
    return np.atleast_2d(obs), obs.ndim == 1


def finish(actions: np.ndarray, single: bool) -> np.ndarray:
    actions = np.clip(actions, -1.0, 1.0).astype(np.float32)
    return actions[0] if single else actions


def turn_command(predicted_error_rad: np.ndarray, gain: float, max_radps: float) -> np.ndarray:
    """A proportional turn on the heading error predicted for when the command lands."""
    return np.clip(gain * predicted_error_rad, -max_radps, max_radps)


class HandcodedController:
    """Base of the hand-coded skills: memoryless, so a batch of episodes can share one."""

    batchable = True
    skill = ""

    def reset(self, seed: int | None = None) -> None:
        pass
