"""The command line (``python -m benchmark``, ``ssl-bench``): it parses, checks its flags and
dispatches to the layers below; it holds no logic of its own.

May import: every layer. Its commands import what they need when they run, so that ``--help``
loads none of scipy, torch or matplotlib.
"""

from benchmark.cli.main import build_parser, main

__all__ = ["build_parser", "main"]
