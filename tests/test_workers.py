"""The forked pool the harness, CMA-ES and the hand-coded tuning play on: it answers, keeps the
items' order in ``map``, and never hangs, whatever its workers do."""

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import rooted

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


def _alive(pid: int) -> bool:
    """Running or sleeping: a zombie (dead, not yet reaped by whoever adopted it) is gone."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


def _children(pid: int) -> list[int]:
    """The children of every thread of ``pid`` (a sweep starts its runs from a thread pool)."""
    try:
        tasks = list(Path(f"/proc/{pid}/task").iterdir())
    except FileNotFoundError:
        return []
    kids = []
    for task in tasks:
        with contextlib.suppress(FileNotFoundError):  # a thread that ended meanwhile
            kids += [int(c) for c in (task / "children").read_text().split()]
    return kids


def _kill_and_count_survivors(
    cmd: list[str], env: dict, workers: int = 2, settle_s: float = 2.0
) -> list[int]:
    """Start ``cmd``, wait for its ``workers`` child processes (busy or idle), ``settle_s``
    more, SIGKILL it, and answer the children still alive 10 s later."""
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kids: list[int] = []
    try:
        deadline = time.monotonic() + 120
        while len(kids := _children(proc.pid)) < workers:
            assert proc.poll() is None, f"{cmd} ended before its workers started"
            assert time.monotonic() < deadline, f"{cmd}: no {workers} workers in 120 s"
            time.sleep(0.1)
        time.sleep(settle_s)  # into their tasks
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 10
        while any(map(_alive, kids)) and time.monotonic() < deadline:
            time.sleep(0.1)
        return [k for k in kids if _alive(k)]
    finally:
        proc.kill()
        for kid in kids:  # a failing run leaves no orphan behind it either
            with contextlib.suppress(ProcessLookupError):
                os.kill(kid, signal.SIGKILL)


POOL_SCRIPT = """
import sys, time
from benchmark.core.workers import fork_pool
pool = fork_pool(2)
if sys.argv[1] == "busy":
    pool.map(time.sleep, [600, 600])
time.sleep(600)
"""


@pytest.mark.slow
@pytest.mark.timeout(180)
@pytest.mark.parametrize("state", ["idle", "busy"])
def test_a_killed_parents_workers_end_within_seconds_idle_or_busy(state):
    cmd = [sys.executable, "-c", POOL_SCRIPT, state]
    assert _kill_and_count_survivors(cmd, dict(os.environ)) == []


@pytest.mark.slow
@pytest.mark.timeout(400)
@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "--skill", "attack", "--controller", "play-handcoded", "--episodes", "500"],
        ["train", "cmaes", "--skill", "go-to-ball", "--generations", "50"],
        ["tune-handcoded", "--episodes", "50"],
    ],
    ids=["evaluate", "cmaes", "tuning"],
)
def test_a_sigkilled_command_leaves_no_worker_behind(argv, tmp_path):
    """The harness's, CMA-ES's and the tuning's pools, each parent SIGKILLed mid-work."""
    if argv[0] == "train":
        argv = [*argv, "--out", str(tmp_path / "run")]
    cmd = [sys.executable, "-m", "benchmark", *argv, "--workers", "2"]
    assert _kill_and_count_survivors(cmd, rooted(tmp_path)) == []


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_a_sigkilled_sweep_leaves_no_training_run_behind(tmp_path):
    """A sweep's runs are commands of their own, not forked workers: killed, it takes them
    along (settled into their training, past torch's import)."""
    plan = tmp_path / "plan.toml"
    plan.write_text(
        'families = ["ddpg"]\nskills = ["turn-and-shoot"]\nseeds = [1, 2]\ntuning = false\n'
    )
    cmd = [sys.executable, "-m", "benchmark", "sweep", "--plan", str(plan), "--slots", "2"]
    assert _kill_and_count_survivors(cmd, rooted(tmp_path), settle_s=10.0) == []
