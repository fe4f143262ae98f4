"""Playing episodes of a skill under a controller: the loop the harness, the hand-coded
threshold sweep and the trainers share. It knows skills and the controller protocol only.

An episode depends on its seed only (each reset builds a fresh world; controllers that act on
batches are memoryless, or keep each episode's memory in a lane of its own), so the records are
identical whatever the batch size. With ``world="batched"`` a skill that plays on a
``BatchedWorld`` (``plays_on_batched_world``) plays a memoryless controller's batch, or a
controller's lanes, as the scenes of one, one scene per space (``BATCHED_SCENES_PER_SPACE``):
there each scene is its own World's bit for bit (``benchmark.sim.batched``), so the records
are the reference's. Every shipped training uses the reference worlds (CMA-ES can train on the
batched one as a declared option, ``--world batched``).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmark.core.errors import BadInput
from benchmark.core.stats import wilson_interval
from benchmark.sim.randomisation import Randomisation
from benchmark.skills import skill_class
from benchmark.skills.batch import batched_envs, clip_actions

BATCH = 32  # ours: environments a memoryless controller acts on at once
# One scene per space: a scene then never moves between spaces, and each is its World's bit for
# bit; spaces shared by 4 step faster but part from the reference, rarely (docs/performance.md).
BATCHED_SCENES_PER_SPACE = 1
WORLDS = ("reference", "batched")
WORLD_CHOICES = ("auto", *WORLDS)  # auto: each skill's harness_world


class Worlds:
    """The environments and BatchedWorlds a run of plays reuses, owned by whoever plays them
    (a harness play and its workers, a CMA-ES training, a tuning) and gone with it.

    Building an environment costs about one and a half resets, and the harness's chunks would
    otherwise build one per episode; a reset with a seed rebuilds the world and reseeds
    everything, so a kept environment plays as a new one, and a kept BatchedWorld's scenes are
    each reset before they run again. A forked worker inherits its parent's ``Worlds`` and
    keeps its own copy from there.
    """

    def __init__(self) -> None:
        # by skill, profile, the training seed their worlds are randomised from (None: the
        # profile's own) and their constructor's options
        self._envs: dict[tuple[str, str, int | None, tuple], list] = {}
        # BatchedWorlds with their scenes' environments, by skill, profile and scenes
        self._batched: dict[tuple[str, str, int, int], tuple[list, object]] = {}

    def envs(
        self,
        skill: str,
        profile: str,
        n: int,
        randomise_seed: int | None = None,
        env_options: dict[str, Any] | None = None,
    ) -> list:
        """``n`` environments of a skill on a profile (randomised from ``randomise_seed``, if
        given; built with the skill's ``env_options``, e.g. shoot-goalie's ``goalie_y_m``),
        the kept ones first."""
        options = env_options or {}
        key = skill, profile, randomise_seed, tuple(sorted(options.items()))
        envs = self._envs.setdefault(key, [])
        while len(envs) < n:
            env = skill_class(skill)(profile=profile, **options)
            if randomise_seed is not None:  # tunings and trainings only, never the harness
                env.randomise(Randomisation(), randomise_seed)
            envs.append(env)
        return envs[:n]

    def batched(self, skill: str, profile: str, n: int) -> tuple[list, object]:
        """The BatchedWorld of ``n`` scenes (and its environments) for a skill and profile,
        built on first use (~3 ms a scene)."""
        key = skill, profile, n, BATCHED_SCENES_PER_SPACE
        if key not in self._batched:
            self._batched[key] = batched_envs(skill, n, profile, BATCHED_SCENES_PER_SPACE)
        return self._batched[key]


def plays_batched(controller) -> bool:
    """Whether a controller can play many episodes at once: memoryless (``batchable``), or with
    ``lanes`` that keep each episode's memory apart (a play of memoryless primitives)."""
    if getattr(controller, "batchable", False):
        return True
    make_lanes = getattr(controller, "lanes", None)
    return make_lanes is not None and make_lanes(1) is not None


def auto_world(skill: str, controller) -> str:
    """The world a cell plays on by default: the skill's ``harness_world`` (the batched world
    where it is the faster, with the reference's records bit for bit) for a controller that
    plays batched, the reference worlds for one with memory."""
    if not plays_batched(controller):
        return "reference"
    # an outside skill need not say (benchmark.skills.base.SSLSkillEnv)
    return getattr(skill_class(skill), "harness_world", "reference")


def checked_actions(skill: str, actions, slots: list[dict], clipped: list[bool]) -> np.ndarray:
    """The controller's actions for these episodes (one row per slot), refused in one line when
    one is NaN or infinite (naming its episode seed and step), and warned of once per call when
    one lies outside [-1, 1]: the environments clip it there, in training as in evaluation."""
    rows = np.asarray(actions, dtype=np.float64)
    if rows.ndim == 1:
        rows = rows[None]
    bad = ~np.isfinite(rows).all(axis=tuple(range(1, rows.ndim)))
    if bad.any():
        slot = slots[int(bad.nonzero()[0][0])]
        raise BadInput(
            f"{skill}: the controller returned a non-finite action at episode seed "
            f"{slot['seed']}, step {slot['steps'] + 1}: {rows[int(bad.nonzero()[0][0])].tolist()}"
        )
    if not clipped[0] and (np.abs(rows) > 1.0).any():
        clipped[0] = True
        warnings.warn(
            f"{skill}: the controller's actions outside [-1, 1] are clipped to it",
            stacklevel=3,
        )
    return rows


def note_episode(err: BaseException, skill: str, slots: list[dict]) -> None:
    """Add to an exception the controller raised where it raised: the skill, the episode seed
    and the step (its own traceback stays as it is, as the NaN error names them)."""
    first = slots[0]
    more = f" (one call for {len(slots)} episodes)" if len(slots) > 1 else ""
    err.add_note(
        f"{skill}: raised by the controller at episode seed {first['seed']}, step "
        f"{first['steps'] + 1}{more}"
    )


def run_episodes(
    skill: str,
    profile: str,
    controller,
    episodes: Sequence[tuple[int, int]],
    batch: int = BATCH,
    randomise_seed: int | None = None,
    world: str = "reference",
    env_options: dict[str, Any] | None = None,
    worlds: Worlds | None = None,
) -> list[dict]:
    """Play (episode index, seed) pairs; one record per episode, in the order given, on
    ``worlds``' environments (new ones if not given).

    A record holds ``episode, seed, steps, return, success, time_s, crossing_y, end_reason``,
    and whatever a controller with memory's ``episode_notes()`` (optional) gives at the
    episode's end. A controller without ``batchable = True`` has memory: it plays one episode
    at a time and is reset with each episode's seed, unless its ``lanes(n)`` (optional) gives
    an object that plays ``n`` episodes side by side, each lane with its own memory (a play
    of memoryless primitives). ``env_options`` go to the skill's constructor; the reference
    worlds play them (a BatchedWorld has one fixed scene layout).
    """
    env_cls = skill_class(skill)
    batchable = getattr(controller, "batchable", False)
    lanes = None
    if not batchable:
        make_lanes = getattr(controller, "lanes", None)
        lanes = make_lanes(min(batch, len(episodes))) if make_lanes and len(episodes) else None
        if lanes is None:
            batch = 1
    worlds = Worlds() if worlds is None else worlds
    if world not in WORLDS:
        raise ValueError(f"world must be one of {', '.join(WORLDS)}, got {world!r}")
    if env_options and world == "batched":
        raise ValueError("env_options play on the reference worlds only")
    on_batched = getattr(env_cls, "plays_on_batched_world", False)
    if world == "batched" and (batchable or lanes is not None) and on_batched:
        if randomise_seed is not None:
            raise ValueError("a BatchedWorld has one parameter set: it cannot randomise")
        if lanes is not None:
            return play_on_batched_world(skill, profile, None, episodes, batch, worlds, lanes)
        return play_on_batched_world(
            skill, profile, lambda _episodes, obs: controller.act(obs), episodes, batch, worlds
        )
    envs = worlds.envs(skill, profile, min(batch, len(episodes)), randomise_seed, env_options)
    return _play_on_envs(envs, skill, controller, episodes, lanes, reset_each=batch == 1)


def _play_on_envs(
    envs: list, skill: str, controller, episodes, lanes, reset_each: bool
) -> list[dict]:
    """``run_episodes`` on reference environments, one episode a slot: each slot takes the
    next pending episode when its own ends; one record per episode, in the order given.
    ``reset_each``: the controller is reset with each episode's seed (one at a time)."""
    batchable = getattr(controller, "batchable", False)
    # a controller with memory may note what it did in each episode (a play: the stage that
    # ended it), the records' extra fields
    notes = None if batchable or lanes else getattr(controller, "episode_notes", None)
    records: dict[int, dict] = {}
    pending = list(reversed(episodes))
    slots: list[dict | None] = [None] * len(envs)
    obs = np.zeros((len(envs), *envs[0].observation_space.shape), np.float32)

    def start(k: int) -> None:
        if not pending:
            slots[k] = None
            return
        index, seed = pending.pop()
        obs[k], _ = envs[k].reset(seed=seed)
        if lanes is not None:
            lanes.reset(k, seed)
        elif reset_each:
            controller.reset(seed)
        slots[k] = _open_record(index, seed)

    for k in range(len(envs)):
        start(k)
    clipped = [False]
    while any(s is not None for s in slots):
        active = [k for k, s in enumerate(slots) if s is not None]
        try:
            if batchable:
                actions = controller.act(obs[active])
            elif lanes is not None:
                actions = lanes.act(active, obs[active])
            else:
                actions = [controller.act(obs[active[0]])]
        except Exception as err:
            note_episode(err, skill, [slots[k] for k in active])
            raise
        checked_actions(skill, actions, [slots[k] for k in active], clipped)
        for a, k in zip(actions, active, strict=True):
            obs[k], reward, terminated, truncated, info = envs[k].step(a)
            slot = slots[k]
            slot["steps"] += 1
            slot["return"] += reward
            if terminated or truncated:
                records[slot["episode"]] = _close_record(
                    slot,
                    info["success"],
                    info["time_s"],
                    info.get("crossing_y"),
                    info["end_reason"],
                )
                if lanes is not None:
                    records[slot["episode"]].update(lanes.episode_notes(k))
                elif notes is not None:  # one episode at a time: the notes are this one's
                    records[slot["episode"]].update(notes())
                start(k)
    return [records[i] for i, _ in episodes]


def play_on_batched_world(
    skill: str,
    profile: str,
    act: Callable[[np.ndarray, np.ndarray], np.ndarray] | None,
    episodes: Sequence[tuple[int, int]],
    batch: int = BATCH,
    worlds: Worlds | None = None,
    lanes=None,
) -> list[dict]:
    """``run_episodes`` on a BatchedWorld of ``batch`` scenes: each world step, the scenes that
    take a decision ask ``act(episode indices, observations)`` for their actions (one row per
    index; the indices are those of ``episodes``, so a caller can give each episode its own
    policy), the busy ones (a shot on its way) play on (``benchmark.skills.batch``). Or
    ``lanes`` (a controller's ``lanes(n)`` for at least ``batch`` episodes) plays them instead
    of ``act``: scene k is its lane k, reset with each episode's seed, and the lane's
    ``episode_notes`` join the episode's record."""
    n = min(batch, len(episodes))
    envs, world = (Worlds() if worlds is None else worlds).batched(skill, profile, n)
    decisions = envs[0].batch_decisions(world, envs)
    records: dict[int, dict] = {}
    pending = list(reversed(episodes))
    slots: list[dict | None] = [None] * n
    running = np.zeros(n, dtype=bool)
    episode_of = np.zeros(n, dtype=np.intp)
    obs = np.zeros((n, *envs[0].observation_space.shape), np.float32)
    ask = lanes.act if lanes is not None else lambda scenes, rows: act(episode_of[scenes], rows)

    def start(k: int) -> None:
        running[k] = bool(pending)
        if not pending:
            slots[k] = None
            return
        index, seed = pending.pop()
        episode_of[k] = index
        obs[k], _ = envs[k].reset(seed=seed)
        decisions.start(k)
        if lanes is not None:
            lanes.reset(k, seed)
        slots[k] = _open_record(index, seed)

    for k in range(n):
        start(k)
    clipped = [False]
    while running.any():
        deciding = (running & decisions.deciding).nonzero()[0]
        if len(deciding):
            try:
                actions = np.asarray(ask(deciding, obs[deciding]), dtype=np.float64)
            except Exception as err:
                note_episode(err, skill, [slots[k] for k in deciding])
                raise
            checked_actions(skill, actions, [slots[k] for k in deciding], clipped)
            decisions.decide(deciding, clip_actions(actions))
        stepping = running.nonzero()[0]
        decisions.before_step(stepping)
        world.step(running)
        d = decisions.after_step(stepping)
        obs[d.scenes] = decisions.observe(d.scenes)
        ended = (d.terminated | d.truncated).tolist()
        for j, (k, reward) in enumerate(zip(d.scenes.tolist(), d.reward.tolist(), strict=True)):
            slot = slots[k]
            slot["steps"] += 1
            slot["return"] += reward
            if ended[j]:
                records[slot["episode"]] = _close_record(
                    slot, d.success[j], world.time_s[k], d.crossing_y[j], d.end_reason[j]
                )
                if lanes is not None:
                    records[slot["episode"]].update(lanes.episode_notes(k))
                start(k)
    return [records[i] for i, _ in episodes]


def _open_record(index: int, seed: int) -> dict:
    return {"episode": index, "seed": seed, "steps": 0, "return": 0.0}


def _close_record(slot: dict, success, time_s, crossing_y, end_reason) -> dict:
    """A finished episode's record (``crossing_y`` None or NaN: the ball crossed no goal line)."""
    return {
        **slot,
        "success": bool(success),
        "time_s": float(time_s),
        "crossing_y": math.nan if crossing_y is None else float(crossing_y),
        "end_reason": str(end_reason),
    }


@dataclass(frozen=True)
class Summary:
    """Episodes' success rate with its 95 % Wilson interval, and their mean time to success."""

    episodes: int
    successes: int
    success_rate: float
    ci95: tuple[float, float]
    mean_time_s: float
    """mean time of the successful episodes (NaN if none)"""


def summarise(records: list[dict]) -> Summary:
    ok = [r["time_s"] for r in records if r["success"]]
    n, k = len(records), len(ok)
    mean_time = float(np.mean(ok)) if ok else math.nan
    return Summary(n, k, k / n if n else math.nan, wilson_interval(k, n), mean_time)
