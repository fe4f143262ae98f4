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
    """The environment of a command-line run whose results/, runs/ and scratch/ are ``root``'s
    (``benchmark.paths`` reads ``SSL_BENCH_ROOT``), so that a test never writes the repository's."""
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
