"""``bench-cluster``: the same cells on the fork pool and on a local Ray cluster, timed in one
run of this command, with their per-episode files' bytes compared."""

from __future__ import annotations

import time

from benchmark.core.cluster import LOCAL, run_on_ray
from benchmark.protocol.harness import Cell, evaluate, play_cell, records_to_csv
from benchmark.skills.rollout import Worlds


def run_bench_cluster(cells: list[Cell], episodes: int, workers: int = 2) -> str:
    """The cells one after another on ``workers`` forks (one ``Worlds``, as ``reproduce-tables``
    plays them), then as tasks of a Ray instance started here, one CPU each."""
    start = time.perf_counter()
    worlds = Worlds()
    forked = [evaluate(cell, episodes, workers, worlds=worlds) for cell in cells]
    fork_wall = time.perf_counter() - start
    start = time.perf_counter()
    on_ray: list = [None] * len(cells)
    for i, (records, _) in run_on_ray(play_cell, [(c, episodes) for c in cells], LOCAL):
        on_ray[i] = records
    ray_wall = time.perf_counter() - start  # Ray's start and shutdown included
    differ = [  # as the files would hold them (a NaN is not equal to itself)
        c.name
        for c, a, b in zip(cells, forked, on_ray, strict=True)
        if records_to_csv(a) != records_to_csv(b)
    ]
    same = "the same records" if not differ else f"DIFFERENT records: {', '.join(differ)}"
    return (
        f"{len(cells)} cells of {episodes} episodes: fork pool ({workers} workers) "
        f"{fork_wall:.1f} s, local Ray {ray_wall:.1f} s (its start included): "
        f"{fork_wall / ray_wall:.2f}x; {same}"
    )
