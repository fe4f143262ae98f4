"""Exploration noise, n-step returns and the replay buffer whose demonstration part is never
overwritten (DDPG from demonstrations, Vecerik et al. 2017)."""

from __future__ import annotations

from typing import Any

import numpy as np


class OUNoise:
    """x <- x + theta (mu - x) dt + sigma sqrt(dt) N(0, 1), per action dimension.

    ``reset`` (every episode) draws x from the stationary distribution of this discretisation,
    variance sigma^2 dt / (1 - (1 - theta dt)^2), so that an episode of one step (a shot) is
    explored as much as a long one.
    """

    def __init__(self, dim: int, theta: float, mu: float, sigma: float, dt: float, rng):
        self.dim, self.theta, self.mu, self.sigma, self.dt, self.rng = (
            dim,
            theta,
            mu,
            sigma,
            dt,
            rng,
        )
        self.x = np.full(dim, mu)

    @property
    def stationary_std(self) -> float:
        a = 1.0 - self.theta * self.dt
        return self.sigma * np.sqrt(self.dt / (1.0 - a * a))

    def reset(self) -> None:
        self.x = self.mu + self.stationary_std * self.rng.standard_normal(self.dim)

    def __call__(self) -> np.ndarray:
        self.x = (
            self.x
            + self.theta * (self.mu - self.x) * self.dt
            + self.sigma * np.sqrt(self.dt) * self.rng.standard_normal(self.dim)
        )
        return self.x


def n_step_transitions(
    reward: np.ndarray, next_obs: np.ndarray, terminated: bool, n: int, gamma: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One episode's n-step returns, as DDPG from demonstrations (Vecerik et al. 2017) uses.

    For step i: R = sum_{k<m} gamma^k r_{i+k}, the observation m steps on (m = n, or fewer at
    the episode's end), and the discount gamma^m that multiplies its value in the target, 0 when
    the episode terminated there. A time-limit truncation or a cut-off episode keeps gamma^m:
    only ``terminated`` ends a return.
    """
    length = len(reward)
    returns = np.zeros(length, np.float64)
    for k in range(min(n, length)):
        returns[: length - k] += gamma**k * reward[k:]
    last = np.minimum(np.arange(length) + n, length)  # one past the last step summed
    discount = gamma ** (last - np.arange(length)).astype(np.float64)
    if terminated:
        discount[last == length] = 0.0
    return returns.astype(np.float32), next_obs[last - 1], discount.astype(np.float32)


class ReplayBuffer:
    """Transitions in preallocated arrays; the first ``n_demo`` slots hold the demonstrations
    and are never overwritten: the agent's transitions cycle through the rest.

    A transition is (obs, action, n-step return, the observation n steps on, the discount of its
    value). ``sample`` draws ``demo_fraction`` of a batch from the demonstrations and the rest
    from the agent's part, or uniformly over both when ``demo_fraction`` is None.
    """

    FIELDS = ("obs", "action", "reward", "next_obs", "discount")

    def __init__(self, size: int, obs_dim: int, act_dim: int, demo_fraction: float | None = None):
        self.size, self.n_demo, self.count, self.cursor = size, 0, 0, 0
        self.demo_fraction = demo_fraction
        self.obs = np.zeros((size, obs_dim), np.float32)
        self.action = np.zeros((size, act_dim), np.float32)
        self.reward = np.zeros(size, np.float32)
        self.next_obs = np.zeros((size, obs_dim), np.float32)
        self.discount = np.zeros(size, np.float32)

    def add_demonstrations(self, obs, action, reward, next_obs, discount) -> None:
        n = len(reward)
        for name, value in zip(self.FIELDS, (obs, action, reward, next_obs, discount), strict=True):
            getattr(self, name)[:n] = value
        self.n_demo = self.count = self.cursor = n

    def add(self, obs, action, reward, next_obs, discount) -> None:
        """Append transitions (arrays with a leading batch axis), wrapping past the demos."""
        for j in range(len(reward)):
            i = self.cursor
            self.obs[i], self.action[i], self.reward[i] = obs[j], action[j], reward[j]
            self.next_obs[i], self.discount[i] = next_obs[j], discount[j]
            self.cursor = i + 1 if i + 1 < self.size else self.n_demo
            self.count = min(self.count + 1, self.size)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
        agent = self.count - self.n_demo
        if self.demo_fraction is None or not self.n_demo or not agent:
            idx = rng.integers(0, self.count, n)
        else:
            n_demo = round(self.demo_fraction * n)
            idx = np.concatenate(
                [
                    rng.integers(0, self.n_demo, n_demo),
                    rng.integers(self.n_demo, self.count, n - n_demo),
                ]
            )
        return tuple(getattr(self, name)[idx] for name in self.FIELDS)

    def state(self) -> dict[str, Any]:
        filled = {name: getattr(self, name)[: self.count].copy() for name in self.FIELDS}
        return {"n_demo": self.n_demo, "count": self.count, "cursor": self.cursor, **filled}

    def load(self, state: dict[str, Any]) -> None:
        self.n_demo, self.count, self.cursor = state["n_demo"], state["count"], state["cursor"]
        for name in self.FIELDS:
            getattr(self, name)[: self.count] = state[name]


def demonstration_transitions(demos, n: int, gamma: float) -> tuple[np.ndarray, ...]:
    """The demonstrations as n-step transitions, episode by episode (the cut-off last one
    bootstraps like a truncation)."""
    ends = np.flatnonzero(demos.terminated | demos.truncated) + 1
    if not len(ends) or ends[-1] != len(demos):
        ends = np.append(ends, len(demos))
    parts = []
    for start, stop in zip(np.concatenate([[0], ends[:-1]]), ends, strict=True):
        returns, after, discount = n_step_transitions(
            demos.reward[start:stop],
            demos.next_obs[start:stop],
            bool(demos.terminated[stop - 1]),
            n,
            gamma,
        )
        parts.append((demos.obs[start:stop], demos.action[start:stop], returns, after, discount))
    return tuple(np.concatenate(column) for column in zip(*parts, strict=True))


def return_ends(
    terminated: bool,
    truncated: bool,
    action: np.ndarray,
    kick_index: int | None,
    shot_in_flight: str,
) -> bool:
    """Whether an episode's last step zeroes the value after it: a termination, or with
    ``shot_in_flight`` "terminal" a time-limit cut on the step that kicked (the ball still rolling;
    the robot has no decision left, and the kick's reward is the shot's whole outcome)."""
    kicked = kick_index is not None and action[kick_index] > 0
    return terminated or (truncated and kicked and shot_in_flight == "terminal")
