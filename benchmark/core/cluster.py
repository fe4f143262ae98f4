"""Calls on a Ray cluster: each call one task of one CPU, answered as it finishes.

The record's commands (``reproduce-tables``, ``check``, ``compare``) hand their cells here when
given ``--address``: ``local`` starts a Ray instance on this machine for the command's length,
any other address (``auto``, ``ray://head:10001``) joins a running cluster. A cell's records
depend on its policy and seeds alone (``benchmark.protocol.harness``), so a task writes the
same bytes as the fork pool; the driver writes every file, so a node needs no shared folder
for its answers. It does need the policies: every node has the repository at the record's
commit, installed (``pip install -e '.[ray]'``), at the path ``$SSL_BENCH_ROOT`` names (the
driver's root is handed to every task), and ``module:factory`` controllers importable there
(the driver's working folder is put on each task's ``PYTHONPATH``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from benchmark.core.errors import BadInput
from benchmark.core.paths import repository_root

LOCAL = "local"  # Ray's own name for "start an instance here"


def run_on_ray(
    fn: Callable[..., Any], calls: Sequence[tuple], address: str
) -> Iterator[tuple[int, Any]]:
    """``(i, fn(*calls[i]))`` for every call, in the order the tasks finish. A task's
    ``BadInput`` is raised here as itself, a one-line error; any other exception as Ray's
    error with the task's traceback. A Ray instance this starts is shut down when the
    iteration ends."""
    try:
        import ray
    except ImportError:
        raise BadInput("--address needs Ray: pip install -e '.[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(**init_options(address))
    try:
        task = ray.remote(num_cpus=1)(fn)
        pending = {task.remote(*args): i for i, args in enumerate(calls)}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            try:
                answer = ray.get(done[0])
            except ray.exceptions.RayTaskError as err:
                if isinstance(err.cause, BadInput):  # bad input, said in one line here too
                    raise err.cause from None
                raise  # a bug keeps Ray's traceback of the task
            yield pending.pop(done[0]), answer
    finally:
        if started_here:
            ray.shutdown()


def init_options(address: str) -> dict:
    """``ray.init``'s arguments for ``address``: the driver's root and working folder reach
    every task through its environment, not through the folder a worker happens to start in."""
    path = os.pathsep.join(p for p in (os.getcwd(), os.environ.get("PYTHONPATH")) if p)
    env = {"SSL_BENCH_ROOT": str(Path(repository_root())), "PYTHONPATH": path}
    options = {
        "address": address,
        "include_dashboard": False,
        "log_to_driver": False,
        "runtime_env": {"env_vars": env},
    }
    if address == LOCAL:
        options["_node_ip_address"] = "127.0.0.1"  # a laptop's cluster needs no network
    return options
