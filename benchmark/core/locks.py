"""One ship of the record at a time.

A ship copies runs into ``results/policies/``, plays their cells and rewrites
``metadata.json``, the tables and the check's floors: a read-modify-write of files two ships
would race on (one's runs missing from the other's ``metadata.json``). ``record_lock`` holds an
exclusive ``fcntl.flock`` on a file beside the runs while a ship works; a second ship says that
it waits and waits, then gives up with one line after ``timeout_s`` rather than hang. The lock
goes with the process that holds it, however it ends (the kernel releases it), so a killed
ship never leaves the record locked.
"""

from __future__ import annotations

import fcntl
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from benchmark.core.errors import BadInput

SHIP_LOCK = ".ship.lock"  # under runs/, beside what ships
SHIP_TIMEOUT_S = 3600.0  # ours: a ship takes minutes; an hour's wait is another ship stuck
POLL_S = 1.0  # ours: how often a waiting ship tries the lock again


@contextmanager
def record_lock(
    path: Path, timeout_s: float = SHIP_TIMEOUT_S, out: Callable[[str], None] = print
) -> Iterator[None]:
    """Hold the lock file ``path`` (made if missing) for the ``with`` block."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        waited = None
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if waited is None:
                    waited = time.monotonic()
                    out(f"another ship holds the record ({path}): waiting for it")
                elif time.monotonic() - waited > timeout_s:
                    raise BadInput(
                        f"another ship has held the record for {timeout_s:.0f} s ({path}); "
                        "nothing shipped"
                    ) from None
                time.sleep(min(POLL_S, timeout_s))
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
