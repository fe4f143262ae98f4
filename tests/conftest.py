"""Shared test helpers."""

import os
from pathlib import Path

# pytest-xdist runs one test process per core: a thread pool of two inside each (torch's,
# the BLAS's) only fights the other process for the cores, and a small network's training
# steps run several times slower so. Set before torch or a BLAS starts its pool; the command
# lines the tests run inherit it.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import pytest  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

threadpool_limits(1)


def rooted(root: Path) -> dict[str, str]:
    """The environment of a command-line run whose results/, runs/ and scratch/ are
    ``root``'s (``benchmark.core.paths`` reads ``SSL_BENCH_ROOT``), so that a test never
    writes the repository's."""
    return {**os.environ, "SSL_BENCH_ROOT": str(root)}


from cli_runner import Zygote  # noqa: E402

_ZYGOTE = Zygote()


def benchmark_cli(argv, cwd: Path, env: dict[str, str]):
    """``python -m benchmark *argv`` in ``cwd`` with ``env``, as a forked process of a zygote
    that has the heavy imports done (``tests/cli_runner.py``): a ``CompletedProcess`` with
    text stdout and stderr. A few tests keep a true ``subprocess.run`` as smoke tests."""
    return _ZYGOTE.run(list(argv), env, cwd)


def pytest_sessionfinish(session, exitstatus):
    _ZYGOTE.close()


# The longest tests of each tier, measured on a 2-core machine (the 10,000-step training
# 180-240 s, the rest of the slow tier 15-80 s, of the fast one 10-20 s), run first:
# pytest-xdist (make test: -n 2 --dist loadgroup) hands them out in this order, so the longest
# one starts at once on one worker while the other works through the rest, instead of starting
# last and running alone.
LONGEST_FIRST = (
    "test_a_short_go_to_ball_training_clearly_beats_the_random_controller",  # slow tier
    "test_gif_durations_keep_real_time",  # instant: the longest one's partner in its chunk
    "test_a_killed_sweep_resumes_to_the_same_policy",  # slow tier
    "test_the_same_plan_runs_on_a_local_ray",  # slow tier
    "test_the_ci_check_finds_the_committed_record_whole",  # slow tier
    "test_no_tunnelling_through_posts_walls_or_goalie",
    "test_shooting_episodes_on_the_batched_world_are_their_environments_episodes",
    "test_a_bad_checkpoint_is_an_error_and_stays_as_it_was",
)


# Two tiers (``make test`` runs the fast one within 3 minutes on 2 cores; ``make test-slow``
# the rest; CI runs both), declared where each test is: ``@pytest.mark.slow`` for the trainings
# run end to end, the Ray and sweep runs and the whole record rebuilt; and
# ``@pytest.mark.spot_check(key=key)`` for a sweep over every committed file, shipped actor or
# threshold cell, of which the fast tier keeps the first instance of each ``f(item)`` (a key
# of None: the slow tier's only). A test of a trainer fixture (``trainer_fixture``: a short
# training, 15-25 s) must be slow: collection fails otherwise.
TRAINER_FIXTURES: set[str] = set()


def trainer_fixture(func):
    """A module fixture that trains a short run: every test that uses it is in the slow tier."""
    TRAINER_FIXTURES.add(func.__name__)
    return pytest.fixture(scope="module")(func)


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: the slow tier (make test-slow; CI runs both)")
    config.addinivalue_line(
        "markers", "spot_check(key=f): the fast tier keeps the first instance of each key(item)"
    )


def pytest_collection_modifyitems(config, items):
    seen: set[tuple] = set()
    fast_trainers = []
    for item in items:
        spot = item.get_closest_marker("spot_check")
        if spot is not None and hasattr(item, "callspec") and not item.get_closest_marker("slow"):
            key = (item.originalname, spot.kwargs["key"](item))
            if key[1] is None or key in seen:
                item.add_marker(pytest.mark.slow)
            seen.add(key)
        trains = TRAINER_FIXTURES.intersection(getattr(item, "fixturenames", ()))
        if trains and not item.get_closest_marker("slow"):
            fast_trainers.append(f"{item.nodeid} ({', '.join(sorted(trains))})")
    if fast_trainers:
        raise pytest.UsageError(
            "tests of a trainer fixture must be @pytest.mark.slow: " + "; ".join(fast_trainers)
        )
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.originalname, len(rank)))
