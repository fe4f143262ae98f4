"""Domain randomisation: the ranges around ``default`` that a training episode may draw its
physical and sensing parameters from (uniformly, reproducibly from the training seed and the
episode seed). Evaluation never randomises.

The ranges cover every field the reality gap perturbs, plus the masses, and are chosen so that
``reality-gap``'s values lie inside them but away from their centres: the reality gap stays a
transfer test, not the middle of the training distribution (tested).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from benchmark.sim.params import SimParams, make_params


@dataclass(frozen=True)
class Randomisation:
    """Uniform ranges (low, high); a factor multiplies ``default``'s value."""

    vision_noise_factor: tuple[float, float] = (0.5, 2.5)
    """robot, ball and heading noise σ × this (reality gap: 2; ER-Force's preset varies by
    camera setup)"""
    latency_steps: tuple[int, int] = (1, 4)
    """command latency in control steps, inclusive (reality gap: 4; default 2)"""
    ball_decel_factor: tuple[float, float] = (0.8, 1.35)
    """sliding and rolling deceleration × this (reality gap: 1.3; carpets differ)"""
    robot_accel_factor: tuple[float, float] = (0.75, 1.1)
    """acceleration, braking and angular acceleration × this (reality gap: 0.8; batteries)"""
    dribbler_mps2: tuple[float, float] = (3.5, 6.0)
    """the dribbler's holding limit, m/s² (reality gap: 4; default 5)"""
    kick_speed_sigma: tuple[float, float] = (0.0, 0.07)
    """relative kick-speed noise (reality gap: 0.05)"""
    kick_direction_sigma_rad: tuple[float, float] = (0.0, 0.03)
    """kick-direction noise, rad (reality gap: 0.02)"""
    command_loss: tuple[float, float] = (0.0, 0.05)
    """share of commands lost (reality gap: 0.03)"""
    robot_mass_factor: tuple[float, float] = (0.9, 1.1)
    """robot mass × this (ours: ±10 %, batteries and shells)"""
    ball_mass_factor: tuple[float, float] = (0.95, 1.05)
    """ball mass × this (ours: the rules allow 46 g ± a few)"""

    def draw(self, rng: np.random.Generator) -> SimParams:
        """One world's parameters: ``default`` with every field drawn from its range."""
        u = lambda r: float(rng.uniform(*r))  # noqa: E731
        base = make_params("default")
        noise, decel, accel = (
            u(self.vision_noise_factor),
            u(self.ball_decel_factor),
            u(self.robot_accel_factor),
        )
        f, r, b = base.fidelity, base.robot, base.ball
        return dataclasses.replace(
            base,
            profile="randomised",
            fidelity=dataclasses.replace(
                f,
                robot_position_sigma_m=f.robot_position_sigma_m * noise,
                ball_position_sigma_m=f.ball_position_sigma_m * noise,
                heading_sigma_rad=f.heading_sigma_rad * noise,
                latency_steps=int(rng.integers(self.latency_steps[0], self.latency_steps[1] + 1)),
                command_loss_prob=u(self.command_loss),
            ),
            robot=dataclasses.replace(
                r,
                max_accel_mps2=r.max_accel_mps2 * accel,
                max_brake_mps2=r.max_brake_mps2 * accel,
                max_alpha_radps2=r.max_alpha_radps2 * accel,
                mass_kg=r.mass_kg * u(self.robot_mass_factor),
            ),
            ball=dataclasses.replace(
                b,
                slide_decel_mps2=b.slide_decel_mps2 * decel,
                roll_decel_mps2=b.roll_decel_mps2 * decel,
                mass_kg=b.mass_kg * u(self.ball_mass_factor),
            ),
            dribbler=dataclasses.replace(base.dribbler, max_accel_mps2=u(self.dribbler_mps2)),
            kicker=dataclasses.replace(
                base.kicker,
                speed_rel_sigma=u(self.kick_speed_sigma),
                direction_sigma_rad=u(self.kick_direction_sigma_rad),
            ),
        )


def episode_rng(training_seed: int, episode_seed: int) -> np.random.Generator:
    """The generator of one training episode's world: the same for every candidate or update
    that plays this episode seed in this run, so CMA-ES's candidates face the same worlds."""
    return np.random.default_rng([training_seed, episode_seed, 0xD0])
