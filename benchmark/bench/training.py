"""``bench-train``: DDPG training throughput (environment plus one update per step) on
go-to-ball, ours against Stable-Baselines3's DDPG in the same run, both on one thread.

SB3 (the optional ``compare`` extra) gets the same environment, hidden layers (300, 400), batch
(64), learning rates, OU noise and update schedule (one gradient step per environment step from
the first step). Its networks lack our layer normalisation, which only makes its updates cheaper.
"""

from __future__ import annotations

import tempfile
import time
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path
from unittest import mock

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

import baselines.actor_critic.train as td3_train
from baselines.actor_critic.learner import Learner
from baselines.actor_critic.replay import ReplayBuffer
from baselines.actor_critic.train import TD3, train
from baselines.ddpg.config import DdpgConfig
from baselines.registry import family
from baselines.sac.config import SacConfig
from baselines.sac.learner import SacLearner
from baselines.sac.train import SAC
from baselines.td3.config import Td3Config
from benchmark.core.errors import BadInput
from benchmark.skills import skill_class
from benchmark.training.learning_curve import write_curve
from benchmark.training.snapshots import choose_snapshot, snapshot_successes

SKILL = "go-to-ball"


@dataclass
class LoopTimes:
    """Where one of our training runs spends its time (seconds)."""

    loop_s: float = 0.0
    """from the end of the first environment step to the end of the training loop"""
    loop_cpu_s: float = 0.0
    """the CPU time of the same span"""
    steps: int = 0
    """the steps the loop timed (every step but the warm-up one)"""
    parts: dict[str, float] = field(default_factory=dict)
    """inside the loop: update, acting, environment, buffer"""
    validation_s: float = 0.0
    curve_s: float = 0.0

    @property
    def steps_per_s(self) -> float:
        return self.steps / self.loop_s if self.loop_s else float("nan")

    @property
    def steps_per_cpu_s(self) -> float:
        return self.steps / self.loop_cpu_s if self.loop_cpu_s else float("nan")


ACTOR_CRITIC = ("ddpg", "td3", "td3-dr", "sac")
"""the actor-critic families, which train on this one loop"""
LEARNERS = {
    "ddpg": (DdpgConfig, Learner),
    "td3": (Td3Config, Learner),
    "sac": (SacConfig, SacLearner),
}


LEARNERS_OF = {"td3-dr": "td3"}
"""a family that trains another's learner (td3-dr is TD3 on randomised worlds)"""


class OptimiserStep:
    """The path before ``AdamStep``: the gradients set on the parameters, then the optimiser's
    own ``step`` (the reference that ``bench-train`` times the learners' steps against)."""

    def __init__(self, optimiser: torch.optim.Optimizer):
        self.optimiser = optimiser

    def forget_state(self) -> None:
        pass

    def __call__(self, grads) -> None:
        for p, g in zip(self.optimiser.param_groups[0]["params"], grads, strict=True):
            p.grad = g
        self.optimiser.step()


def with_optimiser_steps(learner):
    """A learner whose optimisers step by ``optimiser.step`` (``OptimiserStep``) instead."""
    if isinstance(learner, SacLearner):
        learner.steps = [OptimiserStep(o) for o in learner._optimisers()]
    else:
        learner.actor_step = OptimiserStep(learner.actor_opt)
        learner.critic_step = OptimiserStep(learner.critic_opt)
    return learner


def bench_config(name: str, skill: str, steps: int):
    """A short run of family ``name``: updates from the first step on, as SB3's below (an
    episode enters our buffer when it ends), one snapshot at the end and a short validation."""
    return family(name).config(
        skill=skill,
        total_steps=steps,
        demonstrations=1_000,
        learning_starts=0,
        random_steps=0,
        buffer_size=max(steps, 1000) + 1_000,
        snapshot_every=10 * steps,
        checkpoint_every=10 * steps,
        validation_episodes=20,  # a short validation: its time is reported on its own
        curve_episodes=20,
    )


def ours_timed(
    steps: int, name: str = "ddpg", skill: str = SKILL, reference: bool = False
) -> LoopTimes:
    """One run of family ``name`` of ``steps``, its loop timed apart from what surrounds it
    (building the learner, the first step, the validation choice and the curve after it), and
    inside it each part of a step: the bench wraps the learner's, environment's and buffer's
    methods (``unittest.mock``), which adds a few microseconds a call to both the loop and its
    parts. ``reference``: the optimisers step by ``optimiser.step`` (``OptimiserStep``).

    One function on purpose: its wrappers share one clock (a closure over it), which starts at
    the loop's first step and stops at its validation."""
    config = bench_config(name, skill, steps)
    learner_cls = SacLearner if name == "sac" else Learner
    times = LoopTimes(parts=dict.fromkeys(("update", "acting", "environment", "buffer"), 0.0))
    clock = {"first": None, "end": None, "acted": False, "first_cpu": None, "end_cpu": None}

    def timed(key: str, fn):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                if clock["first"] is not None and clock["end"] is None:
                    times.parts[key] += time.perf_counter() - start

        return wrapper

    env_step = skill_class(skill).step

    def step(self, action):
        out = timed("environment", env_step)(self, action)
        if clock["first"] is None and clock["acted"]:
            # the loop's first step (the demonstrations' come before it) ends: the clock starts
            clock["first"], clock["first_cpu"] = time.perf_counter(), time.process_time()
        return out

    explore = timed("acting", learner_cls.explore)

    def acting(self, obs, noise):
        clock["acted"] = True
        return explore(self, obs, noise)

    def ended(key: str, fn):
        def wrapper(*args, **kwargs):
            if clock["end"] is None:
                clock["end"], clock["end_cpu"] = time.perf_counter(), time.process_time()
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                setattr(times, key, getattr(times, key) + time.perf_counter() - start)

        return wrapper

    built = learner_cls.__init__

    def build(self, *args, **kwargs):
        built(self, *args, **kwargs)
        if reference:
            with_optimiser_steps(self)

    patches = [
        mock.patch.object(skill_class(skill), "step", step),
        mock.patch.object(learner_cls, "__init__", build),
        mock.patch.object(learner_cls, "update", timed("update", learner_cls.update)),
        mock.patch.object(learner_cls, "explore", acting),
        mock.patch.object(ReplayBuffer, "sample", timed("buffer", ReplayBuffer.sample)),
        mock.patch.object(ReplayBuffer, "add", timed("buffer", ReplayBuffer.add)),
        # the one snapshot (the last step's) is validated as it is saved: the loop ends there
        mock.patch.object(
            td3_train, "snapshot_successes", ended("validation_s", snapshot_successes)
        ),
        mock.patch.object(td3_train, "choose_snapshot", ended("validation_s", choose_snapshot)),
        mock.patch.object(td3_train, "write_curve", ended("curve_s", write_curve)),
    ]
    algorithm = SAC if name == "sac" else TD3
    with tempfile.TemporaryDirectory() as tmp, ExitStack() as stack:
        for patch in patches:
            stack.enter_context(patch)
        train(config, Path(tmp) / "run", show=False, algorithm=algorithm)
    times.loop_s = clock["end"] - clock["first"]
    times.loop_cpu_s = clock["end_cpu"] - clock["first_cpu"]
    times.steps = steps - 1
    return times


def _random_buffer(obs_dim: int, act_dim: int, rng: np.random.Generator) -> ReplayBuffer:
    buffer = ReplayBuffer(5000, obs_dim, act_dim)
    n = 2000
    buffer.add(
        rng.normal(size=(n, obs_dim)),
        rng.uniform(-1, 1, (n, act_dim)),
        np.zeros(n),
        rng.normal(size=(n, obs_dim)),
        np.full(n, 0.99),
    )
    return buffer


def _learner(name: str, skill: str):
    config_cls, learner_cls = LEARNERS[name]
    env = skill_class(skill)()
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    return learner_cls(config_cls(skill=skill).resolved(), obs_dim, act_dim), obs_dim, act_dim


def update_ms(family: str, skill: str = "shoot-goalie", updates: int = 300) -> float:
    """One update of a family's learner (DDPG, TD3 or SAC) on one thread, batch 64, in ms: the
    best of 5 blocks of ``updates`` from a buffer of random transitions."""
    learner, obs_dim, act_dim = _learner(family, skill)
    rng = np.random.default_rng(0)
    buffer = _random_buffer(obs_dim, act_dim, rng)
    for _ in range(20):
        learner.update(buffer.sample(rng, 64))
    blocks = []
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(updates):
            learner.update(buffer.sample(rng, 64))
        blocks.append((time.perf_counter() - start) / updates * 1000)
    return min(blocks)


def update_flops(name: str, skill: str = SKILL) -> float:
    """The floating-point operations of one update of a family's learner (its config's batch),
    as torch's ``FlopCounterMode`` counts them: the matrix products, forward and backward. A
    TD3 update whose actor waits (``policy_delay``) counts less: this is the mean of an even
    number of updates."""
    name = LEARNERS_OF.get(name, name)
    learner, obs_dim, act_dim = _learner(name, skill)
    rng = np.random.default_rng(0)
    buffer = _random_buffer(obs_dim, act_dim, rng)
    batch = LEARNERS[name][0](skill=skill).resolved().batch_size
    total, n = 0, 4
    for _ in range(n):
        with FlopCounterMode(display=False) as counter:
            learner.update(buffer.sample(rng, batch))
        total += counter.get_total_flops()
    return total / n


def gemm_gflops(m: int = 64, k: int = 300, n: int = 400, calls: int = 2000) -> float:
    """One thread's float32 matrix product of the update's largest shape (a batch of 64
    through the 300 -> 400 layer), in GFLOP/s: the best of 5 blocks of ``calls``."""
    a, b = torch.randn(m, k), torch.randn(k, n)
    for _ in range(100):
        a @ b
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(calls):
            a @ b
        best = min(best, (time.perf_counter() - start) / calls)
    return 2 * m * k * n / best / 1e9


def families_report(steps: int, repeats: int, skill: str = SKILL) -> list[str]:
    """Each actor-critic family's training on ``skill``, the learners' ``AdamStep`` against
    ``optimiser.step`` (the path before it), interleaved run by run, each side's best of
    ``repeats``; its update's FLOP/s as a share of the GEMM rate measured in the same run."""
    gemm = gemm_gflops()
    lines = [
        f"Every actor-critic family on {skill}, one thread, {steps} steps a run, best of "
        f"{repeats}; env-steps per CPU-second of the loop, optimiser.step -> AdamStep; the "
        f"update's FLOP/s against one thread's GEMM (64x300 @ 300x400 float32): {gemm:.1f} "
        "GFLOP/s, measured now:"
    ]
    for name in ACTOR_CRITIC:
        before, after = [], []
        for _ in range(repeats):
            before.append(ours_timed(steps, name, skill, reference=True))
            after.append(ours_timed(steps, name, skill))
        old = max(before, key=lambda t: t.steps_per_cpu_s)
        new = max(after, key=lambda t: t.steps_per_cpu_s)
        update_s = new.parts["update"] / new.steps
        flops = update_flops(name, skill)
        outside = 1 - new.parts["update"] / new.loop_s
        lines.append(
            f"  {name:7s} {old.steps_per_cpu_s:6.1f} -> {new.steps_per_cpu_s:6.1f} env-steps/CPU-s "
            f"({new.steps_per_cpu_s / old.steps_per_cpu_s:.2f}x); update {update_s * 1e3:.2f} ms, "
            f"{flops / 1e6:.0f} MFLOP, {flops / update_s / 1e9:.1f} GFLOP/s = "
            f"{flops / update_s / 1e9 / gemm:.0%} of GEMM; outside the update {outside:.0%} of "
            "a step"
        )
    return lines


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
    model.learn(total_timesteps=1)  # the warm-up step, as ours: setup is not training
    start = time.perf_counter()
    model.learn(total_timesteps=steps - 1, reset_num_timesteps=False)
    return (steps - 1) / (time.perf_counter() - start)


def run_bench_train(steps: int = 2000, repeats: int = 3) -> str:
    """Each side's best of ``repeats`` runs, interleaved so that a slow spell of the machine
    hits both (as ``bench-sim``'s best of 3)."""
    torch.set_num_threads(1)
    # The first optimiser imports torch._dynamo (about 1.4 s): pay it before either timing.
    # Both clocks start after the first environment step and stop when the loop ends (ours
    # after its validation choice and curve too, reported apart).
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])
    lines = families_report(steps, repeats)
    ours: list[LoopTimes] = []
    sb3 = []
    for _ in range(repeats):
        ours.append(ours_timed(steps))
        sb3.append(sb3_steps_per_s(steps))
    best = max(ours, key=lambda t: t.steps_per_s)
    rates = [t.steps_per_s for t in ours]
    per_step = {k: v / best.steps * 1000 for k, v in best.parts.items()}
    other = best.loop_s / best.steps * 1000 - sum(per_step.values())
    updates = {name: update_ms(name) for name in ("ddpg", "td3", "sac")}
    return "\n".join(
        [
            *lines,
            f"DDPG training on {SKILL}, one thread, {steps} steps per run, one update per step, "
            f"best of {repeats} runs; the loop alone, after one warm-up step each:",
            f"  ours: {max(rates):8.1f} env-steps/s  (runs: {_runs(rates)})",
            f"  SB3:  {max(sb3):8.1f} env-steps/s  (runs: {_runs(sb3)})",
            f"  ratio ours / SB3: {max(rates) / max(sb3):.2f}x",
            "  where a step of ours goes (ms): "
            + ", ".join(f"{k} {v:.2f}" for k, v in per_step.items())
            + f", the rest {other:.2f}",
            f"  after our loop (not in the rate): validation {best.validation_s:.1f} s, "
            f"curve {best.curve_s:.1f} s (20 episodes a snapshot here; the protocol's 200 and "
            "100)",
            "One update alone (shoot-goalie's config, batch 64, best of 5 x 300): "
            + ", ".join(f"{name} {ms:.2f} ms" for name, ms in updates.items())
            + f"; TD3 / DDPG {updates['td3'] / updates['ddpg']:.2f}x, "
            f"SAC / DDPG {updates['sac'] / updates['ddpg']:.2f}x",
        ]
    )


def _runs(values: list[float]) -> str:
    return ", ".join(f"{v:.1f}" for v in values)
