"""A toy skill, a toy learned family and a toy outside controller, as an installed package
would offer them (``tests/test_plugins.py`` installs them through entry points). Nothing here
is imported by the benchmark's own modules."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from enum import IntEnum
from pathlib import Path

import gymnasium as gym
import numpy as np

from baselines.family import Family
from benchmark.core.config import bounded
from benchmark.core.errors import BadInput
from benchmark.core.paths import learned_policy_file
from benchmark.reports.presentation import Shown
from benchmark.skills import SkillSpec, skill_class

POLICY = "gain.json"


class ReachObs(IntEnum):
    OFFSET = 0  # target minus position, m


class ReachEnv(gym.Env):
    """Drive a point on a line to a target: success within 0.05 m, at most 40 steps of 0.1 s."""

    def __init__(self, profile: str = "default", render_mode: str | None = None):
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.offset, self.steps = float(self.np_random.uniform(-1.0, 1.0)), 0
        return np.array([self.offset], np.float32), {}

    def step(self, action):
        self.offset -= 0.1 * float(np.clip(action[0], -1, 1))
        self.steps += 1
        success = abs(self.offset) < 0.05
        over = success or self.steps >= 40
        info = {"success": success, "time_s": 0.1 * self.steps}
        if over:
            info["end_reason"] = "success" if success else "timeout"
        return np.array([self.offset], np.float32), float(-abs(self.offset)), over, False, info


SPEC = SkillSpec(
    name="toy-reach",
    env_id="Toy/Reach-v0",
    env=ReachEnv,
    observation=ReachObs,
    actions=("speed",),
    obs_scales=(1.0,),
)


class GainController:
    batchable = True

    def __init__(self, gain: float):
        self.gain = gain

    def reset(self, seed=None):
        pass

    def act(self, obs):
        return np.clip(self.gain * np.asarray(obs, np.float32), -1.0, 1.0)


@dataclass(frozen=True)
class ToyConfig:
    skill: str = "toy-reach"
    """the skill"""
    seed: int = bounded(0, ge=0)
    """training seed"""
    episodes: int = bounded(20, ge=1)
    """episodes each candidate gain plays"""
    greedy: bool = bounded(True, choices=(True, False))
    """keep the best gain (a bool flag)"""

    def resolved(self) -> ToyConfig:
        if self.skill != "toy-reach":
            raise BadInput("the toy family learns toy-reach only")
        return self


def train_run(config: ToyConfig, run: Path, resume: bool = False, workers: int = 1) -> str:
    """Try a few gains on training seeds; keep the one that succeeds most."""
    env = skill_class(config.skill)()
    scores = {}
    for gain in (0.5, 2.0, 8.0):
        wins = 0
        for episode in range(config.episodes):
            obs, _ = env.reset(seed=config.seed * 1000 + episode)
            ctrl, over, info = GainController(gain), False, {}
            while not over:
                obs, _, over, _, info = env.step(ctrl.act(obs))
            wins += info["success"]
        scores[gain] = wins
    best = max(scores, key=scores.get) if config.greedy else 0.5
    run.mkdir(parents=True, exist_ok=True)
    (run / POLICY).write_text(json.dumps({"gain": best, "config": asdict(config)}))
    (run / "log.csv").write_text("gain,wins\n" + "".join(f"{g},{w}\n" for g, w in scores.items()))
    return f"toy {config.skill} seed {config.seed}: gain {best} -> {run}"


def make_toy(skill: str, policy=None, training_seed: int | None = None, *, root: Path, **_):
    path = learned_policy_file("toy", skill, POLICY, policy, training_seed, root)
    if not path.is_file():
        raise BadInput(f"no toy policy at {path}")
    return GainController(json.loads(path.read_text())["gain"])


FAMILY = Family(
    name="toy",
    make=make_toy,
    about="a gain search (a test's toy family)",
    learned=True,
    takes_policy=True,
    skills=("toy-reach",),
    config=ToyConfig,
    trainer="toy_plugin:train_run",
    shipped_files=(POLICY, "log.csv"),
)
# what its entry point names: the family, and its column in the tables (benchmark.reports)
REGISTERED = (FAMILY, Shown(column="toy"))


def make_outside(skill: str):
    """An outside controller's factory: stands still on any skill."""
    return GainController(0.0) if skill == "toy-reach" else StandStill(skill)


class StandStill:
    def __init__(self, skill: str):
        from benchmark.skills import skill_spec

        self.dim = skill_spec(skill).action_dim

    def reset(self, seed=None):
        pass

    def act(self, obs):
        return np.zeros(self.dim, np.float32)
