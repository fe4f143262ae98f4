"""A Stable-Baselines3 model as a benchmark controller, evaluated through the command line.

Train a PPO model on a registered skill (a few thousand steps: a smoke example, not a policy
that solves the skill), then evaluate it like any built-in family::

    python examples/sb3_controller.py --skill go-to-ball --steps 4096
    python -m benchmark evaluate --skill go-to-ball --controller examples.sb3_controller:make

``make`` is the factory the benchmark calls with the skill name; the model file is
``scratch/sb3_ppo_<skill>.zip`` under the benchmark's root, or ``$SB3_MODEL``. 500 episodes of
a named controller are the protocol: they land in your record, ``scratch/record/episodes/``
(what ``compare`` reads; ``--into-results`` contributes them to ``results/``, where the tables
list them among the other controllers); pass ``--episodes 50`` for a look.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import gymnasium
from stable_baselines3 import PPO

from benchmark.core.paths import scratch_dir
from benchmark.skills import skill_spec


class SB3Controller:
    """Any Stable-Baselines3 model behind the controller protocol (baselines.base.Controller)."""

    batchable = True  # a deterministic feed-forward policy is memoryless

    def __init__(self, model):
        self.model = model

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs):
        return self.model.predict(obs, deterministic=True)[0]


def model_path(skill: str) -> Path:
    return Path(os.environ.get("SB3_MODEL", scratch_dir() / f"sb3_ppo_{skill}.zip"))


def make(skill: str) -> SB3Controller:
    """The factory ``--controller examples.sb3_controller:make`` names."""
    return SB3Controller(PPO.load(model_path(skill), device="cpu"))


def train(skill: str, steps: int, seed: int = 0) -> Path:
    env = gymnasium.make(skill_spec(skill).env_id)
    rollout = min(1024, steps)
    model = PPO(
        "MlpPolicy", env, n_steps=rollout, batch_size=min(256, rollout), seed=seed, device="cpu"
    )
    model.learn(total_timesteps=steps)
    path = model_path(skill)
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    return path


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skill", default="go-to-ball")
    parser.add_argument("--steps", type=int, default=4096)
    args = parser.parse_args()
    print(f"wrote {train(args.skill, args.steps)}")
