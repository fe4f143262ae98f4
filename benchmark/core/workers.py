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
"""

from __future__ import annotations

import gc
import multiprocessing as mp
import sys
from multiprocessing.pool import Pool
from typing import Any

from threadpoolctl import threadpool_limits


def one_thread() -> None:
    """Limit this process to one thread in every pool it has loaded (kept until it exits)."""
    threadpool_limits(1)
    torch = sys.modules.get("torch")
    if torch is not None:  # its intra-op count is its own, besides the OpenMP runtime's
        torch.set_num_threads(1)


# A worker's context: set by the pool's initializer in each forked worker, never in the parent.
_worker_context: Any = None


def _start_worker(context: Any) -> None:
    global _worker_context
    one_thread()
    _worker_context = context


def fork_pool(workers: int, context: Any = None) -> Pool:
    """``workers`` forked processes, each limited to one thread before its first task and
    holding ``context`` (what the parent hands its workers: a controller, its worlds), which
    the fork inherits without pickling it and a task reads with ``worker_context()``.

    The workers inherit the parent's objects frozen (``gc.freeze``, as Python's docs advise
    before a fork): their garbage collections skip them, where each full collection would
    otherwise walk the whole inherited heap and copy every page it touches. Measured: an
    attack cell played after the default go-to-ball and turn-and-shoot cells in one process
    (as ``reproduce-tables`` plays them) took 22.3 s, 14.8 s in a fresh process, 14.9 s with
    the freeze. The parent's own objects are unfrozen again once the workers exist."""
    gc.freeze()
    try:
        return mp.get_context("fork").Pool(workers, initializer=_start_worker, initargs=(context,))
    finally:
        gc.unfreeze()


def worker_context() -> Any:
    """The context of the pool this worker belongs to (``fork_pool``)."""
    return _worker_context
