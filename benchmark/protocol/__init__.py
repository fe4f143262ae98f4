"""The evaluation protocol: the harness that plays a cell's episodes on the evaluation seeds,
the per-episode store in results/, which cells ``reproduce-tables`` runs, provenance, and the
sweep that trains and ships the protocol's runs.

May import: ``benchmark.core``, ``sim``, ``skills``, ``training`` and the families through
``baselines.registry`` (and ``baselines.family``, ``baselines.base``, the interface).
"""
