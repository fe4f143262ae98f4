"""Statistics on known values."""

import math

import numpy as np
import pytest

from benchmark.stats import intervals_overlap, mean_std, wilson_interval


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


def test_overlap_and_mean_std():
    assert intervals_overlap((0.1, 0.3), (0.25, 0.5))
    assert not intervals_overlap((0.1, 0.2), (0.25, 0.5))
    mean, std = mean_std(np.array([1.0, 2.0, 3.0, 4.0]))
    assert mean == 2.5 and std == pytest.approx(1.2909944, abs=1e-6)
    assert all(math.isnan(x) for x in mean_std(np.array([])))
