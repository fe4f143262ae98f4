"""Shared test helpers."""

import os
from pathlib import Path

# pytest-xdist runs one test process per core: a thread pool of two inside each (torch's,
# the BLAS's) only fights the other process for the cores, and a small network's training
# steps run several times slower so. Set before torch or a BLAS starts its pool; the command
# lines the tests run inherit it.
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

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


# The longest tests, measured on a 2-core machine (the 10,000-step training 180-240 s, the
# rest 15-80 s), run first: pytest-xdist (make test: -n 2 --maxschedchunk 2) hands each worker
# two tests at a time in this order, so the longest one starts at once on one worker while
# the other works through the rest, instead of starting last and running alone.
LONGEST_FIRST = (
    "test_a_short_go_to_ball_training_clearly_beats_the_random_controller",
    "test_gif_durations_keep_real_time",  # instant: the longest one's partner in its chunk
    "test_a_killed_sweep_resumes_to_the_same_policy",
    "test_the_same_plan_runs_on_a_local_ray",
    "test_the_ci_check_finds_the_committed_record_whole",
    "test_the_stable_baselines3_example_evaluates_through_the_command_line",
    "test_a_sweep_trains_each_run_once_then_skips_it",
    "test_a_failing_run_is_named_and_the_others_go_on",
)


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.originalname, len(rank)))
