"""The forked pool the harness, CMA-ES and the hand-coded tuning play on: it answers, keeps the
items' order in ``map``, and never hangs, whatever its workers do."""

import os
import signal
import time

import pytest

from benchmark.core.workers import RemoteTraceback, WorkerDied, fork_pool, worker_context


def _square(x: int) -> int:
    return x * x


def _context_plus(x: int) -> int:
    return worker_context() + x


def _raise(x: int) -> int:
    raise ValueError(f"task {x} failed")


def _sleep_or_raise(x: int) -> int:
    if x == 0:
        time.sleep(600)
    time.sleep(0.2)  # the sleeper has its task
    raise ValueError("the other task failed")


def _die(x: int) -> int:
    os.kill(os.getpid(), signal.SIGKILL)
    return x


def _unpicklable(x: int):
    return lambda: x


def test_map_keeps_the_items_order_and_imap_gives_every_answer():
    with fork_pool(2, 10) as pool:
        assert pool.map(_square, range(7)) == [x * x for x in range(7)]
        assert sorted(pool.imap_unordered(_context_plus, range(5))) == [10, 11, 12, 13, 14]
        assert pool.map(_square, []) == []


def test_a_task_that_raises_is_raised_in_the_parent_with_the_workers_traceback():
    with pytest.raises(ValueError, match="task 3 failed") as raised, fork_pool(2) as pool:
        pool.map(_raise, [3])
    assert isinstance(raised.value.__cause__, RemoteTraceback)
    assert "_raise" in str(raised.value.__cause__)


@pytest.mark.timeout(60)
def test_a_failure_beside_a_busy_worker_ends_the_pool_at_once():
    start = time.perf_counter()
    with pytest.raises(ValueError, match="the other task failed"), fork_pool(2) as pool:
        list(pool.imap_unordered(_sleep_or_raise, [0, 1]))
    assert time.perf_counter() - start < 30  # the sleeper was killed, not waited for


@pytest.mark.timeout(60)
def test_a_worker_that_dies_mid_task_is_one_error_not_a_hang():
    # multiprocessing.Pool waits forever for such a task (CPython gh-66587)
    with pytest.raises(WorkerDied, match=f"exit code {-signal.SIGKILL}"), fork_pool(2) as pool:
        pool.map(_die, [1, 2])


@pytest.mark.timeout(120)
def test_two_workers_failing_at_once_never_hang_the_pool():
    # multiprocessing.Pool hung here within 500-2,000 rounds (a worker SIGTERMed while it held
    # the lock of the answers' pipe); 200 rounds catch that about one time in five
    for _ in range(200):
        with pytest.raises(ValueError), fork_pool(2) as pool:
            list(pool.imap_unordered(_raise, [0, 1]))


def test_an_answer_that_cannot_be_pickled_is_an_error_and_the_pool_closes():
    with pytest.raises(RuntimeError, match="could not send its answer"), fork_pool(1) as pool:
        pool.map(_unpicklable, [1])
    with pytest.raises(RuntimeError, match="closed"):
        pool.map(_square, [1])
