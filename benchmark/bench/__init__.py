"""The speed benchmarks behind ``bench-sim``, ``bench-train``, ``bench-world`` and
``bench-sweep``: each prints figures as ratios against a reference measured in the same run.

May import: every layer below the command line. Nothing imports it but ``benchmark.cli``.
"""
