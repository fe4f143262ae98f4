"""The SAC family's controllers, NumPy only (no torch): the mean action (the actor of
``baselines.actor_critic.policy``: the mean head is named as TD3's action layer) and a draw from the
policy.

A draw is tanh(mean + std x eps) with eps from a generator seeded by the episode's seed, so an
episode's actions depend on its seed alone and the records are reproducible; it is computed in
float64 and rounded to float32 once, as the deterministic actor is (the same on every CPU).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines.actor_critic.actor_file import read_actor_file
from baselines.actor_critic.policy import (
    COMPUTE,
    ROWS,
    ActorPolicy,
    actor_features,
    load_actor,
    padded_blocks,
    sent_action,
)
from benchmark.core.errors import BadInput

SAMPLE_STREAM = 7  # the draws' generator: the episode's seed and this stream number
MODES = ("mean", "sampled")


class SampledPolicy(ActorPolicy):
    """A shipped SAC actor acting by draws from its policy, one generator per episode."""

    batchable = False  # each episode draws from its own generator (``reset``)

    def __init__(self, skill, weights, kick="continuous", obs_scale=None):
        super().__init__(skill, weights, kick, obs_scale)
        for k in ("log_std.weight", "log_std.bias", "log_std_bounds"):
            if k not in weights:
                raise ValueError(f"a SAC actor has {k}; this one does not")
        self._log_std = {
            "w_t": np.ascontiguousarray(np.asarray(weights["log_std.weight"], np.float32).T),
            "b": np.asarray(weights["log_std.bias"], np.float32),
        }
        self._log_std = {k: v.astype(COMPUTE) for k, v in self._log_std.items()}
        self._bounds = tuple(float(b) for b in weights["log_std_bounds"])
        self._rng = np.random.default_rng([0, SAMPLE_STREAM])

    def reset(self, seed: int | None = None) -> None:
        self._rng = np.random.default_rng([0 if seed is None else seed, SAMPLE_STREAM])

    def act(self, obs: np.ndarray) -> np.ndarray:
        single = np.ndim(obs) == 1
        mean, log_std = self._heads(self._rows(obs))
        eps = self._rng.standard_normal(mean.shape)
        out = self._drawn(mean, log_std, eps)
        return out[0] if single else out

    def lanes(self, n: int) -> SampledLanes:
        """``n`` episodes side by side, each drawing from its own generator."""
        return SampledLanes(self, n)

    def _rows(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        if self.obs_scale is not None:
            x = (x / self.obs_scale).astype(np.float32)
        return (x[None] if x.ndim == 1 else x).astype(COMPUTE)

    def _heads(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The mean and the clipped log standard deviation for rows of observations."""
        h = actor_features(self._w64, rows, lambda a, w_t: a @ w_t)
        mean = h @ self._w64["out.weight"] + self._w64["out.bias"]
        log_std = np.clip(h @ self._log_std["w_t"] + self._log_std["b"], *self._bounds)
        return mean, log_std

    def _drawn(self, mean: np.ndarray, log_std: np.ndarray, eps: np.ndarray) -> np.ndarray:
        out = np.tanh(mean + np.exp(log_std) * eps).astype(np.float32)
        return sent_action(out, self._kick_index, self.kick)


class SampledLanes:
    """A sampled SAC actor over ``n`` episodes side by side: each lane's generator is seeded
    by its episode's seed, as ``SampledPolicy.reset`` seeds one, and draws that lane's noise
    only; the heads run on the lanes' rows in the deterministic actor's blocks (``padded_blocks``:
    in float64 a kernel's summation order changes no float32 action,
    ``baselines/actor_critic/policy``), so each lane plays as the policy alone would."""

    def __init__(self, policy: SampledPolicy, n: int):
        self.policy = policy
        self._rngs = [np.random.default_rng([0, SAMPLE_STREAM]) for _ in range(n)]

    def reset(self, lane: int, seed: int | None = None) -> None:
        self._rngs[lane] = np.random.default_rng([0 if seed is None else seed, SAMPLE_STREAM])

    def act(self, lanes, obs: np.ndarray) -> np.ndarray:
        policy, means, log_stds = self.policy, [], []
        for _, n, block in padded_blocks(policy._rows(obs), ROWS):
            mean, log_std = policy._heads(block)
            means.append(mean[:n])
            log_stds.append(log_std[:n])
        mean, log_std = np.concatenate(means), np.concatenate(log_stds)
        eps = np.stack([self._rngs[k].standard_normal(mean.shape[1]) for k in lanes])
        return policy._drawn(mean, log_std, eps)

    def episode_notes(self, lane: int) -> dict[str, object]:
        return {}


def load_sac_actor(path: str | Path, skill: str, mode: str = "mean") -> ActorPolicy:
    """A SAC ``actor.npz``: its mean action, or (``sampled``) draws from its policy."""
    policy = load_actor(path, skill)
    if mode == "mean":
        return policy
    if mode not in MODES:
        raise BadInput(f"a SAC controller acts in mode {' or '.join(MODES)}, not {mode!r}")
    weights = read_actor_file(Path(path))  # the log-std head, which load_actor leaves out
    try:
        return SampledPolicy(skill, weights, policy.kick, policy.obs_scale)
    except ValueError as err:
        raise BadInput(f"{path}: {err}") from None
