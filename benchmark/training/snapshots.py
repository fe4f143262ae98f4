"""Which snapshots a run ships: every actor snapshot it saved plays the training-side validation
episodes (seeds from 900,000 on, never evaluation seeds). The **final** snapshot becomes the
run's actor (``actor.npz``), as the paper evaluates final policies (§IV-B); the one with the
most successes (the later of equals) ships beside it as ``best.npz`` when it is another
snapshot. Runs before issue 51 shipped their best as ``actor.npz`` and no final one
(``validation.json`` without ``"actor"``: ``actor_snapshot``). Any family that saves
snapshots uses it.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from benchmark.core.atomic import write_atomic, write_text_atomic
from benchmark.core.seeds import train_validation_seeds
from benchmark.skills.rollout import Worlds, auto_world, run_episodes
from benchmark.training.runs import ACTOR, BEST, VALIDATION

SNAPSHOTS = "snapshots"
# scenes of one BatchedWorld: a validation of 200 episodes plays in two (the harness: 250)
BATCHED_BATCH = 100


def play_one_threaded(
    skill: str, profile: str, controller, episodes, worlds: Worlds | None = None
) -> list[dict]:
    """``run_episodes`` as the harness plays a cell: on ``auto_world`` (the batched world where
    it is the faster, with the reference's records bit for bit), and BLAS on one thread. A run
    validates beside other runs, and a second BLAS thread only fights them for the cores (an
    actor's block is 32 rows). Measured: two TD3 attack runs validating side by side, each with
    OpenBLAS's default of 2 threads, spent as much CPU in the BLAS threads as in their main
    threads. The records are the same either way (the actor computes in float64:
    ``baselines/actor_critic/policy``)."""
    batched = auto_world(skill, controller) == "batched"
    with threadpool_limits(1, user_api="blas"):
        if batched:
            return run_episodes(
                skill, profile, controller, episodes, BATCHED_BATCH, world="batched", worlds=worlds
            )
        return run_episodes(skill, profile, controller, episodes, worlds=worlds)


def snapshot_step(name: str) -> int:
    """The training step of a snapshot's file name (``step00010000.npz``: 10,000)."""
    return int(name.removeprefix("step").split(".")[0])


def generation_name(generation: int) -> str:
    """A CMA-ES validation curve's entry for its mean after ``generation`` generations."""
    return f"generation{generation:06d}"


def curve_point(name: str) -> int:
    """The step or generation a validation curve's entry is of: an actor-critic's snapshot
    (``step00010000.npz``) or CMA-ES's mean (``generation000050``)."""
    if name.startswith("generation"):
        return int(name.removeprefix("generation"))
    return snapshot_step(name)


def actor_snapshot(validation: dict[str, Any]) -> str:
    """The snapshot a run's ``actor.npz`` holds, from its ``validation.json``: the final one,
    or, in a run from before final policies shipped, the best (``chosen``)."""
    return validation["final"] if validation.get("actor") == "final" else validation["chosen"]


def is_unstable(validation: dict[str, Any], drop: float = 0.10) -> bool:
    """Whether the final snapshot's validation rate lies more than ``drop`` below the best's
    (the fair-race issue's flag): a run whose training did not hold what it reached."""
    counts, n = validation["successes"], validation["episodes"]
    final = max(counts, key=snapshot_step)
    return (counts[validation["chosen"]] - counts[final]) / n > drop


def snapshot_files(run: Path) -> list[Path]:
    """A run's actor snapshots, in step order (``snapshots/step00010000.npz``)."""
    return sorted((run / SNAPSHOTS).glob("step*.npz"))


def snapshot_successes(
    path: Path,
    skill: str,
    profile: str,
    load: Callable[[Path], Any],
    episodes: int,
    worlds,
    show: bool = False,
) -> int:
    """How many of the ``episodes`` validation episodes the snapshot at ``path`` wins."""
    pairs = list(enumerate(train_validation_seeds(episodes)))
    records = play_one_threaded(skill, profile, load(path), pairs, worlds)
    successes = sum(bool(r["success"]) for r in records)
    if show:
        print(f"validation: {path.name} {successes}/{episodes}", flush=True)
    return successes


def choose_snapshot(
    run: Path,
    skill: str,
    profile: str,
    load: Callable[[Path], Any],
    validation_episodes: int,
    show: bool = True,
    measured: dict[str, int] | None = None,
) -> dict[str, Any]:
    """Play every snapshot (``load(path)`` is its controller) on the validation episodes; the
    final one becomes ``actor.npz``, and the most successful (``chosen``) ``best.npz`` when it
    is another. ``measured``: the successes of snapshots already validated (a training
    validates each as it saves it), which are not played again. What was measured is written
    to ``validation.json`` and returned."""
    successes = {}
    worlds = Worlds()  # every snapshot plays on the same environments
    for path in snapshot_files(run):
        if measured and path.name in measured:
            successes[path.name] = measured[path.name]
            continue
        successes[path.name] = snapshot_successes(
            path, skill, profile, load, validation_episodes, worlds, show
        )
    chosen = max(successes, key=lambda name: (successes[name], name))
    final = max(successes, key=snapshot_step)
    shipped = {ACTOR: final} if chosen == final else {ACTOR: final, BEST: chosen}
    for target, name in shipped.items():
        data = (run / SNAPSHOTS / name).read_bytes()
        write_atomic(run / target, lambda p, data=data: Path(p).write_bytes(data))
    if chosen == final:  # actor.npz is the best too (and a stale best.npz goes)
        (run / BEST).unlink(missing_ok=True)
    result = {
        "episodes": validation_episodes,
        "successes": successes,
        "chosen": chosen,
        "final": final,
        "actor": "final",
    }
    write_text_atomic(run / VALIDATION, json.dumps(result, indent=1) + "\n")
    return result
