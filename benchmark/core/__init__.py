"""The bottom layer: what every other layer shares and that knows nothing of the simulator,
a skill or a controller. Errors, atomic writes, paths into results/, runs/ and scratch/, the
seed schedule, progress lines, config dataclass helpers, the paper's numbers, statistics and
the worker pool.

May import: the standard library and third-party packages only (no other layer of ours).
"""
