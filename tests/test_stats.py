"""Statistics on known values."""

import math

import numpy as np
import pytest

from benchmark.core.stats import mean_std, wilson_interval


def test_wilson_known_values():
    lo, hi = wilson_interval(450, 500)
    assert (round(lo, 3), round(hi, 3)) == (0.871, 0.923)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson_interval(10, 10)
    assert lo == pytest.approx(0.7225, abs=1e-4) and hi == 1.0
    assert all(math.isnan(x) for x in wilson_interval(0, 0))
    with pytest.raises(ValueError):
        wilson_interval(6, 5)


def test_wilson_narrows_with_n():
    a = wilson_interval(90, 100)
    b = wilson_interval(900, 1000)
    assert b[1] - b[0] < a[1] - a[0]
    assert a[0] < 0.9 < a[1] and b[0] < 0.9 < b[1]


def test_mean_std():
    mean, std = mean_std(np.array([1.0, 2.0, 3.0, 4.0]))
    assert mean == 2.5 and std == pytest.approx(1.2909944, abs=1e-6)
    assert all(math.isnan(x) for x in mean_std(np.array([])))


def test_exact_mcnemar_on_known_tables():
    from benchmark.core.stats import mcnemar_exact

    # 2 * P(X <= 3), X ~ Bin(30, 1/2) = 2 * (1 + 30 + 435 + 4060) / 2**30
    assert mcnemar_exact(27, 3) == pytest.approx(2 * 4526 / 2**30, rel=1e-12)
    assert mcnemar_exact(3, 5) == pytest.approx(186 / 256, rel=1e-12)  # 2 * (1+8+28+56) / 2**8
    assert mcnemar_exact(4, 4) == 1.0 and mcnemar_exact(0, 0) == 1.0
    with pytest.raises(ValueError):
        mcnemar_exact(-1, 2)


def test_paired_mean_interval_is_reproducible_and_narrows_with_more_pairs():
    from benchmark.core.stats import paired_mean_interval

    rng = np.random.default_rng(3)
    small = rng.choice([-1, 0, 0, 1, 1], 100)
    large = rng.choice([-1, 0, 0, 1, 1], 2000)
    lo, hi = paired_mean_interval(small)
    assert (lo, hi) == paired_mean_interval(small)
    assert lo < small.mean() < hi
    lo2, hi2 = paired_mean_interval(large)
    assert hi2 - lo2 < hi - lo
    assert paired_mean_interval(np.ones(7)) == (1.0, 1.0)
    assert all(np.isnan(paired_mean_interval(np.ones(1))))


def test_stratified_bootstraps_on_known_runs():
    from benchmark.core.run_pairs import strata_run_pairs_interval
    from benchmark.core.stats import stratified_bootstrap_mean

    assert stratified_bootstrap_mean([np.ones(50), np.ones(80)]) == (1.0, 1.0)
    runs = [np.zeros(500), np.full(500, 0.5), np.ones(500)]
    lo, hi = stratified_bootstrap_mean(runs)
    assert lo < 0.5 < hi and hi - lo > 0.3  # three runs that disagree: a wide interval
    assert stratified_bootstrap_mean(runs) == (lo, hi)  # the same seed, the same interval
    one = [np.ones(500)] * 3
    assert stratified_bootstrap_mean(one) == (1.0, 1.0)
    strata = [({(0, 0): np.full(10, 2.0)}, 1, 1), ({(0, 0): np.full(20, 4.0)}, 1, 1)]
    assert strata_run_pairs_interval(strata) == (3.0, 3.0, 3.0)


def test_iqm_cuts_a_quarter_from_each_end_as_rliable_does():
    from scipy.stats import trim_mean

    from benchmark.core.stats import iqm

    assert iqm(np.arange(1, 9)) == 4.5  # (3 + 4 + 5 + 6) / 4
    assert iqm([0.2, 0.9, 0.4]) == pytest.approx(0.5)  # three runs: nothing cut, the mean
    assert iqm([0.0, 0.1, 0.5, 0.6, 1.0]) == pytest.approx(0.4)  # five: one cut from each end
    values = np.random.default_rng(3).random(17)
    assert iqm(values) == pytest.approx(trim_mean(values, 0.25))
    assert math.isnan(iqm([]))


def test_probability_of_improvement_worked_by_hand():
    """rliable's P(X > Y): x = (0.9, 0.8, 0.7) against y = (0.8, 0.6, 0.5). 0.9 beats all
    three (3), 0.8 beats two and ties one (2.5), 0.7 beats two (2): 7.5 of 9 pairs."""
    from benchmark.core.stats import mean_probability_of_improvement, probability_of_improvement

    x, y = np.array([0.9, 0.8, 0.7]), np.array([0.8, 0.6, 0.5])
    assert probability_of_improvement(x, y) == pytest.approx(7.5 / 9)
    assert probability_of_improvement(y, x) == pytest.approx(1.5 / 9)
    assert probability_of_improvement(x, x) == 0.5
    point, low, high = mean_probability_of_improvement([(x, y), (y, x)])
    assert point == pytest.approx(0.5)  # averaged over the two tasks
    assert low <= point <= high
    assert mean_probability_of_improvement([(x, y)], seed=1) == mean_probability_of_improvement(
        [(x, y)], seed=1
    )


def test_run_level_intervals_resample_runs_and_the_iqm_of_five_drops_the_extremes():
    from benchmark.core.stats import iqm, run_level_interval, stratified_bootstrap_mean

    runs = [np.r_[np.ones(k), np.zeros(50 - k)] for k in (45, 20, 5)]
    assert run_level_interval(runs, "mean") == stratified_bootstrap_mean(runs)
    # with three runs the IQM cuts nothing: the same resamples, the same interval
    assert run_level_interval(runs, "iqm") == run_level_interval(runs, "mean")
    # five runs: the IQM cuts one run at each end of every resample
    five = [np.full(20, v) for v in (0.0, 0.8, 0.8, 0.8, 1.0)]
    low, high = run_level_interval(five, "iqm")
    assert iqm([0.0, 0.8, 0.8, 0.8, 1.0]) == pytest.approx(0.8)
    assert low <= 0.8 <= high
    assert (low, high) != run_level_interval(five, "mean")
    assert run_level_interval([np.full(20, 0.8)] * 5, "iqm") == pytest.approx((0.8, 0.8))
    with pytest.raises(ValueError, match="mean or iqm"):
        run_level_interval(runs, "median")


def test_a_performance_profile_counts_runs_above_each_threshold():
    from benchmark.core.stats import performance_profile

    profile, low, high = performance_profile(np.array([0.1, 0.5, 0.9]), np.array([0.0, 0.5, 1]))
    assert profile.tolist() == pytest.approx([1.0, 1 / 3, 0.0])  # strictly above tau
    assert np.all(low <= profile) and np.all(profile <= high)
    assert (low[0], high[0], low[2], high[2]) == (1.0, 1.0, 0.0, 0.0)


def test_aggregate_across_skills_worked_by_hand():
    """Two tasks: runs scoring 1 and 0 on one, 0.5 on the other. The mean over tasks of the
    task means is 0.5; the IQM of the three pooled run scores cuts nothing (0.5)."""
    from benchmark.core.stats import aggregate_interval
    from benchmark.reports.aggregate import aggregate_rows, improvement_rows

    tasks = [[np.ones(10), np.zeros(10)], [np.full(10, 0.5)]]
    assert aggregate_interval(tasks, "mean")[0] == 0.5
    assert aggregate_interval(tasks, "iqm")[0] == 0.5
    runs = {
        "a": {
            s: [np.ones(4), np.ones(4)] for s in ("go-to-ball", "turn-and-shoot", "shoot-goalie")
        },
        "b": {s: [np.zeros(4), np.ones(4)] for s in ("go-to-ball", "turn-and-shoot")},
    }
    rows = {(r["family"], r["skills"], r["statistic"]): r["value"] for r in aggregate_rows(runs)}
    assert rows[("a", "primitives", "mean")] == 1.0
    assert not any(f == "b" and s == "primitives" for f, s, _ in rows)  # b lacks shoot-goalie
    assert rows[("b", "go-to-ball turn-and-shoot", "iqm")] == 0.5
    (pair,) = improvement_rows(runs)
    assert pair["p_x_beats_y"] == 0.75  # per skill: a's two runs tie b's good one, beat its bad


def test_holm_adjusts_step_down_worked_by_hand():
    from benchmark.core.stats import binomial_tail, holm_adjusted

    # sorted 0.01, 0.02, 0.04 times 3, 2, 1: 0.03, 0.04, 0.04 (monotone), given order kept
    assert holm_adjusted([0.04, 0.01, 0.02]) == pytest.approx([0.04, 0.03, 0.04])
    assert holm_adjusted([0.5, 0.6]) == pytest.approx([1.0, 1.0])
    assert binomial_tail(10, 10, 0.5, "greater") == pytest.approx(0.5**10)
    assert binomial_tail(0, 3, 0.5, "less") == pytest.approx(0.125)


def test_two_families_are_compared_over_their_runs_each_side_on_its_own():
    """A side of one run counts as one run: its interval is as wide as that of three runs of
    the same rates, and far wider than the 1,500 stacked pairs of the old pooled interval."""
    from benchmark.core.stats import paired_mean_interval, two_family_interval

    runs = [np.r_[np.ones(k), np.zeros(500 - k)] for k in (450, 250, 50)]
    one = [np.r_[np.ones(400), np.zeros(100)]]
    low, high = two_family_interval(runs, one)
    assert low < 0.5 - 0.8 < high  # the runs' mean 0.5 minus 0.8: -0.3, inside
    stacked = paired_mean_interval(np.concatenate([r - one[0] for r in runs]))
    assert (high - low) > 5 * (stacked[1] - stacked[0])
    assert two_family_interval(runs, one) == two_family_interval(runs, one)
    assert math.isnan(two_family_interval([], one)[0])


@pytest.mark.parametrize(
    "n, kind", [(500, "paired successes"), (1500, "paired successes"), (37, "times"), (2, "times")]
)
def test_the_paired_interval_is_scipys_percentile_bootstrap_to_the_bit(n, kind):
    from scipy.stats import bootstrap

    from benchmark.core.stats import BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, paired_mean_interval

    rng = np.random.default_rng(n)
    for _ in range(10):
        if kind == "times":
            d = rng.normal(0.0, 1.5, n)
        else:
            d = rng.integers(0, 2, n) - rng.integers(0, 2, n).astype(float)
        scipy = bootstrap(
            (d,),
            np.mean,
            n_resamples=BOOTSTRAP_RESAMPLES,
            method="percentile",
            vectorized=True,
            random_state=np.random.default_rng(BOOTSTRAP_SEED),
        ).confidence_interval
        assert paired_mean_interval(d) == (float(scipy.low), float(scipy.high))


def test_a_memo_gives_each_side_its_numbers_wherever_it_is_compared():
    from benchmark.core.stats import two_family_interval

    rng = np.random.default_rng(3)
    sides = [[rng.integers(0, 2, 500).astype(float) for _ in range(k)] for k in (3, 1, 2, 3)]
    memo: dict = {}
    for a in sides:
        for b in sides:
            assert two_family_interval(a, b, memo=memo) == two_family_interval(a, b)
    assert len(memo) < 2 * len(sides) ** 2  # sides drawn from the same state were kept


def test_the_exact_mcnemar_p_is_scipys_binomial_test_to_the_bit():
    from scipy.stats import binomtest

    from benchmark.core.stats import _binomial_test_at_half

    cases = [(k, n) for n in range(1, 41) for k in range(n + 1)]
    cases += [(k, 500) for k in range(0, 501, 23)] + [(k, 1437) for k in (0, 700, 718, 719, 1437)]
    for k, n in cases:
        assert _binomial_test_at_half(k, n) == float(binomtest(k, n, 0.5).pvalue), (k, n)


@pytest.mark.parametrize("kind", ["successes", "differences", "times", "nan"])
def test_resampled_means_are_the_gathered_draws_to_the_bit(kind):
    from benchmark.core.resampling import resampled_means
    from benchmark.core.stats import BOOTSTRAP_RESAMPLES

    rng = np.random.default_rng(7)
    values = {
        "successes": rng.integers(0, 2, 500).astype(float),
        "differences": rng.integers(-1, 2, 333).astype(float),
        "times": rng.normal(2.0, 0.7, 61),
        "nan": np.array([1.0, np.nan, 0.0]),
    }[kind]
    for _ in range(2):  # the second draw from the same state comes from the cache
        mine, theirs = np.random.default_rng(11), np.random.default_rng(11)
        for _ in range(3):  # and each draw leaves the generator where the gather leaves it
            got = resampled_means(values, mine, BOOTSTRAP_RESAMPLES)
            expected = values[theirs.integers(0, values.size, (BOOTSTRAP_RESAMPLES, values.size))]
            assert got.tobytes() == expected.mean(axis=1).tobytes()
        assert mine.bit_generator.state == theirs.bit_generator.state
    with pytest.raises(ValueError, match="empty"):
        resampled_means(np.array([]), rng, BOOTSTRAP_RESAMPLES)


def test_a_time_gap_at_the_level_of_runs_resamples_runs_where_pooling_episodes_does_not():
    from benchmark.core.run_pairs import run_pairs_interval, run_pairs_mean
    from benchmark.core.stats import paired_mean_interval

    # two runs of A against B's one run: one run 1 s slower on every episode, the other 3 s
    pairs = {(0, 0): np.full(50, 1.0), (1, 0): np.full(50, 3.0)}
    assert run_pairs_mean(pairs) == 2.0
    # a resample draws the runs (1, 1), (1, 3) or (3, 3): a mean of 1, 2 or 3 s
    assert run_pairs_interval(pairs, 2, 1) == (1.0, 3.0)
    pooled = paired_mean_interval(np.concatenate(list(pairs.values())))
    assert 1.7 < pooled[0] < pooled[1] < 2.3  # the episodes pooled: far narrower
    # a pair with no episode both solved is left out; none at all has no interval
    assert run_pairs_mean({(0, 0): np.full(5, 2.0), (1, 0): np.array([])}) == 2.0
    assert run_pairs_interval({(0, 0): np.full(5, 2.0), (1, 0): np.array([])}, 2, 1) == (2.0, 2.0)
    assert all(math.isnan(x) for x in run_pairs_interval({(0, 0): np.array([])}, 1, 1))
    # both sides' runs are drawn: B's two runs 0 and 2 s apart widen it as A's would
    assert run_pairs_interval({(0, 0): np.zeros(9), (0, 1): np.full(9, 2.0)}, 1, 2) == (0.0, 2.0)
