"""Statistics as small pure functions over arrays (tested on known values)."""

from __future__ import annotations

import functools
import math

import numpy as np

from benchmark.core.resampling import (
    percentile_interval,
    resample_counts,
    resample_indices,
    resampled_means,
    sums_exactly,
)

Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion; (nan, nan) when n is 0."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes}/{n}")
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At p = 0 or 1 the bound is exactly 0 or 1; rounding would leave it a hair inside.
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def mean_std(values: np.ndarray) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof = 1); nan where undefined."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan, math.nan
    std = float(values.std(ddof=1)) if values.size > 1 else math.nan
    return float(values.mean()), std


# -- paired comparisons and across-seed intervals (thin wrappers over SciPy) -------------------

BOOTSTRAP_RESAMPLES = (
    1_000  # ours: a 95 % percentile interval to about ±0.005 here, at 1 s per 80 pairs
)
BOOTSTRAP_SEED = 0  # ours: every interval reproducible from the data alone


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Exact two-sided McNemar p-value from the discordant pairs (a succeeded where b failed,
    and the other way round): a binomial test of ``only_a`` in ``only_a + only_b`` at 1/2."""
    if only_a < 0 or only_b < 0:
        raise ValueError("discordant counts must be >= 0")
    if only_a + only_b == 0:
        return 1.0
    return _binomial_test_at_half(int(only_a), int(only_a + only_b))


@functools.cache  # pure; the tables ask the same run pairs' counts many times over
def _binomial_test_at_half(k: int, n: int) -> float:
    """``scipy.stats.binomtest(k, n, 0.5).pvalue`` to the bit: its two-sided search, step for
    step, over Binomial(n, 1/2)'s pmf, cdf and sf computed once per ``n`` as arrays (each
    element the same SciPy function as a scalar call; the tables ask thousands of tests, and
    one scalar call costs about as much as a whole array)."""
    pmf, cdf, sf = _binomial_at_half(n)

    def pmf_at(x: float) -> np.float64:
        return pmf[int(x)] if 0 <= x <= n else np.float64(0.0)

    def cdf_at(x: float) -> np.float64:  # x is whole; the search hands it over as a float
        return np.float64(0.0) if x < 0 else cdf[min(int(x), n)]

    def sf_at(x: float) -> np.float64:
        return np.float64(1.0) if x < 0 else sf[min(int(x), n)]

    p = 0.5
    d = pmf_at(k)
    rerr = 1 + 1e-7
    if k == p * n:
        return 1.0
    if k < p * n:
        ix = _binary_search_for_binom_tst(lambda x1: -pmf_at(x1), -d * rerr, np.ceil(p * n), n)
        y = n - ix + int(d * rerr == pmf_at(ix))
        pval = cdf_at(k) + sf_at(n - y)
    else:
        ix = _binary_search_for_binom_tst(pmf_at, d * rerr, 0, np.floor(p * n))
        y = ix + 1
        pval = cdf_at(y - 1) + sf_at(k - 1)
    return float(min(1.0, pval))


@functools.lru_cache(maxsize=1024)
def _binomial_at_half(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from scipy.stats import binom  # scipy loads with the reports, not with every layer

    x = np.arange(n + 1)
    return binom.pmf(x, n, 0.5), binom.cdf(x, n, 0.5), binom.sf(x, n, 0.5)


def _binary_search_for_binom_tst(a, d, lo, hi):
    """SciPy's search (``scipy.stats._binomtest``): the i in [lo, hi] with a(i) <= d < a(i+1)."""
    while lo < hi:
        mid = lo + (hi - lo) // 2
        midval = a(mid)
        if midval < d:
            lo = mid + 1
        elif midval > d:
            hi = mid - 1
        else:
            return mid
    if a(lo) <= d:
        return lo
    return lo - 1


def paired_mean_interval(
    differences: np.ndarray, confidence: float = 0.95, seed: int = BOOTSTRAP_SEED
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of paired differences (one per episode);
    (nan, nan) with fewer than two differences, the point itself when they are all equal.

    SciPy's ``stats.bootstrap(..., method="percentile", vectorized=True)`` to the bit (the
    same draws, means and quantiles; ``tests/test_stats.py`` holds the two side by side),
    without its per-call checks, and with each sample size's draws made once: they depend on
    the seed and the size alone, and the tables ask thousands of intervals of 500 pairs."""
    d = np.asarray(differences, dtype=float)
    if d.size < 2:
        return math.nan, math.nan
    return _paired_mean_interval(d.tobytes(), confidence, seed)


@functools.lru_cache(maxsize=2048)  # pure; the tables ask a third of their intervals again
def _paired_mean_interval(data: bytes, confidence: float, seed: int) -> tuple[float, float]:
    d = np.frombuffer(data)
    if np.all(d == d[0]):
        return float(d[0]), float(d[0])
    if sums_exactly(d):
        # whole numbers (paired successes) sum exactly in any order: each resample's sum is
        # its draw counts times the values, one matrix product instead of a gather
        sums = resample_counts(seed, d.size, BOOTSTRAP_RESAMPLES) @ d
        means = sums / d.size
    else:
        means = np.mean(d[resample_indices(seed, d.size, BOOTSTRAP_RESAMPLES)], axis=-1)
    return percentile_interval(means, confidence)


def stratified_bootstrap_mean(
    runs: list[np.ndarray], confidence: float = 0.95, seed: int = BOOTSTRAP_SEED
) -> tuple[float, float]:
    """Interval of a family's mean score over its training runs (Agarwal et al., "Deep RL at
    the edge of the statistical precipice", NeurIPS 2021): each resample draws the runs with
    replacement and, within each drawn run, its episodes with replacement; the statistic is the
    mean over runs of each run's mean (a run drawn twice counts its one resample twice).
    Percentile interval; ``runs`` holds each run's per-episode
    scores (e.g. 0/1 successes)."""
    return run_level_interval(runs, "mean", confidence, seed)


def binary_entropy_bits(k: int, n: int) -> float:
    """The entropy (bits) of a split of ``n`` into ``k`` and ``n - k``: 1 for an even split, 0
    for one side only; nan when n is 0."""
    if n == 0:
        return math.nan
    p = k / n
    return max(0.0, -sum(q * math.log2(q) for q in (p, 1.0 - p) if q > 0.0))


def product_difference_interval(
    outcome: np.ndarray,
    factors: list[np.ndarray],
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Interval of ``mean(outcome) - prod(mean(f) for f in factors)``: a composed task's rate
    against the product of its parts' rates (what independent parts would give), each sample
    its own experiment, resampled with replacement on its own. Percentile bootstrap; the point
    itself when every sample is constant."""
    samples = [np.asarray(s, dtype=float) for s in (outcome, *factors)]
    if any(s.size == 0 for s in samples):
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    means = [resampled_means(s, rng, BOOTSTRAP_RESAMPLES) for s in samples]
    stats = means[0] - np.prod(means[1:], axis=0)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return float(low), float(high)


# -- run-level statistics (Agarwal et al., NeurIPS 2021, after rliable's definitions) -------


def iqm(values: np.ndarray) -> float:
    """The interquartile mean: the mean of the middle half, a quarter cut from each end
    (``scipy.stats.trim_mean(values, 0.25)``, rliable's definition; with fewer than four values
    nothing is cut, and it is the mean); nan for none."""
    v = np.sort(np.asarray(values, dtype=float).ravel())
    if v.size == 0:
        return math.nan
    cut = int(0.25 * v.size)
    return float(v[cut : v.size - cut].mean())


def run_level_interval(
    runs: list[np.ndarray],
    statistic: str = "mean",
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Interval of a statistic (``mean`` or ``iqm``) of a family's run scores: a stratified
    bootstrap in which each resample draws the runs with replacement and each drawn run's
    episodes with replacement, the statistic taken over the resample's run means. Percentile
    interval; ``runs`` holds each run's per-episode scores (e.g. 0/1 successes)."""
    if statistic not in ("mean", "iqm"):
        raise ValueError(f"statistic must be mean or iqm, got {statistic!r}")
    if not runs:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    scores = [np.asarray(r, dtype=float) for r in runs]
    k = len(scores)
    picked = rng.integers(0, k, (BOOTSTRAP_RESAMPLES, k))
    run_means = np.empty((BOOTSTRAP_RESAMPLES, k))
    for j, run in enumerate(scores):  # every run's resampled means, drawn once
        run_means[:, j] = resampled_means(run, rng, BOOTSTRAP_RESAMPLES)
    resampled = np.take_along_axis(run_means, picked, axis=1)
    if statistic == "mean":
        stats = resampled.mean(axis=1)
    else:
        cut = int(0.25 * k)
        stats = np.sort(resampled, axis=1)[:, cut : k - cut].mean(axis=1)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return float(low), float(high)


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) over runs (rliable's): the chance that a run of X scores above a run of Y, a
    tie counting half, i.e. the Mann-Whitney U statistic over ``len(x) * len(y)``."""
    a, b = np.asarray(x, dtype=float)[:, None], np.asarray(y, dtype=float)[None, :]
    if a.size == 0 or b.size == 0:
        return math.nan
    return float(((a > b) + 0.5 * (a == b)).mean())


def mean_probability_of_improvement(
    tasks: list[tuple[np.ndarray, np.ndarray]],
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """P(X > Y) averaged over tasks (skills), each task's (X runs, Y runs) scores, with a
    percentile bootstrap interval that redraws each side's runs within each task."""
    if not tasks:
        return math.nan, math.nan, math.nan
    point = float(np.mean([probability_of_improvement(x, y) for x, y in tasks]))
    rng = np.random.default_rng(seed)
    per_task = []
    for x, y in tasks:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        xs = x[rng.integers(0, x.size, (BOOTSTRAP_RESAMPLES, x.size))]
        ys = y[rng.integers(0, y.size, (BOOTSTRAP_RESAMPLES, y.size))]
        wins = (xs[:, :, None] > ys[:, None, :]) + 0.5 * (xs[:, :, None] == ys[:, None, :])
        per_task.append(wins.mean(axis=(1, 2)))
    stats = np.mean(per_task, axis=0)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return point, float(low), float(high)


def performance_profile(
    run_scores: np.ndarray,
    taus: np.ndarray,
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fraction of runs scoring above each threshold tau (rliable's run-score
    distribution), with a percentile bootstrap band that redraws the runs: (profile, low,
    high), one value per tau."""
    scores = np.asarray(run_scores, dtype=float)
    taus = np.asarray(taus, dtype=float)
    profile = (scores[:, None] > taus[None, :]).mean(axis=0)
    rng = np.random.default_rng(seed)
    drawn = scores[rng.integers(0, scores.size, (BOOTSTRAP_RESAMPLES, scores.size))]
    curves = (drawn[:, :, None] > taus[None, None, :]).mean(axis=1)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(curves, [alpha, 1 - alpha], axis=0)
    return profile, low, high


def aggregate_interval(
    tasks: list[list[np.ndarray]],
    statistic: str = "mean",
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float, float]:
    """A family's score across tasks (skills), rliable's way: ``mean`` is the mean over tasks
    of each task's mean run score, ``iqm`` the IQM of every run score of every task pooled.
    ``tasks`` holds each task's runs, each run its per-episode scores. (point, low, high), the
    interval a stratified bootstrap: within each task its runs drawn with replacement, and
    each drawn run's episodes."""
    if statistic not in ("mean", "iqm"):
        raise ValueError(f"statistic must be mean or iqm, got {statistic!r}")
    if not tasks or any(not runs for runs in tasks):
        return math.nan, math.nan, math.nan

    def score(run_means: list[np.ndarray]) -> np.ndarray:
        """The statistic of each resample (rows) from each task's run means."""
        if statistic == "mean":
            return np.mean([m.mean(axis=-1) for m in run_means], axis=0)
        pooled = np.sort(np.concatenate(run_means, axis=-1), axis=-1)
        cut = int(0.25 * pooled.shape[-1])
        return pooled[..., cut : pooled.shape[-1] - cut].mean(axis=-1)

    point = float(score([np.array([np.mean(r) for r in runs]) for runs in tasks]))
    rng = np.random.default_rng(seed)
    resampled = []
    for runs in tasks:
        scores = [np.asarray(r, dtype=float) for r in runs]
        k = len(scores)
        means = np.column_stack([resampled_means(s, rng, BOOTSTRAP_RESAMPLES) for s in scores])
        resampled.append(np.take_along_axis(means, rng.integers(0, k, (BOOTSTRAP_RESAMPLES, k)), 1))
    alpha = (1 - confidence) / 2
    low, high = np.quantile(score(resampled), [alpha, 1 - alpha])
    return point, float(low), float(high)


def holm_adjusted(pvalues: list[float]) -> list[float]:
    """Holm's step-down adjusted p-values, in the order given: the i-th smallest p times
    (m - i), made monotone and capped at 1. A test rejects at level a when its adjusted p < a."""
    p = np.asarray(pvalues, dtype=float)
    m = p.size
    order = np.argsort(p, kind="stable")
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return adjusted.tolist()


def binomial_tail(k: int, n: int, rate: float, alternative: str) -> float:
    """Exact one-sided binomial p-value of ``k`` successes in ``n`` against ``rate``:
    ``greater`` P(X >= k), ``less`` P(X <= k)."""
    if not 0 <= k <= n or n == 0:
        raise ValueError(f"need 0 <= k <= n and n > 0, got {k}/{n}")
    from scipy.stats import binomtest  # as mcnemar_exact

    return float(binomtest(k, n, rate, alternative=alternative).pvalue)


def two_family_interval(
    a_runs: list[np.ndarray],
    b_runs: list[np.ndarray],
    confidence: float = 0.95,
    seed: int = BOOTSTRAP_SEED,
    memo: dict | None = None,
) -> tuple[float, float]:
    """Interval of (mean of A's run means) - (mean of B's run means): each side's runs drawn
    with replacement on their own, and each drawn run's episodes, so that a side with one run
    counts as one run however many runs the other has. Percentile bootstrap.

    ``memo`` (a dict the caller keeps across calls) keeps each side's resampled means by the
    generator's state and the side's scores: a side compared with many others is resampled
    once for each place it takes, with the same numbers."""
    if not a_runs or not b_runs:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    memo = {} if memo is None else memo
    stats = _resampled_run_means(a_runs, rng, memo) - _resampled_run_means(b_runs, rng, memo)
    alpha = (1 - confidence) / 2
    low, high = np.quantile(stats, [alpha, 1 - alpha])
    return float(low), float(high)


def _resampled_run_means(runs: list[np.ndarray], rng: np.random.Generator, memo: dict):
    """Each resample's mean of the drawn runs' resampled means; ``rng`` moves on as if they
    had been drawn, from ``memo`` or not."""
    scores = [np.asarray(r, dtype=float) for r in runs]
    key = (repr(rng.bit_generator.state), tuple(s.tobytes() for s in scores))
    if key in memo:
        means, rng.bit_generator.state = memo[key]
        return means
    k = len(scores)
    run_means = np.column_stack([resampled_means(s, rng, BOOTSTRAP_RESAMPLES) for s in scores])
    picked = rng.integers(0, k, (BOOTSTRAP_RESAMPLES, k))
    means = np.take_along_axis(run_means, picked, axis=1).mean(axis=1)
    memo[key] = means, rng.bit_generator.state
    return means
