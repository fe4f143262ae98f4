"""Intervals at the level of runs for a paired value that exists on some episodes only (a time
difference, over the episodes both sides solved): the mean over run pairs of each pair's mean,
each side's runs drawn on their own, then each pair's values. Small pure functions over arrays,
as ``stats`` (tested on known values)."""

from __future__ import annotations

import math
import warnings

import numpy as np

from benchmark.core.resampling import resampled_means
from benchmark.core.stats import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED


def run_pairs_resampled_means(
    pairs: dict[tuple[int, int], np.ndarray],
    runs_a: int,
    runs_b: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """The resampled statistic behind ``run_pairs_interval`` (``BOOTSTRAP_RESAMPLES`` of
    them), for a caller that averages it over strata (skills) before taking the interval."""
    means = np.full((BOOTSTRAP_RESAMPLES, runs_a, runs_b), np.nan)
    for (i, j), values in sorted(pairs.items()):
        if values.size:
            means[:, i, j] = resampled_means(np.asarray(values, float), rng, BOOTSTRAP_RESAMPLES)
    pick_a = rng.integers(0, runs_a, (BOOTSTRAP_RESAMPLES, runs_a))
    pick_b = rng.integers(0, runs_b, (BOOTSTRAP_RESAMPLES, runs_b))
    drawn = np.take_along_axis(means, pick_a[:, :, None], axis=1)
    drawn = np.take_along_axis(drawn, pick_b[:, None, :], axis=2)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a resample of empty pairs only: nan
        return np.nanmean(drawn.reshape(BOOTSTRAP_RESAMPLES, -1), axis=1)


def run_pairs_mean(pairs: dict[tuple[int, int], np.ndarray]) -> float:
    """The mean over run pairs of each pair's mean (a pair with no values left out)."""
    means = [v.mean() for v in pairs.values() if v.size]
    return float(np.mean(means)) if means else math.nan


def run_pairs_interval(
    pairs: dict[tuple[int, int], np.ndarray],
    runs_a: int,
    runs_b: int,
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Interval of ``run_pairs_mean``: the mean over run pairs (A's run i, B's run j) of each
    pair's mean paired value (a time difference over the episodes both solved), at the level
    of runs. Each resample draws A's runs and B's runs with replacement on their own, and
    within each drawn pair its values; a pair with no values (no episode both solved) is left
    out of its resample's mean. With B a single run this is the stratified bootstrap over
    runs and episodes (``run_level_interval``); pooling the pairs' episodes instead gave
    intervals 4.6x too narrow (issue 52). Percentile bootstrap."""
    if not any(v.size for v in pairs.values()):
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    stats = run_pairs_resampled_means(pairs, runs_a, runs_b, rng)
    stats = stats[~np.isnan(stats)]
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return float(low), float(high)


def strata_run_pairs_interval(
    strata: list[tuple[dict[tuple[int, int], np.ndarray], int, int]],
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """(point, low, high) of the mean over strata (skills) of each stratum's
    ``run_pairs_mean``: each resample draws every stratum's runs and episodes as
    ``run_pairs_interval`` does, the strata themselves fixed."""
    if not strata or any(not any(v.size for v in p.values()) for p, _, _ in strata):
        return math.nan, math.nan, math.nan
    point = float(np.mean([run_pairs_mean(p) for p, _, _ in strata]))
    rng = np.random.default_rng(seed)
    stats = np.mean([run_pairs_resampled_means(p, a, b, rng) for p, a, b in strata], axis=0)
    stats = stats[~np.isnan(stats)]
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return point, float(low), float(high)
