"""The paper's demonstration transitions for DDPG (paper §III-C, design §4).

go-to-ball: the ball straight ahead of the robot, the action "drive straight forward".
turn-and-shoot: the robot facing the goal centre, the action "no rotation, no dribble, full kick".
shoot-goalie has none.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from benchmark.core.atomic import write_atomic
from benchmark.core.errors import BadInput
from benchmark.core.seeds import DEMO_SEED_BASE
from benchmark.skills.registry import SKILLS, skill_class, skill_spec

DEMO_TRANSITIONS = 10_000  # paper §IV-A


@dataclass
class Demonstrations:
    """Transitions as arrays of equal length, plus how the episodes behind them ended."""

    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_obs: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    episodes: int
    """complete episodes (the last one, cut at the budget, is not counted)"""
    successes: int
    """successful complete episodes"""

    def __len__(self) -> int:
        return len(self.reward)

    @property
    def cut(self) -> bool:
        """Whether the last transition ends a cut-off episode rather than a complete one."""
        return bool(len(self)) and not (self.terminated[-1] or self.truncated[-1])


def generate_demonstrations(
    skill: str,
    n_transitions: int = DEMO_TRANSITIONS,
    profile: str = "default",
    seed: int = DEMO_SEED_BASE,
) -> Demonstrations:
    """Play the skill's demonstration policy until ``n_transitions`` transitions are recorded.

    The last episode is cut off where the count is reached (its final transition is neither
    terminated nor truncated, as in any replay buffer filled to a budget).
    """
    demo_action = skill_spec(skill).demo_action
    if demo_action is None:
        having = [s.name for s in SKILLS.values() if s.demo_action is not None]
        raise BadInput(
            f"{skill!r} has no demonstrations (the paper gives them for {' and '.join(having)})"
        )
    if n_transitions < 1:
        raise BadInput(f"n_transitions must be >= 1, got {n_transitions}")
    env = skill_class(skill)(profile=profile)
    action = np.asarray(demo_action, dtype=np.float32)

    def start(episode: int) -> np.ndarray:  # one seed, then the episode stream it starts
        return env.reset(seed=seed if episode == 0 else None, options={"demo": True})[0]

    return _record(env, n_transitions, start, lambda obs: action)


def _record(
    env: gym.Env,
    n_transitions: int,
    start: Callable[[int], np.ndarray],
    act: Callable[[np.ndarray], np.ndarray],
) -> Demonstrations:
    """Steps ``env`` with ``act`` until ``n_transitions`` transitions are recorded, starting
    episode ``i`` (from 0) with ``start(i)``."""
    rows: list[tuple] = []
    episodes = successes = 0
    obs = start(0)
    while len(rows) < n_transitions:
        action = act(obs)
        next_obs, reward, terminated, truncated, info = env.step(action)
        rows.append((obs, action, reward, next_obs, terminated, truncated))
        obs = next_obs
        if terminated or truncated:
            episodes += 1
            successes += bool(info["success"])
            obs = start(episodes)
    o, a, r, n, te, tr = zip(*rows, strict=True)
    return Demonstrations(
        obs=np.stack(o),
        action=np.stack(a),
        reward=np.asarray(r),
        next_obs=np.stack(n),
        terminated=np.asarray(te),
        truncated=np.asarray(tr),
        episodes=episodes,
        successes=successes,
    )


def record_controller(
    skill: str,
    controller,
    n_transitions: int,
    profile: str = "default",
    seed: int = DEMO_SEED_BASE,
) -> Demonstrations:
    """Transitions of a controller (any object with ``reset(seed)`` and ``act(obs)``) playing
    the skill from its ordinary starting states, episode ``i`` on seed ``seed + i``, until
    ``n_transitions`` are recorded; the last episode is cut off as in
    ``generate_demonstrations``."""
    if n_transitions < 1:
        raise BadInput(f"n_transitions must be >= 1, got {n_transitions}")
    env = skill_class(skill)(profile=profile)

    def start(episode: int) -> np.ndarray:
        controller.reset(seed + episode)
        return env.reset(seed=seed + episode)[0]

    def act(obs: np.ndarray) -> np.ndarray:
        return np.asarray(controller.act(obs), dtype=np.float32)

    return _record(env, n_transitions, start, act)


def save_demonstrations(demos: Demonstrations, path: str | Path) -> None:
    """Write the transitions as one ``.npz``, atomically (temp file, then rename)."""
    if Path(path).suffix != ".npz":
        raise BadInput(f"demonstrations are written as .npz, got {path}")
    write_atomic(
        path,
        lambda tmp: np.savez_compressed(
            tmp,
            obs=demos.obs,
            action=demos.action,
            reward=demos.reward,
            next_obs=demos.next_obs,
            terminated=demos.terminated,
            truncated=demos.truncated,
            episodes=demos.episodes,
            successes=demos.successes,
        ),
    )


def load_demonstrations(path: str | Path) -> Demonstrations:
    """The transitions written by ``save_demonstrations``."""
    with np.load(path) as data:
        return Demonstrations(
            obs=data["obs"],
            action=data["action"],
            reward=data["reward"],
            next_obs=data["next_obs"],
            terminated=data["terminated"],
            truncated=data["truncated"],
            episodes=int(data["episodes"]),
            successes=int(data["successes"]),
        )
