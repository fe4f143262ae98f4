"""``bench-sweep``: the sweep's local pool against running the same runs one after another,
measured in one run of this command, and what that means for the whole protocol."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from benchmark.core.paths import results_dir
from benchmark.protocol.plans import Plan
from benchmark.protocol.provenance import shipped_policies
from benchmark.protocol.sweep import sweep


def bench_plan(runs: int, steps: int) -> Plan:
    """``runs`` short DDPG turn-and-shoot runs (training seeds 1..runs) of ``steps`` steps."""
    overrides = {
        "total_steps": steps,
        "snapshot_every": steps,
        "checkpoint_every": steps,
        "validation_episodes": 20,
        "curve_episodes": 0,
        "buffer_size": 10 * steps,
        "demonstrations": min(2_000, steps),
    }
    seeds = tuple(range(1, runs + 1))
    return Plan("bench", ("ddpg",), ("turn-and-shoot",), seeds, {"ddpg": overrides}, tuning=False)


def run_bench_sweep(runs: int = 4, steps: int = 3_000) -> str:
    plan = bench_plan(runs, steps)
    walls = {}
    for slots in (1, os.cpu_count() or 1):
        with tempfile.TemporaryDirectory() as root:
            start = time.perf_counter()
            results = sweep(plan, Path(root), slots=slots, out=lambda _: None)
            walls[slots] = time.perf_counter() - start
            failed = [r for _, r in results if r["status"] == "failed"]
            if failed:
                raise RuntimeError(f"bench run failed: {failed[0]}")
    (one, one_wall), (many, many_wall) = sorted(walls.items())
    recorded = sum(p.get("training_wall_s") or 0 for p in shipped_policies(results_dir()))
    lines = [
        f"{runs} DDPG runs of {steps:,} steps: one at a time {one_wall:.1f} s, "
        f"{many} at a time {many_wall:.1f} s: {one_wall / many_wall:.2f}x",
        f"the shipped runs recorded {recorded / 3600:.2f} h of training (each run's own wall "
        f"time, measured two side by side): the protocol takes about "
        f"{recorded / 3600 / (one_wall / many_wall):.1f} h with the pool "
        f"(projected from the ratio above, not measured whole)",
    ]
    return "\n".join(lines)
