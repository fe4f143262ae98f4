"""``bench-world``: the batched world's episodes against the reference worlds', seed by seed.

Every available cell of every skill a ``BatchedWorld`` can run is played on the same 500
evaluation seeds twice, on reference ``World``s (what results/ holds) and on a BatchedWorld,
both measured here. Printed per cell: successes with Wilson intervals, outcomes that agree,
records that are identical, and the wall time of each (the issue of record's guarantee: rates
within their intervals, >= 99 % of outcomes equal). Nothing is written.
"""

from __future__ import annotations

import math
import time

from benchmark.core.seeds import PROTOCOL_EPISODES, eval_seeds
from benchmark.core.stats import wilson_interval
from benchmark.protocol.harness import Cell, make_cell_controller
from benchmark.skills import SKILLS, skill_class
from benchmark.skills.rollout import run_episodes


def _play(cell: Cell, episodes, world: str) -> tuple[list[dict], float]:
    controller = make_cell_controller(cell)
    start = time.perf_counter()
    records = run_episodes(cell.skill, cell.profile, controller, episodes, world=world)
    return records, time.perf_counter() - start


def same_record(a: dict, b: dict) -> bool:
    """Every column equal (NaN, no goal-line crossing, equal to NaN)."""
    return a.keys() == b.keys() and all(
        a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k]))
        for k in a
    )


def _rate(records: list[dict]) -> str:
    k, n = sum(r["success"] for r in records), len(records)
    lo, hi = wilson_interval(k, n)
    return f"{k / n:.3f} [{lo:.3f}, {hi:.3f}]"


def run_bench_world(cells: list[Cell], n_episodes: int = PROTOCOL_EPISODES) -> str:
    episodes = list(enumerate(eval_seeds(n_episodes)))
    lines = [
        f"{'cell':<34}{'reference':>22}{'batched world':>22}{'outcomes':>10}{'records':>9}"
        f"{'ref s':>7}{'batch s':>8}"
    ]
    for cell in cells:
        ref, ref_s = _play(cell, episodes, "reference")
        got, got_s = _play(cell, episodes, "batched")
        same_outcome = sum(a["success"] == b["success"] for a, b in zip(ref, got, strict=True))
        same = sum(same_record(a, b) for a, b in zip(ref, got, strict=True))
        lines.append(
            f"{cell.skill + '/' + cell.name:<34}{_rate(ref):>22}{_rate(got):>22}"
            f"{same_outcome:>6}/{len(ref):<3}{same:>5}/{len(ref):<3}"
            f"{ref_s:>7.1f}{got_s:>8.1f}"
        )
    lines.append(
        "outcomes: episodes whose success agrees; records: episodes whose every column "
        "(steps, return, time, end) is identical. One process each, no workers."
    )
    return "\n".join(lines)


def batchable_skills() -> list[str]:
    return [s for s in SKILLS if skill_class(s).plays_on_batched_world]
