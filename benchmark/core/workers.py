"""Forked worker pools that cannot hang on a thread pool the parent started.

The harness, the CMA-ES trainer and the hand-coded tuning fork their workers, so that any
controller object (a closure, a Stable-Baselines3 model) reaches them without being pickled.
A fork copies only the forking thread: if the parent has already run an OpenMP parallel region
(torch's intra-op pool is GNU OpenMP; a batchable torch controller runs one when the harness
checks it on a batch), the child's runtime still believes its worker threads exist, and its
next parallel region waits on them forever.

Each worker therefore caps every thread pool it has loaded (OpenMP, BLAS, MKL: threadpoolctl)
and torch's own intra-op count to one thread before it runs any work. A runtime limited to one
thread never enters a parallel region, so it never waits on the threads the fork left behind.
This is what PyTorch's own forked DataLoader workers do (``torch.set_num_threads(1)`` first
thing in each worker). It costs nothing: the workers are the parallelism, and a pool of two
threads inside each of two workers only fights them for the two cores.

We keep fork rather than spawn or forkserver because those must pickle the controller, and
outside controllers (closures, models holding environments) often cannot be pickled. A
controller whose ``act`` itself needs threads in the worker (say, a call to a Ray actor) should
play with ``workers=1``.

The pool is our own, not ``multiprocessing.Pool``. That pool's workers share one lock on the
pipe they answer on, and when a task fails, leaving its ``with`` block SIGTERMs every worker:
a worker killed while it sends its own result keeps the lock forever, and the pool's task
thread then waits on it in ``terminate`` (CPython gh-96995, gh-73945; it hung a CI run on
two workers that both raised at one step, and a loop of such pools hangs within 500-2,000
rounds here). Here each worker answers on its own pipe and no lock is shared, so a worker can
be killed at any moment; a worker that dies mid-task is one error naming its exit code, where
``multiprocessing.Pool`` waits for it forever (gh-66587).

Nor is it ``concurrent.futures.ProcessPoolExecutor`` (fork context, an initializer): it fails
``test_a_failure_beside_a_busy_worker_ends_the_pool_at_once``. Measured on Python 3.11: a task
raising beside one that sleeps 60 s left the executor's ``with`` block after 60.3 s, since its
shutdown waits for the running task and 3.11 has no way to kill its workers (3.14 adds
``terminate_workers``); ours kills the busy worker and raises at once.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any

from threadpoolctl import threadpool_limits

# A worker that was told to stop has this long to exit before it is killed.
STOP_TIMEOUT_S = 10.0
# How often a worker looks whether its parent is still alive (busy or idle).
PARENT_WATCH_S = 0.5


def one_thread() -> None:
    """Limit this process to one thread in every pool it has loaded (kept until it exits)."""
    threadpool_limits(1)
    torch = sys.modules.get("torch")
    if torch is not None:  # its intra-op count is its own, besides the OpenMP runtime's
        torch.set_num_threads(1)


# A worker's context: set when a forked worker starts, never in the parent.
_worker_context: Any = None


def worker_context() -> Any:
    """The context of the pool this worker belongs to (``fork_pool``)."""
    return _worker_context


class WorkerDied(RuntimeError):
    """A pool worker ended (killed, out of memory, a crash in C) before it answered its task."""


class RemoteTraceback(Exception):
    """The traceback of an exception raised in a worker: the cause of the one re-raised here."""

    def __init__(self, text: str):
        self.text = text

    def __str__(self) -> str:
        return self.text


def _with_cause(error: BaseException, text: str) -> BaseException:
    error.__cause__ = RemoteTraceback(text)
    return error


class _Raised:
    """An exception on its way from a worker, pickled with its traceback as text."""

    def __init__(self, error: BaseException):
        self.error = error
        self.text = "".join(traceback.format_exception(error))

    def __reduce__(self):
        return _with_cause, (self.error, f'\n"""\n{self.text}"""')


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_WATCH_S)
    os._exit(1)


def exit_with_parent(parent: int) -> None:
    """End this process when ``parent`` is no longer its parent. A killed parent's pipes reach
    an idle worker as EOF, but a worker in the middle of a task (or a sweep's training run,
    which reads no pipe at all) notices nothing until it finishes: its parent changes (it is
    adopted) at once, so a daemon thread that looks every ``PARENT_WATCH_S`` ends it within a
    second, whatever signal killed the parent (SIGKILL included), and at once if the parent
    was already gone when the process started."""
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _serve(conn: Connection, context: Any, parent_ends: list[Connection], parent: int) -> None:
    global _worker_context
    # The parent's ends of every pipe so far, this worker's own among them: held open here,
    # its own end would keep ``recv`` from ever seeing EOF when the parent dies.
    for end in parent_ends:
        end.close()
    exit_with_parent(parent)
    # Ctrl-C reaches the whole process group: the parent handles it and stops the workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    one_thread()
    _worker_context = context
    while True:
        try:
            task = conn.recv()
        except EOFError:  # the parent is gone
            return
        if task is None:
            return
        fn, item = task
        try:
            answer = (True, fn(item))
        except BaseException as error:
            answer = (False, _Raised(error))
        try:
            conn.send(answer)
        except Exception as error:  # an answer that cannot be pickled fails before it is sent
            conn.send(
                (False, _Raised(RuntimeError(f"a worker could not send its answer: {error}")))
            )


class ForkPool:
    """``workers`` forked processes, each with its own pipe (``fork_pool``)."""

    def __init__(self, workers: int, context: Any = None):
        fork = mp.get_context("fork")
        self._workers: list[tuple[Any, Connection]] = []
        gc.freeze()
        try:
            for _ in range(workers):
                ours, theirs = fork.Pipe()
                parent_ends = [conn for _, conn in self._workers] + [ours]
                process = fork.Process(
                    target=_serve, args=(theirs, context, parent_ends, os.getpid()), daemon=True
                )
                process.start()
                theirs.close()
                self._workers.append((process, ours))
        except BaseException:
            self.close(kill=True)
            raise
        finally:
            gc.unfreeze()

    def _answers(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, Any]]:
        """(index, ``fn(item)``) in the order the workers finish; the pool is closed (its
        workers killed) if a task raises or the caller stops early."""
        if not self._workers:
            raise RuntimeError("this pool is closed")
        pending = deque(enumerate(items))
        idle = list(self._workers)
        busy: dict[Connection, tuple[Any, int]] = {}  # a busy worker's pipe: (process, index)
        try:
            while pending or busy:
                while pending and idle:
                    process, conn = idle.pop()
                    index, item = pending.popleft()
                    try:
                        conn.send((fn, item))
                    except BrokenPipeError:
                        raise self._died(process) from None
                    busy[conn] = (process, index)
                for conn in wait(list(busy)):
                    process, index = busy.pop(conn)
                    try:
                        ok, value = conn.recv()
                    except EOFError:
                        raise self._died(process) from None
                    if not ok:
                        raise value
                    idle.append((process, conn))
                    yield index, value
        except BaseException:  # a task's error, a dead worker, or the caller stopping early
            self.close(kill=True)
            raise

    @staticmethod
    def _died(process) -> WorkerDied:
        process.join(STOP_TIMEOUT_S)
        return WorkerDied(f"a pool worker ended (exit code {process.exitcode}) before it answered")

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator[Any]:
        """``fn(item)`` for each item, as the workers finish them."""
        for _, value in self._answers(fn, items):
            yield value

    def map(self, fn: Callable, items: Iterable) -> list:
        """``fn(item)`` for each item, in the items' order."""
        answers = dict(self._answers(fn, items))
        return [answers[i] for i in range(len(answers))]

    def close(self, kill: bool = False) -> None:
        """Stop the workers (kill them if ``kill``, or if they do not stop in time) and wait."""
        workers, self._workers = self._workers, []
        for process, conn in workers:
            if kill:
                process.kill()
            else:
                with contextlib.suppress(OSError):  # a worker that already ended
                    conn.send(None)
        for process, conn in workers:
            process.join(STOP_TIMEOUT_S)
            if process.exitcode is None:
                process.kill()
                process.join()
            conn.close()

    def __enter__(self) -> ForkPool:
        return self

    def __exit__(self, kind, error, trace) -> None:
        self.close(kill=error is not None)


def fork_pool(workers: int, context: Any = None) -> ForkPool:
    """``workers`` forked processes, each limited to one thread before its first task and
    holding ``context`` (what the parent hands its workers: a controller, its worlds), which
    the fork inherits without pickling it and a task reads with ``worker_context()``.

    The workers inherit the parent's objects frozen (``gc.freeze``, as Python's docs advise
    before a fork): their garbage collections skip them, where each full collection would
    otherwise walk the whole inherited heap and copy every page it touches. Measured: an
    attack cell played after the default go-to-ball and turn-and-shoot cells in one process
    (as ``reproduce-tables`` plays them) took 22.3 s, 14.8 s in a fresh process, 14.9 s with
    the freeze. The parent's own objects are unfrozen again once the workers exist."""
    return ForkPool(workers, context)
