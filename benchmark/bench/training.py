"""``bench-train``: DDPG training throughput (environment plus one update per step) on
go-to-ball, ours against Stable-Baselines3's DDPG in the same run, both on one thread.

SB3 (the optional ``compare`` extra) gets the same environment, hidden layers (300, 400), batch
(64), learning rates, OU noise and update schedule (one gradient step per environment step from
the first step). Its networks lack our layer normalisation, which only makes its updates cheaper.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from baselines.ddpg.config import DdpgConfig
from baselines.sac.config import SacConfig
from baselines.sac.learner import SacLearner
from baselines.td3.config import Td3Config
from baselines.td3.learner import Learner
from baselines.td3.replay import ReplayBuffer
from baselines.td3.train import train
from benchmark.core.errors import BadInput
from benchmark.skills import skill_class

SKILL = "go-to-ball"


def ours_steps_per_s(steps: int) -> float:
    config = DdpgConfig(
        skill=SKILL,
        total_steps=steps,
        demonstrations=1_000,  # updates from the first step on, as SB3's below (an episode
        learning_starts=0,  # enters our buffer when it ends)
        random_steps=0,
        buffer_size=max(steps, 1000) + 1_000,
        snapshot_every=10 * steps,
        checkpoint_every=10 * steps,
        validation_episodes=1,  # choosing among snapshots is not training
    )
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        train(config, Path(tmp) / "run", show=False)
        return steps / (time.perf_counter() - start)


def update_ms(family: str, skill: str = "shoot-goalie", updates: int = 300) -> float:
    """One update of a family's learner (DDPG, TD3 or SAC) on one thread, batch 64, in ms: the
    best of 5 blocks of ``updates`` from a buffer of random transitions."""
    config_cls, learner_cls = {
        "ddpg": (DdpgConfig, Learner),
        "td3": (Td3Config, Learner),
        "sac": (SacConfig, SacLearner),
    }[family]
    env = skill_class(skill)()
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    learner = learner_cls(config_cls(skill=skill).resolved(), obs_dim, act_dim)
    buffer = ReplayBuffer(5000, obs_dim, act_dim)
    rng = np.random.default_rng(0)
    n = 2000
    buffer.add(
        rng.normal(size=(n, obs_dim)),
        rng.uniform(-1, 1, (n, act_dim)),
        np.zeros(n),
        rng.normal(size=(n, obs_dim)),
        np.full(n, 0.99),
    )
    for _ in range(20):
        learner.update(buffer.sample(rng, 64))
    blocks = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(updates):
            learner.update(buffer.sample(rng, 64))
        blocks.append((time.perf_counter() - start) / updates * 1000)
    return min(blocks)


def sb3_steps_per_s(steps: int) -> float:
    try:
        from stable_baselines3 import DDPG
        from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise
    except ImportError:
        raise BadInput(
            "bench-train compares with Stable-Baselines3: pip install -e '.[compare]'"
        ) from None
    import gymnasium as gym

    config = DdpgConfig(skill=SKILL).resolved()
    env = gym.make("benchmark:SSL/GoToBall-v0")
    noise = OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(3), sigma=config.ou_sigma * np.ones(3), theta=config.ou_theta, dt=1.0
    )
    model = DDPG(
        "MlpPolicy",
        env,
        learning_rate=config.actor_lr,  # SB3 has one rate for both; the critic's is ours only
        buffer_size=max(steps, 1000),
        learning_starts=0,
        batch_size=config.batch_size,
        tau=config.tau,
        gamma=config.gamma,
        train_freq=1,
        gradient_steps=1,
        action_noise=noise,
        policy_kwargs={"net_arch": [300, 400]},
        device="cpu",
        seed=0,
    )
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - start)


def run_bench_train(steps: int = 2000, repeats: int = 3) -> str:
    """Each side's best of ``repeats`` runs, interleaved so that a slow spell of the machine
    hits both (as ``bench-sim``'s best of 3)."""
    torch.set_num_threads(1)
    # The first optimiser imports torch._dynamo (about 1.4 s): pay it before either timing.
    # SB3's clock starts after its model is built; ours includes building the learner.
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])
    ours, sb3 = [], []
    for _ in range(repeats):
        ours.append(ours_steps_per_s(steps))
        sb3.append(sb3_steps_per_s(steps))
    updates = {name: update_ms(name) for name in ("ddpg", "td3", "sac")}
    return "\n".join(
        [
            f"DDPG training on {SKILL}, one thread, {steps} steps per run, one update per step, "
            f"best of {repeats} runs:",
            f"  ours: {max(ours):8.1f} env-steps/s  (runs: {_runs(ours)})",
            f"  SB3:  {max(sb3):8.1f} env-steps/s  (runs: {_runs(sb3)})",
            f"  ratio ours / SB3: {max(ours) / max(sb3):.2f}x",
            "One update alone (shoot-goalie's config, batch 64, best of 5 x 300): "
            + ", ".join(f"{name} {ms:.2f} ms" for name, ms in updates.items())
            + f"; TD3 / DDPG {updates['td3'] / updates['ddpg']:.2f}x, "
            f"SAC / DDPG {updates['sac'] / updates['ddpg']:.2f}x",
        ]
    )


def _runs(values: list[float]) -> str:
    return ", ".join(f"{v:.1f}" for v in values)
