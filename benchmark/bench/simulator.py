"""``bench-sim``: environment throughput against the bare pymunk engine, measured in one run.

Figures are ratios against references measured in the same process, so they travel between
machines better than absolute numbers: the bare engine stepping one scene, and N scenes side by
side in one space (the engine's ceiling for N scenes: no Python per scene at all), beside our
``BatchedWorld`` layout (N scenes overlaid in spaces of ``SCENES_PER_SPACE``) stepped bare.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pymunk

from benchmark.sim import World, make_params
from benchmark.sim import chipmunk as cp
from benchmark.sim.batched import BatchedWorld
from benchmark.sim.field import make_wall, robot_vertices, wall_segments
from benchmark.skills import SKILLS, skill_class
from benchmark.skills.vector import SSLVectorEnv

SCENE_COUNTS = (16, 64, 256)  # the batched world's sizes the issue of record asks about
KICK_PROBABILITY = 0.02  # ours: shooting skills kick about every 50 steps in the benchmark
REPEATS = 3  # each figure is the best of this many runs: the machine's noise only slows runs
SHOT_STEP_DIVISOR = 8  # ours: the shooting skills' batched vector env runs 1/8 of the steps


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
    ptr = cp.handle(space)
    start = time.perf_counter()
    for _ in range(n_steps):
        for _ in range(substeps):
            cp.step_space(ptr, dt)
    raw = n_steps / (time.perf_counter() - start)
    return {"Space.step": public, "cpSpaceStep": raw}


def _side_by_side_space(n: int) -> pymunk.Space:
    """N go-to-ball scenes 20 m apart in one space, moving (robot driven, ball rolling)."""
    p = make_params("ideal")
    r, b = p.robot, p.ball
    space = pymunk.Space()
    space.iterations = p.timing.solver_iterations
    space.collision_slop = p.timing.collision_slop_m
    cols = math.ceil(math.sqrt(n))
    for i in range(n):
        dx, dy = 20.0 * (i % cols), 15.0 * (i // cols)
        for a, c in wall_segments(p.field, dx, dy):
            space.add(make_wall(space.static_body, a, c, p))
        moment = pymunk.moment_for_circle(r.mass_kg, 0.0, r.radius_m)
        robot = pymunk.Body(r.mass_kg, moment)
        robot.position = (dx - 3.0, dy)
        shape = pymunk.Poly(robot, robot_vertices(r.radius_m, r.front_m, r.arc_vertices))
        control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        control.position = robot.position
        control.velocity = (1.0, 0.2)
        drive = pymunk.PivotJoint(control, robot, (0, 0), (0, 0))
        drive.max_bias, drive.max_force = 0.0, r.mass_kg * r.max_accel_mps2
        turn = pymunk.GearJoint(control, robot, 0.0, 1.0)
        turn.max_bias, turn.max_force = 0.0, moment * r.max_alpha_radps2
        ball = pymunk.Body(b.mass_kg, pymunk.moment_for_circle(b.mass_kg, 0, b.radius_m))
        ball.position, ball.velocity = (dx + 2.0, dy + 1.0), (1.0, 0.5)
        carpet = pymunk.PivotJoint(space.static_body, ball, (0, 0), (0, 0))
        carpet.max_bias, carpet.max_force = 0.0, b.mass_kg * b.roll_decel_mps2
        space.add(robot, shape, control, drive, turn, ball, pymunk.Circle(ball, b.radius_m))
        space.add(carpet)
    return space


def _step_spaces(spaces: list[pymunk.Space], n_steps: int, substeps: int, dt: float) -> float:
    ptrs = [cp.handle(space) for space in spaces]
    start = time.perf_counter()
    for _ in range(n_steps):
        for ptr in ptrs:
            for _ in range(substeps):
                cp.step_space(ptr, dt)
    return time.perf_counter() - start


def bare_scenes_steps_per_s(n: int, n_steps: int) -> dict[str, float]:
    """Scene-steps per second of n scenes, physics only: side by side in one space, and in a
    BatchedWorld's overlaid spaces (its drive and carpet joints set as the step sets them)."""
    timing = make_params("ideal").timing
    dt = timing.control_dt_s / timing.substeps
    side = _side_by_side_space(n)
    batch = BatchedWorld(make_params("ideal"), n)
    rng = np.random.default_rng(0)
    for i in range(n):
        batch.place_robot(i, rng.uniform(-5, 5), rng.uniform(-4, 4), 0.0)
        batch.place_ball(i, rng.uniform(-5, 5), rng.uniform(-4, 4), 1.0, 0.5)
        batch.controls[i].velocity = (1.0, 0.2)
    steps = max(20, n_steps // n)
    return {
        "side by side": n * steps / _step_spaces([side], steps, timing.substeps, dt),
        "overlaid": n * steps / _step_spaces(batch.spaces, steps, timing.substeps, dt),
    }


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


def batched_throughput(
    skill: str, profile: str, n_envs: int, n_steps: int, batched: bool | None = None
) -> Throughput:
    """``n_steps`` steps of an SSLVectorEnv of ``n_envs`` (on a BatchedWorld where the skill
    has one, unless ``batched`` says otherwise)."""
    venv = SSLVectorEnv(skill, n_envs, profile, batched=batched)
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
                batched_throughput(skill, profile, n_envs, batched_steps, batched=False)
                for _ in range(REPEATS)
            ]
            for mode, result in (("single", _best(single)), (f"batch {n_envs}", _best(batched))):
                lines.append(
                    f"{skill:<16}{profile:<9}{mode:<12}{result.env_steps_per_s:>12,.0f}"
                    f"{result.sim_s_per_wall_s:>14,.0f}{ref / result.env_steps_per_s:>10.2f}"
                )
    lines += ["", _world_report(n_steps, profiles)]
    lines.append("")
    lines.append("bare/env: how many times slower than the bare Space.step loop (goal: <= 5).")
    lines.append(
        "Shooting skills play a kicked ball out inside one env step: compare sim s/wall s."
    )
    return "\n".join(lines)


def _world_report(n_steps: int, profiles: tuple[str, ...]) -> str:
    """The batched world at each scene count: env-steps/s, its ratio to a single environment
    of the same skill and profile, and how many times slower than the bare engine stepping the
    same number of scenes side by side in one space (all measured here)."""
    lines = [
        "batched world (SSLVectorEnv on a BatchedWorld) against the bare engine, N scenes:",
        f"{'N':>5}{'bare side by side':>19}{'bare overlaid':>15}   scene-steps/s, physics only",
    ]
    bare = {}
    for n in SCENE_COUNTS:
        runs = [bare_scenes_steps_per_s(n, n_steps) for _ in range(REPEATS)]
        bare[n] = {key: max(r[key] for r in runs) for key in runs[0]}
        lines.append(f"{n:>5}{bare[n]['side by side']:>19,.0f}{bare[n]['overlaid']:>15,.0f}")
    lines += [
        "",
        f"{'skill':<16}{'profile':<9}{'N':>5}{'env-steps/s':>13}{'x single':>10}{'bare/env':>10}",
    ]
    for skill in SKILLS:
        for profile in profiles:
            single = _best([single_throughput(skill, profile, n_steps) for _ in range(REPEATS)])
            for n in SCENE_COUNTS:
                steps = max(20, n_steps // n)
                if not skill_class(skill).one_step_decisions:
                    # a vector step lasts as long as its longest shot: fewer make the same rate
                    steps = max(20, steps // SHOT_STEP_DIVISOR)
                runs = [
                    batched_throughput(skill, profile, n, steps, batched=True)
                    for _ in range(REPEATS)
                ]
                world = _best(runs).env_steps_per_s
                lines.append(
                    f"{skill:<16}{profile:<9}{n:>5}{world:>13,.0f}"
                    f"{world / single.env_steps_per_s:>10.2f}"
                    f"{bare[n]['side by side'] / world:>10.2f}"
                )
    lines.append(
        "x single: batched world / one environment (goal >= 2); bare/env: the bare engine's "
        "N scenes side by side / the batched world (goal <= 3). The shooting skills' batched "
        "world is one scene per space (SSLVectorEnv(batched=True); their default is the Worlds)."
    )
    return "\n".join(lines)
