"""Shared test helpers."""

import os
from pathlib import Path


def rooted(root: Path) -> dict[str, str]:
    """The environment of a command-line run whose results/, runs/ and scratch/ are ``root``'s
    (``benchmark.paths`` reads ``SSL_BENCH_ROOT``), so that a test never writes the repository's."""
    return {**os.environ, "SSL_BENCH_ROOT": str(root)}
