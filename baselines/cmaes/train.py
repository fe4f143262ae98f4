"""CMA-ES over linear policies (paper §III-C, §IV-A): 16 candidates x 1000 generations.

Read top to bottom: the config, how one batch of candidates plays its episodes, and the
ask / evaluate / tell loop with its checkpoints. Every candidate of a generation plays the same
``episodes_per_candidate`` episodes, whose seeds come from the run seed and the generation and
lie in the training range; fitness is the mean episode return (the environments' rewards,
unchanged). pycma draws from a ``RandomState`` of its own (``randn`` option, ``seed=nan``), so
it neither seeds nor reads numpy's global generator, and a pickled strategy resumes exactly.
A run is exactly ``generations`` generations: pycma's termination tests are never consulted.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

import cma
import numpy as np

from baselines.cmaes.config import CmaesConfig
from baselines.cmaes.policy import LinearPolicy, linear_actions, n_params, unflatten
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.seeds import TRAIN_VALIDATION_BASE, train_validation_seeds
from benchmark.core.workers import fork_pool, worker_context
from benchmark.skills import skill_spec
from benchmark.skills.rollout import Worlds, play_on_batched_world
from benchmark.training.runs import (
    POLICY,
    VALIDATION,
    open_run,
    run_progress,
    save_checkpoint,
    write_log,
)
from benchmark.training.snapshots import generation_name

LOG_HEADER = [
    "generation",
    "evaluations",
    "fitness_best",
    "fitness_mean",
    "fitness_worst",
    "success_rate",
    "sigma",
    "best_so_far",
    "wall_s",
    "sim_s",
    "policy_s",
    "cma_s",
    "cpu_s",  # the run's training CPU seconds so far, its pool's workers' included
]


def generation_seeds(config: CmaesConfig, generation: int) -> np.ndarray:
    """The episode seeds every candidate of a generation plays (training range only)."""
    rng = np.random.default_rng([config.seed, generation])
    return rng.integers(0, TRAIN_VALIDATION_BASE, config.episodes_per_candidate)


# -- playing episodes ----------------------------------------------------------------------


def play_candidates(
    skill: str,
    profile: str,
    thetas: np.ndarray,
    seeds: np.ndarray,
    randomise_seed: int | None = None,
    world: str = "reference",
    worlds: Worlds | None = None,
) -> dict[str, np.ndarray | float]:
    """Every candidate (row of ``thetas``) plays every seed, all episodes in lockstep, on
    ``worlds``' environments (a training keeps one across its generations).

    Returns ``returns`` and ``success`` of shape (candidates, seeds), and the seconds spent in
    the simulator (``sim_s``) and in the policy (``policy_s``).
    """
    m, e = len(thetas), len(seeds)
    n = m * e
    w, b = unflatten(skill, thetas)
    w, b = np.repeat(w, e, axis=0), np.repeat(b, e, axis=0)
    scales = np.asarray(skill_spec(skill).obs_scales)
    worlds = Worlds() if worlds is None else worlds
    if world == "batched":
        return _play_on_batched_world(skill, profile, w, b, scales, seeds, worlds)
    envs = worlds.envs(skill, profile, n, randomise_seed)
    obs = np.stack([envs[k].reset(seed=int(seeds[k % e]))[0] for k in range(n)])
    returns = np.zeros(n)
    success = np.zeros(n, dtype=bool)
    active = np.arange(n)
    sim_s = policy_s = 0.0
    while active.size:
        t0 = time.perf_counter()
        actions = linear_actions(w[active], b[active], scales, obs[active])
        t1 = time.perf_counter()
        still = []
        for a, k in zip(actions, active, strict=True):
            obs[k], reward, terminated, truncated, info = envs[k].step(a)
            returns[k] += reward
            if terminated or truncated:
                success[k] = info["success"]
            else:
                still.append(k)
        active = np.asarray(still, dtype=int)
        sim_s += time.perf_counter() - t1
        policy_s += t1 - t0
    return {
        "returns": returns.reshape(m, e),
        "success": success.reshape(m, e),
        "sim_s": sim_s,
        "policy_s": policy_s,
    }


def _play_on_batched_world(skill, profile, w, b, scales, seeds, worlds: Worlds) -> dict:
    """``play`` with episode k (candidate k // e, seed k % e; ``w`` and ``b`` one row per
    episode) as a scene of a BatchedWorld."""
    e = len(seeds)
    policy_s = 0.0

    def act(index: np.ndarray, obs: np.ndarray) -> np.ndarray:
        nonlocal policy_s
        t = time.perf_counter()
        actions = linear_actions(w[index], b[index], scales, obs)
        policy_s += time.perf_counter() - t
        return actions

    start = time.perf_counter()
    episodes = [(k, int(seeds[k % e])) for k in range(len(w))]
    records = play_on_batched_world(skill, profile, act, episodes, len(episodes), worlds)
    total_s = time.perf_counter() - start
    return {
        "returns": np.array([r["return"] for r in records]).reshape(-1, e),
        "success": np.array([r["success"] for r in records]).reshape(-1, e),
        "sim_s": total_s - policy_s,
        "policy_s": policy_s,
    }


def _play_job(args: tuple) -> dict:
    cpu = time.process_time()
    played = play_candidates(*args, worlds=worker_context())
    return {**played, "cpu_s": time.process_time() - cpu}  # a worker's CPU, for the log


def play_all(
    pool,
    workers: int,
    config: CmaesConfig,
    thetas: np.ndarray,
    seeds: np.ndarray,
    randomise_seed: int | None = None,
    worlds: Worlds | None = None,
) -> dict:
    """``play_candidates`` on ``config``'s skill, profile and world, split by candidates over
    the pool's workers (same numbers for any split); the pool's workers play on their own
    copies of the worlds it was made with, and without a pool ``worlds`` plays."""
    setting = (config.skill, config.profile)
    if pool is None:
        return play_candidates(*setting, thetas, seeds, randomise_seed, config.world, worlds)
    parts = np.array_split(np.arange(len(thetas)), workers)
    jobs = [(*setting, thetas[p], seeds, randomise_seed, config.world) for p in parts if p.size]
    results = pool.map(_play_job, jobs)
    return {
        "returns": np.concatenate([r["returns"] for r in results]),
        "success": np.concatenate([r["success"] for r in results]),
        "sim_s": sum(r["sim_s"] for r in results),
        "policy_s": sum(r["policy_s"] for r in results),
        "workers_cpu_s": sum(r["cpu_s"] for r in results),
    }


# -- the strategy --------------------------------------------------------------------------


def new_strategy(config: CmaesConfig) -> cma.CMAEvolutionStrategy:
    off = float("inf")
    return cma.CMAEvolutionStrategy(
        np.zeros(n_params(config.skill)),
        config.sigma0,
        {
            "popsize": config.population,
            "seed": np.nan,  # pycma must not seed numpy's global generator ...
            "randn": np.random.RandomState(config.seed).randn,  # ... it draws from its own
            "maxiter": config.generations,
            # A run is `generations` long: no stopping test may end it (nor would we ask).
            "tolfun": 0,
            "tolfunhist": 0,
            "tolfunrel": 0,
            "tolflatfitness": off,
            "tolx": 0,
            "tolstagnation": off,
            "tolxstagnation": False,
            "tolconditioncov": off,
            "tolfacupx": off,
            "tolupsigma": off,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        },
    )


def _policy(config: CmaesConfig, theta: np.ndarray, **metadata: Any) -> LinearPolicy:
    return LinearPolicy(
        config.skill,
        theta,
        {"family": config.family, "skill": config.skill, "seed": config.seed, **metadata},
    )


def _validate(pool, workers: int, config: CmaesConfig, thetas: np.ndarray) -> dict:
    seeds = np.asarray(train_validation_seeds(config.validation_episodes))
    return play_all(pool, workers, config, thetas, seeds)


def train(
    config: CmaesConfig,
    run: Path,
    resume: bool = False,
    workers: int = 2,
    *,
    show: bool = True,
    on_validation: Callable[[int, float], None] | None = None,
) -> dict[str, Any]:
    """Run (or resume) a training into the folder ``run``; returns the shipped policy's summary.
    With ``config.validate_every``, ``on_validation(generation, rate)`` is told each of the
    mean's validation rates as it is measured (tuning's pruner)."""
    config = config.resolved()
    key = asdict(config)
    state = open_run(run, config.family, key, resume)
    if state is not None:
        write_log(run, LOG_HEADER, state["rows"])  # drop rows logged after the checkpoint
    else:
        state = {"es": new_strategy(config), "generation": 0, "best": None, "rows": []}
    es, rows = state["es"], state["rows"]
    progress = run_progress(
        config.family, config.skill, config.seed, config.generations, "gen",
        state["generation"], show,
    )  # fmt: skip
    worlds = Worlds()  # the training's environments, reused across its generations
    pool = fork_pool(workers, worlds) if workers > 1 else None
    try:
        cpu_s = _logged_cpu_s(rows)
        while state["generation"] < config.generations:
            g = state["generation"]
            cpu = time.process_time()
            start = time.perf_counter()
            thetas = np.asarray(es.ask())
            cma_s = time.perf_counter() - start
            seeds = generation_seeds(config, g)
            randomised = config.seed if config.randomise else None  # validation never does
            played = play_all(pool, workers, config, thetas, seeds, randomised, worlds)
            fitness = played["returns"].mean(axis=1)
            t = time.perf_counter()
            es.tell(list(thetas), (-fitness).tolist())  # pycma minimises
            cma_s += time.perf_counter() - t
            if cpu_s is not None:  # this process's and its workers', validation not counted
                cpu_s += time.process_time() - cpu + played.get("workers_cpu_s", 0.0)
            _keep_best(state, thetas, fitness, g)
            rows.append(
                {
                    "generation": g,
                    "evaluations": (g + 1) * config.population * config.episodes_per_candidate,
                    "fitness_best": f"{fitness.max():.4f}",
                    "fitness_mean": f"{fitness.mean():.4f}",
                    "fitness_worst": f"{fitness.min():.4f}",
                    "success_rate": f"{played['success'].mean():.4f}",
                    "sigma": f"{es.sigma:.6g}",
                    "best_so_far": f"{state['best']['fitness']:.4f}",
                    "wall_s": f"{time.perf_counter() - start:.4f}",
                    "sim_s": f"{played['sim_s']:.4f}",
                    "policy_s": f"{played['policy_s']:.4f}",
                    "cma_s": f"{cma_s:.5f}",
                    "cpu_s": "" if cpu_s is None else f"{cpu_s:.2f}",
                }
            )
            state["generation"] = g + 1
            if config.validate_every and state["generation"] % config.validate_every == 0:
                rate = _validate_mean(pool, workers, config, run, state)
                if on_validation is not None:
                    on_validation(state["generation"], rate)
            if state["generation"] % config.checkpoint_every == 0 or g + 1 == config.generations:
                save_checkpoint(run, config.family, key, state)
                write_log(run, LOG_HEADER, rows)
            progress.advance(
                1, f"best {fitness.max():.2f} mean {fitness.mean():.2f} sigma {es.sigma:.3g}"
            )
        progress.close()
        return _finish(pool, workers, config, run, state)
    finally:
        if pool is not None:
            pool.close()


def _keep_best(state: dict, thetas: np.ndarray, fitness: np.ndarray, generation: int) -> None:
    """The best candidate so far, updated with this generation's."""
    top = int(np.argmax(fitness))
    if state["best"] is None or fitness[top] > state["best"]["fitness"]:
        state["best"] = {
            "theta": thetas[top].copy(),
            "fitness": float(fitness[top]),
            "generation": generation,
        }


def _logged_cpu_s(rows: list[dict]) -> float | None:
    """The CPU seconds a resumed run's log reached (0 for a new run); None where a row from
    before ``cpu_s`` was logged leaves it unknown, and it stays unknown."""
    for row in rows:
        row.setdefault("cpu_s", "")
    if not rows:
        return 0.0
    return float(rows[-1]["cpu_s"]) if rows[-1]["cpu_s"] != "" else None


def _validate_mean(pool, workers: int, config: CmaesConfig, run: Path, state: dict) -> float:
    """The strategy's mean on the validation episodes, added to the run's curve (its state, so
    that a resumed run keeps it, and ``validation.json``, as an actor-critic run's snapshots
    are); its success rate."""
    played = _validate(pool, workers, config, np.asarray(state["es"].mean)[None])
    successes = int(played["success"][0].sum())
    curve = state.setdefault("curve", {})
    curve[generation_name(state["generation"])] = successes
    validation = {"episodes": config.validation_episodes, "policy": "mean", "successes": curve}
    write_text_atomic(run / VALIDATION, json.dumps(validation, indent=1) + "\n")
    return successes / config.validation_episodes


def _finish(pool, workers: int, config: CmaesConfig, run: Path, state: dict) -> dict[str, Any]:
    """Decide on validation seeds whether the mean or the best-so-far ships; write both."""
    es, best = state["es"], state["best"]
    candidates = {"mean": np.asarray(es.mean, dtype=np.float64), "best": best["theta"]}
    played = _validate(pool, workers, config, np.stack(list(candidates.values())))
    validation = {
        name: {
            "success_rate": float(played["success"][i].mean()),
            "mean_return": float(played["returns"][i].mean()),
        }
        for i, name in enumerate(candidates)
    }
    # Success decides (it is what the benchmark measures), then return; the mean wins a tie.
    chosen = max(
        candidates,
        key=lambda n: (validation[n]["success_rate"], validation[n]["mean_return"], n == "mean"),
    )
    common = {
        "generations": state["generation"],
        "training_config": asdict(config),
        "validation": {
            "episodes": config.validation_episodes,
            "seeds": f"{TRAIN_VALIDATION_BASE}+i",
            **validation,
        },
    }
    for name, theta in candidates.items():
        extra = {"best_generation": best["generation"], "fitness": best["fitness"]}
        policy = _policy(config, theta, source=name, **(extra if name == "best" else {}), **common)
        write_text_atomic(run / f"policy_{name}.json", policy.to_json())
    shipped = _policy(config, candidates[chosen], source=chosen, chosen_by="validation", **common)
    write_text_atomic(run / POLICY, shipped.to_json())
    return {"chosen": chosen, **validation[chosen], "validation": validation}


def train_run(
    config: CmaesConfig,
    run: Path,
    resume: bool = False,
    workers: int = 2,
    on_validation: Callable[[int, float], None] | None = None,
) -> str:
    """The family's trainer (``baselines.family.Family.trainer``): one run, its summary line."""
    if workers < 1:
        raise BadInput(f"--workers must be >= 1, got {workers}")
    config = config.resolved()
    result = train(config, run, resume=resume, workers=workers, on_validation=on_validation)
    val = result["validation"]
    return (
        f"{config.family} {config.skill} seed {config.seed}: {config.generations} generations -> "
        f"{run}; validation ({config.validation_episodes} training-seed episodes): mean "
        f"policy {val['mean']['success_rate']:.3f}, best-so-far "
        f"{val['best']['success_rate']:.3f}; ships the {result['chosen']}"
    )
