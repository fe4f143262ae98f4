"""TD3 and DDPG from demonstrations (paper §III-B, §IV-A, Table I): the training loop, read top
to bottom. DDPG, TD3 and td3-dr are configs of this one trainer (``baselines/td3/config.py``,
``baselines/ddpg/config.py``).

Act (uniformly at random for the first ``random_steps``, then the actor plus Ornstein-Uhlenbeck
noise), update once per step (``learner``), store each episode whole when it ends (n-step
returns, ``replay``), snapshot the actor every ``snapshot_every`` steps, checkpoint at the first
episode end after every ``checkpoint_every`` steps; at the end, the final snapshot is the run's
actor and the one that succeeds most on training-side validation episodes ships beside it
(``benchmark.training.snapshots``), and every snapshot is measured for the learning curve. A
checkpoint holds everything (networks, targets, optimisers, noise and generator states, the
buffer, the counters, the log), and it is taken between episodes, so a resumed run continues
exactly where an uninterrupted one would.

Targets bootstrap through time-limit truncations (only ``terminated`` zeroes a discount), and
each episode's first observation comes from ``reset``, never from a previous episode's step.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from baselines.actor_critic.actor_file import write_actor_file
from baselines.actor_critic.config import ActorCriticConfig
from baselines.actor_critic.diagnostics import critic_diagnostics, probe_states, write_diagnostics
from baselines.actor_critic.learner import Learner
from baselines.actor_critic.policy import load_actor, sent_action
from baselines.actor_critic.replay import (
    OUNoise,
    ReplayBuffer,
    demonstration_transitions,
    n_step_transitions,
    return_ends,
)
from baselines.actor_critic.tracking import Tracker
from benchmark.core.atomic import write_atomic, write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.seeds import TRAIN_VALIDATION_BASE
from benchmark.sim.randomisation import Randomisation
from benchmark.skills import skill_class, skill_spec
from benchmark.skills.demonstrations import generate_demonstrations, record_controller
from benchmark.skills.rollout import Worlds
from benchmark.training.learning_curve import write_curve
from benchmark.training.runs import (
    CONFIG,
    open_run,
    run_progress,
    save_checkpoint,
    write_log,
)
from benchmark.training.snapshots import (
    SNAPSHOTS,
    choose_snapshot,
    snapshot_step,
    snapshot_successes,
)

LOG_HEADER = [
    "episode", "step", "return", "success", "length", "end_reason", "wall_s", "cpu_s"
]  # fmt: skip


@dataclass(frozen=True)
class Algorithm:
    """What a family plugs into this loop: its learner (``Learner``'s interface: ``explore``,
    ``update``, ``act``, ``q``, ``state``/``load``, ``actor_arrays``) and how a saved snapshot
    becomes the controller that validation and the curve play."""

    learner: type
    load_actor: Callable[[Path, str], Any]


TD3 = Algorithm(Learner, load_actor)
"""DDPG, TD3 and td3-dr: the deterministic actor and its target, explored with OU noise"""
EARLY_CHECKPOINT_STEPS = 2_000  # ours: a run's first checkpoint, at most this many steps in


def input_scale(config: ActorCriticConfig) -> np.ndarray | None:
    """What the networks divide each observation by (None: they read it raw)."""
    if config.obs_scale == "raw":
        return None
    return np.asarray(skill_spec(config.skill).obs_scales, np.float32)


def run_clock(rows: list[dict[str, Any]]) -> tuple[float, float]:
    """(wall, CPU) seconds the run's log had reached: 0 for a new run, and for a log written
    before cpu_s was kept (whose wall_s restarted with each process) nothing to add to."""
    if not rows or not rows[-1].get("cpu_s"):
        return 0.0, 0.0
    return float(rows[-1]["wall_s"]), float(rows[-1]["cpu_s"])


def save_actor(path: Path, learner: Learner, config: ActorCriticConfig, step: int) -> None:
    """The actor's weights with what a controller needs to act as in training (skill, kick,
    the input scale)."""
    arrays = learner.actor_arrays()
    meta = {"skill": np.array(config.skill), "kick": np.array(config.kick)}
    if (scale := input_scale(config)) is not None:
        meta["obs_scale"] = scale
    write_atomic(path, lambda p: write_actor_file(p, {"step": np.array(step), **meta, **arrays}))


def demonstrations(config: ActorCriticConfig, demonstrator: Callable[[str], Any] | None):
    """The run's demonstration episodes: the paper's scripted ones, or the hand-coded skill's
    whole episodes (``demo_source``)."""
    if config.demo_source == "paper":
        return generate_demonstrations(config.skill, config.demonstrations, config.profile)
    if demonstrator is None:
        raise BadInput(
            f"demo_source = handcoded needs a demonstrator: train it as a family "
            f"(python -m benchmark train {config.family} --skill {config.skill})"
        )
    return record_controller(
        config.skill, demonstrator(config.skill), config.demonstrations, config.profile
    )


def episode_row(
    counters: dict, step: int, ep_return: float, length: int, info: dict, clock: tuple
) -> dict[str, Any]:
    """The log's row of an episode that just ended; ``clock``: the run's (wall, CPU) seconds
    of training so far."""
    return {
        "episode": counters["episode"],
        "step": step,
        "return": f"{ep_return:.4f}",
        "success": bool(info["success"]),
        "length": length,
        "end_reason": info["end_reason"],
        "wall_s": f"{clock[0]:.1f}",
        "cpu_s": f"{clock[1]:.1f}",
    }


def checkpoint_state(learner, buffer, rng, counters, rows, diagnostics) -> dict[str, Any]:
    """What a checkpoint holds besides the snapshots' validation counts."""
    return {
        "learner": learner.state(),
        "buffer": buffer.state(),
        "rng": rng.bit_generator.state,
        "counters": dict(counters),
        "rows": rows,
        "diagnostics": diagnostics,
    }


def restore(state: dict, learner, buffer, rng) -> tuple:
    """A checkpoint's ``state`` into ``learner``, ``buffer`` and ``rng``; its counters, log
    rows, diagnostics and validation counts."""
    learner.load(state["learner"])
    buffer.load(state["buffer"])
    rng.bit_generator.state = state["rng"]
    rows = state["rows"]
    for row in rows:  # a checkpoint from before cpu_s was logged
        row.setdefault("cpu_s", "")
    validated = dict(state.get("validated", {}))  # a checkpoint from before: at the end
    return state["counters"], rows, state["diagnostics"], validated


def train(
    config: ActorCriticConfig,
    run: Path,
    resume: bool = False,
    show: bool = True,
    algorithm: Algorithm = TD3,
    demonstrator: Callable[[str], Any] | None = None,
    tensorboard: Path | None = None,
    on_validation: Callable[[int, float], None] | None = None,
) -> dict[str, Any]:
    """Run (or resume) a training into the folder ``run``; ``demonstrator(skill)`` is the
    controller whose episodes are the demonstrations of ``demo_source = handcoded`` (the
    registry's hand-coded one, ``Family.trainer_options``); ``tensorboard``: a folder for its
    TensorBoard log (``tracking``); ``on_validation(step, rate)``: told each snapshot's
    validation rate as it is measured (tuning prunes a trial there by raising).

    One function on purpose, as CleanRL writes an algorithm: the loop reads top to bottom in
    the order a step happens, and its parts that need none of its state are the functions
    above."""
    torch.set_num_threads(1)  # two one-thread runs side by side use the cores best
    config = config.resolved()
    # first: a missing tensorboard package fails before anything is trained
    tracker = Tracker(tensorboard, config.diagnostics_every)
    key = asdict(config)
    env = skill_class(config.skill)(profile=config.profile)
    if config.randomise:
        env.randomise(Randomisation(), config.seed)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    kick_index = type(env).kick_index
    family = config.family
    scale = input_scale(config)

    def seen(obs: np.ndarray) -> np.ndarray:
        """The observation as the networks read it."""
        return obs if scale is None else (obs / scale).astype(np.float32)

    probes = {name: seen(obs) for name, obs in probe_states(config.skill, config.profile).items()}
    learner = algorithm.learner(config, obs_dim, act_dim)
    buffer = ReplayBuffer(config.buffer_size, obs_dim, act_dim, config.demo_fraction)
    rng = np.random.default_rng([config.seed, 1])
    noise = OUNoise(act_dim, config.ou_theta, config.ou_mu, config.ou_sigma, config.ou_dt, rng)
    counters = {"step": 0, "episode": 0}
    rows: list[dict[str, Any]] = []
    diagnostics: list[dict[str, Any]] = []
    validated: dict[str, int] = {}  # each snapshot's validation successes, by file name
    validation_worlds = Worlds()

    def load_snapshot(path: Path):
        return algorithm.load_actor(path, config.skill)

    state = open_run(run, family, key, resume)
    if state is not None:
        counters, rows, diagnostics, validated = restore(state, learner, buffer, rng)
        write_log(run, LOG_HEADER, rows)
        write_diagnostics(run, diagnostics)
    else:
        write_text_atomic(run / CONFIG, json.dumps({**key, "family": family}, indent=1) + "\n")
        if config.demonstrations:
            demos = demonstrations(config, demonstrator)
            demos = dataclasses.replace(demos, obs=seen(demos.obs), next_obs=seen(demos.next_obs))
            buffer.add_demonstrations(
                *demonstration_transitions(demos, config.n_step, config.gamma)
            )
    (run / SNAPSHOTS).mkdir(exist_ok=True)

    def episode_seed() -> int:
        return int(rng.integers(0, TRAIN_VALIDATION_BASE))

    progress = run_progress(
        family, config.skill, config.seed, config.total_steps, "step", counters["step"], show
    )
    # wall_s and cpu_s count the run's training so far over every process that trained it
    # (a resumed run adds its own to what the checkpoint's log reached), so that a run's
    # compute is what its processes spent, not the calendar time between them; a killed
    # process's time after its last checkpoint is redone, and not counted twice.
    wall_before, cpu_before = run_clock(rows)
    start, cpu_start = time.perf_counter(), time.process_time()
    validating = [0.0, 0.0]  # wall and CPU s this process spent validating: not training
    obs = seen(env.reset(seed=episode_seed())[0])
    noise.reset()
    episode: list[tuple] = []
    # The first checkpoint comes early, so that a run killed in its first minutes resumes.
    first = min(config.checkpoint_every, EARLY_CHECKPOINT_STEPS)
    ep_return, next_checkpoint = 0.0, counters["step"] + first
    while counters["step"] < config.total_steps:
        if counters["step"] < config.random_steps:
            action = rng.uniform(-1.0, 1.0, act_dim).astype(np.float32)
        else:
            action = learner.explore(obs, noise)
        next_obs, reward, terminated, truncated, info = env.step(
            sent_action(action, kick_index, config.kick)
        )
        next_obs = seen(next_obs)
        episode.append((obs, action, reward, next_obs))
        counters["step"] += 1
        ep_return += reward
        step = counters["step"]
        if step > config.learning_starts and buffer.count:
            tracker.update(step, learner.update(buffer.sample(rng, config.batch_size)))
        if step % config.snapshot_every == 0 or step == config.total_steps:
            # validated as it is saved (what validation.json and TensorBoard get), not after
            # training: the same numbers, a few per cent of a run's time, seen while it trains
            snapshot = run / SNAPSHOTS / f"step{step:08d}.npz"
            save_actor(snapshot, learner, config, step)
            wall, cpu = time.perf_counter(), time.process_time()
            validated[snapshot.name] = snapshot_successes(
                snapshot,
                config.skill,
                config.profile,
                load_snapshot,
                config.validation_episodes,
                validation_worlds,
                show,
            )
            validating[0] += time.perf_counter() - wall
            validating[1] += time.process_time() - cpu
            tracker.validated(step, validated[snapshot.name] / config.validation_episodes)
            if on_validation is not None:
                on_validation(step, validated[snapshot.name] / config.validation_episodes)
        if step % config.diagnostics_every == 0:
            diagnostics += critic_diagnostics(learner, probes, kick_index, step)
        if terminated or truncated:
            ends = return_ends(terminated, truncated, action, kick_index, config.shot_in_flight)
            # An episode enters the buffer whole: its n-step returns need all its rewards.
            ep_obs, ep_action, ep_reward, ep_next = (
                np.array(c) for c in zip(*episode, strict=True)
            )
            buffer.add(
                ep_obs,
                ep_action,
                *n_step_transitions(ep_reward, ep_next, ends, config.n_step, config.gamma),
            )
            counters["episode"] += 1
            clock = (
                wall_before + time.perf_counter() - start - validating[0],
                cpu_before + time.process_time() - cpu_start - validating[1],
            )
            rows.append(episode_row(counters, step, ep_return, len(episode), info, clock))
            tracker.episode(step, ep_return, len(episode), bool(info["success"]))
            episode, ep_return = [], 0.0
            if step >= next_checkpoint or step >= config.total_steps:
                # Between episodes: a resumed run starts the next episode exactly as this one.
                state = checkpoint_state(learner, buffer, rng, counters, rows, diagnostics)
                save_checkpoint(run, family, key, {**state, "validated": dict(validated)})
                write_log(run, LOG_HEADER, rows)
                write_diagnostics(run, diagnostics)
                next_checkpoint = step + config.checkpoint_every
            obs = seen(env.reset(seed=episode_seed())[0])
            noise.reset()
            recent = [r["success"] for r in rows[-100:]]
            progress.advance(
                0, f"episodes {counters['episode']} success {np.mean(recent):.2f} (last 100)"
            )
        else:
            obs = next_obs
        progress.advance(1)
    progress.close()
    write_log(run, LOG_HEADER, rows)
    write_diagnostics(run, diagnostics)
    wall_s, cpu_s = run_clock(rows)

    result = choose_snapshot(
        run,
        config.skill,
        config.profile,
        load_snapshot,
        config.validation_episodes,
        show,
        validated,
    )
    for name, successes in result["successes"].items():
        if name not in validated:  # validated after training (a run resumed from before)
            tracker.validated(snapshot_step(name), successes / config.validation_episodes)
    chosen, final = result["chosen"], result["final"]
    tracker.close()
    write_curve(run, config.skill, config.profile, load_snapshot, config.curve_episodes, show)
    return {
        "steps": counters["step"],
        "episodes": counters["episode"],
        "chosen": chosen,
        "final": final,
        "wall_s": wall_s,
        "cpu_s": cpu_s,
    }


def train_run(
    config: ActorCriticConfig,
    run: Path,
    resume: bool = False,
    workers: int = 1,
    algorithm: Algorithm = TD3,
    demonstrator: Callable[[str], Any] | None = None,
    tensorboard: Path | None = None,
    on_validation: Callable[[int, float], None] | None = None,
) -> str:
    """The DDPG and TD3 families' trainer (``baselines.family.Family.trainer``): one run on one
    thread (``workers`` is unused), its summary line."""
    config = config.resolved()
    result = train(
        config,
        run,
        resume=resume,
        algorithm=algorithm,
        demonstrator=demonstrator,
        tensorboard=tensorboard,
        on_validation=on_validation,
    )
    return (
        f"{config.family} {config.skill} seed {config.seed}: {result['steps']} steps, "
        f"{result['episodes']} episodes -> {run}; its actor: the final snapshot "
        f"{result['final']}, and the most successful on {config.validation_episodes} "
        f"training-seed episodes {result['chosen']} (best.npz, where it is another); "
        f"trained in {result['wall_s']:.0f} s ({result['steps'] / max(result['wall_s'], 1e-9):.1f}"
        f" steps/s, {result['cpu_s']:.0f} CPU s, validation and curve not counted)"
    )
