"""The bootstrap's draws, each made once: which indices a generator draws for a sample depends
on the generator's state and the sample's size alone, and the tables ask for the same draws
thousands of times. Every function here gives the numbers NumPy and SciPy give, to the bit."""

from __future__ import annotations

import functools

import numpy as np


@functools.lru_cache(maxsize=4)
def resample_indices(seed: int, n: int, resamples: int) -> np.ndarray:
    """The indices ``stats.bootstrap`` draws for one sample of ``n``: ``(resamples, n)``."""
    draws = np.random.default_rng(seed).integers(0, n, (resamples, n), dtype=np.int64)
    draws.flags.writeable = False
    return draws


@functools.lru_cache(maxsize=4)
def resample_counts(seed: int, n: int, resamples: int) -> np.ndarray:
    """How often each resample draws each index: ``(resamples, n)``, float64."""
    return _counts(resample_indices(seed, n, resamples))


def _counts(indices: np.ndarray) -> np.ndarray:
    resamples, n = indices.shape
    rows = np.arange(resamples, dtype=np.int64)[:, None] * n
    counts = np.bincount((indices + rows).ravel(), minlength=resamples * n)
    counts = counts.reshape(resamples, n).astype(np.float64)
    counts.flags.writeable = False
    return counts


class _Draws:
    """One ``rng.integers(0, n, (resamples, n))`` draw: its indices, the generator's
    state after it, and (made when first asked) how often each resample draws each index."""

    def __init__(self, indices: np.ndarray, end_state: dict) -> None:
        self.indices = indices
        self.end_state = end_state

    @functools.cached_property
    def counts(self) -> np.ndarray:
        return _counts(self.indices)


@functools.lru_cache(maxsize=16)
def _draws_from(state: tuple[int, int, int, int], n: int, resamples: int) -> _Draws:
    """The draw a PCG64 generator in ``state`` makes for a sample of ``n``: a pure function of
    its arguments, which the run-level intervals ask for again and again (their runs have 500
    episodes each, drawn in the same order)."""
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = _pcg64_state(state)
    indices = rng.integers(0, n, (resamples, n))
    indices.flags.writeable = False
    return _Draws(indices, rng.bit_generator.state)


def _state_key(rng: np.random.Generator) -> tuple[int, int, int, int]:
    state = rng.bit_generator.state
    if state["bit_generator"] != "PCG64":
        raise ValueError(f"the bootstrap draws from PCG64, not {state['bit_generator']}")
    return (state["state"]["state"], state["state"]["inc"], state["has_uint32"], state["uinteger"])


def _pcg64_state(key: tuple[int, int, int, int]) -> dict:
    return {
        "bit_generator": "PCG64",
        "state": {"state": key[0], "inc": key[1]},
        "has_uint32": key[2],
        "uinteger": key[3],
    }


def resampled_means(values: np.ndarray, rng: np.random.Generator, resamples: int) -> np.ndarray:
    """``values[rng.integers(0, n, (resamples, n))].mean(axis=1)`` to the bit, with
    ``rng`` moved on as that draw moves it. Whole numbers (successes, paired differences) sum
    exactly in any order, so their means come from the draw counts in one matrix product."""
    if values.size == 0:
        raise ValueError("cannot resample an empty sample")
    draws = _draws_from(_state_key(rng), values.size, resamples)
    rng.bit_generator.state = draws.end_state
    if sums_exactly(values):
        return (draws.counts @ values) / values.size
    return values[draws.indices].mean(axis=1)


def sums_exactly(values: np.ndarray) -> bool:
    """Whether every sum of draws from ``values`` is exact in any order: whole numbers whose
    largest possible sum stays within float64's integers."""
    return bool(np.all(values == np.trunc(values)) and np.abs(values).max() * values.size < 2**53)


def percentile_interval(stats: np.ndarray, confidence: float) -> tuple[float, float]:
    """``stats.bootstrap``'s percentile interval of its resampled statistics: SciPy's
    ``stats.quantile`` (Hyndman and Fan's type 7, ``method="linear"``), step for step."""
    y = np.sort(stats)
    alpha = np.float64((1 - confidence) / 2)
    p = np.array([alpha, 1 - alpha])
    n = np.float64(y.size)
    jg = p * n + (1 - p)
    jp1 = jg // 1
    j = jp1 - 1
    g = jg % 1
    g[j < 0] = 0
    j, jp1 = np.clip(j, 0.0, n - 1), np.clip(jp1, 0.0, n - 1)
    ci = (1 - g) * y[j.astype(np.int64)] + g * y[jp1.astype(np.int64)]
    return float(ci[0]), float(ci[1])
