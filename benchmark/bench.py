"""``bench-sim``: environment throughput against the bare pymunk engine, measured in one run.

Figures are ratios against a reference measured in the same process, so they travel between
machines better than absolute numbers.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pymunk._chipmunk import lib as cp

from benchmark.sim import World, make_params
from benchmark.skills import SKILLS, skill_class
from benchmark.skills.vector import SSLVectorEnv

KICK_PROBABILITY = 0.02  # ours: shooting skills kick about every 50 steps in the benchmark
REPEATS = 3  # each figure is the best of this many runs: the machine's noise only slows runs


@dataclass(frozen=True)
class Throughput:
    env_steps_per_s: float
    sim_s_per_wall_s: float


def bench_actions(skill: str, shape: tuple[int, ...], n: int, seed: int = 0) -> np.ndarray:
    """Fixed pseudo-random actions; the shooting skills kick now and then and keep the ball."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, (n, *shape)).astype(np.float32)
    if skill != "go-to-ball":
        a[..., 0] *= 0.3  # turn slowly enough to keep the ball most of the time
        a[..., -1] = np.where(rng.random(a.shape[:-1]) < KICK_PROBABILITY, 1.0, -1.0)
        if skill == "turn-and-shoot":
            a[..., 1] = 1.0
    return a


def bare_engine_steps_per_s(n_steps: int) -> dict[str, float]:
    """Control steps (4 substeps each) per second of the go-to-ball scene's pymunk space alone."""
    world = World(make_params("ideal"), seed=0)
    world.place_robot(-3.0, 0.0, 0.0)
    world.place_ball(2.0, 1.0, 1.0, 0.5)
    world.control.velocity = (1.0, 0.2)
    dt = world.params.timing.control_dt_s / world.params.timing.substeps
    substeps = world.params.timing.substeps
    space = world.space
    start = time.perf_counter()
    for _ in range(n_steps):
        for _ in range(substeps):
            space.step(dt)
    public = n_steps / (time.perf_counter() - start)
    ptr = space._space
    start = time.perf_counter()
    for _ in range(n_steps):
        for _ in range(substeps):
            cp.cpSpaceStep(ptr, dt)
    raw = n_steps / (time.perf_counter() - start)
    return {"Space.step": public, "cpSpaceStep": raw}


def single_throughput(skill: str, profile: str, n_steps: int) -> Throughput:
    env = skill_class(skill)(profile=profile)
    actions = bench_actions(skill, env.action_space.shape, n_steps)
    env.reset(seed=0)
    sim_s = 0.0
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            sim_s += info["time_s"]
            env.reset()
    wall = time.perf_counter() - start
    sim_s += env.world.time_s
    return Throughput(n_steps / wall, sim_s / wall)


def batched_throughput(skill: str, profile: str, n_envs: int, n_steps: int) -> Throughput:
    venv = SSLVectorEnv(skill, n_envs, profile)
    actions = bench_actions(skill, venv.action_space.shape, n_steps)
    venv.reset(seed=0)
    sim_s = 0.0
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, infos = venv.step(a)
        sim_s += float(infos["time_s"][terminated | truncated].sum())
    wall = time.perf_counter() - start
    sim_s += sum(e.world.time_s for e in venv.envs)
    return Throughput(n_envs * n_steps / wall, sim_s / wall)


def _best(runs: list[Throughput]) -> Throughput:
    return max(runs, key=lambda r: r.env_steps_per_s)


def run_bench(n_steps: int = 20_000, n_envs: int = 64, profiles=("ideal", "default")) -> str:
    """The report as text: one row per (skill, profile, single/batched) and the reference."""
    runs = [bare_engine_steps_per_s(n_steps) for _ in range(REPEATS)]
    bare = {key: max(r[key] for r in runs) for key in runs[0]}
    ref = bare["Space.step"]
    lines = [
        "reference: bare pymunk, go-to-ball scene, 4 substeps per control step",
        f"  Space.step loop   {bare['Space.step']:>10,.0f} control steps/s",
        f"  cpSpaceStep loop  {bare['cpSpaceStep']:>10,.0f} control steps/s",
        "",
        f"{'skill':<16}{'profile':<9}{'mode':<12}{'env-steps/s':>12}{'sim s/wall s':>14}"
        f"{'bare/env':>10}",
    ]
    batched_steps = max(1, n_steps // n_envs)
    for skill in SKILLS:
        for profile in profiles:
            single = [single_throughput(skill, profile, n_steps) for _ in range(REPEATS)]
            batched = [
                batched_throughput(skill, profile, n_envs, batched_steps) for _ in range(REPEATS)
            ]
            for mode, result in (("single", _best(single)), (f"batch {n_envs}", _best(batched))):
                lines.append(
                    f"{skill:<16}{profile:<9}{mode:<12}{result.env_steps_per_s:>12,.0f}"
                    f"{result.sim_s_per_wall_s:>14,.0f}{ref / result.env_steps_per_s:>10.2f}"
                )
    lines.append("")
    lines.append("bare/env: how many times slower than the bare Space.step loop (goal: <= 5).")
    lines.append(
        "Shooting skills play a kicked ball out inside one env step: compare sim s/wall s."
    )
    return "\n".join(lines)
