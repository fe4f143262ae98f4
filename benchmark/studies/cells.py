"""Cells played into their per-episode files, a line each: on forks of this machine, one
cell after another, or as tasks of a Ray cluster, said as they finish."""

from __future__ import annotations

import time
from pathlib import Path

from benchmark.core.cluster import run_on_ray
from benchmark.core.progress import plural
from benchmark.protocol.harness import Cell, evaluate, play_cell, write_records
from benchmark.skills.rollout import Worlds, summarise


def play_into(
    cell: Cell,
    episodes: int,
    workers: int,
    out: Path,
    world: str = "auto",
    controller=None,
    worlds: Worlds | None = None,
) -> str:
    """Evaluate one cell (with its controller, if made already; on ``worlds``, ``play``'s),
    write its per-episode file, and say how it went."""
    start = time.perf_counter()
    records = evaluate(cell, episodes, workers, world=world, controller=controller, worlds=worlds)
    wall = time.perf_counter() - start
    write_records(records, out)
    return cell_line(cell, records, wall, plural(workers, "worker"), out)


def play_cells(
    cells: list[Cell], episodes: int, workers: int, root: Path, world: str, address: str | None
) -> None:
    """Evaluate the cells into their per-episode files under ``root``, one line each: on
    ``workers`` forks, one cell after another (on one ``Worlds``: a batched world is built
    once), or with ``address`` as tasks of a Ray cluster, printed as they finish."""
    if address is None:
        worlds = Worlds()
        for cell in cells:
            print(
                play_into(cell, episodes, workers, cell.episodes_path(root), world, worlds=worlds)
            )
        return
    calls = [(cell, episodes, None, world) for cell in cells]
    for i, (records, wall) in run_on_ray(play_cell, calls, address):
        out = cells[i].episodes_path(root)
        write_records(records, out)
        print(cell_line(cells[i], records, wall, "a Ray task", out), flush=True)


def play_available(
    cells: list[tuple[Cell, str | None]],
    episodes: int,
    workers: int,
    root: Path,
    address: str | None,
    missing: bool = False,
) -> None:
    """``play_cells`` over ``(cell, why not)`` pairs (``available_cells``'s): a cell that
    cannot run is said and skipped, and with ``missing`` one whose file is there already is
    left."""
    for cell, why_not in cells:
        if why_not:
            print(f"skip {cell.profile}/{cell.skill}/{cell.name}: {why_not}")
    playable = [
        cell
        for cell, why_not in cells
        if not why_not and not (missing and cell.episodes_path(root).is_file())
    ]
    play_cells(playable, episodes, workers, root, "auto", address)


def cell_line(cell: Cell, records: list[dict], wall: float, where: str, out: Path) -> str:
    """What a cell scored, how fast, on what, and where its file went."""
    s = summarise(records)
    n, k, mean_time = s.episodes, s.successes, s.mean_time_s
    timing = "no success" if k == 0 else f"mean time to success {mean_time:.2f} s"
    return (
        f"{cell.profile}/{cell.skill}/{cell.name}: success {k}/{n} = {k / n:.3f}, {timing}; "
        f"{plural(n, 'episode')} in {wall:.1f} s ({n / wall:.0f} episodes/s, {where}) -> {out}"
    )
