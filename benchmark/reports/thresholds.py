"""``results/thresholds.toml``, the CI check's floors, computed from the committed per-episode
files under one rule (``python -m benchmark thresholds``), never typed: every default cell
whose first ``CHECK_EPISODES`` evaluation episodes (what ``check`` plays again) succeed at
least ``ELIGIBLE_FROM`` of the time gets a floor at its measured count less ``MARGIN_EPISODES``,
as a rate rounded down to 0.01. A fresh check replays those episodes bit for bit, so a floor
can sit this close: the margin leaves room for an evaluation change that moves an episode or
two of a chaotic trajectory, and a drop of ``CATCHES_DROP`` (6 of 200 episodes) always fails
(at most 2 + 2 episodes of margin and rounding lie under the measured count). A cell below
``ELIGIBLE_FROM`` gets none (a floor near 0 could hardly fail). The random controller, the
floor of every table, and cells that are not the protocol's are left out. (Before: the 99 %
Wilson interval's lower end, 0.04-0.10 under the measured rates: 8-20 episodes of 200 could
be lost before ``check`` failed.)"""

from __future__ import annotations

from benchmark.core.paths import split_run_name
from benchmark.core.seeds import CHECK_EPISODES
from benchmark.protocol.record import Record
from benchmark.skills import SKILLS

ELIGIBLE_FROM = 0.10
MARGIN_EPISODES = 2
CATCHES_DROP = 0.03  # the verdicts issue's: a drop this large on any checked cell fails
NOT_CHECKED = ("random",)


def floor_of(successes: int, n: int) -> float:
    """The rule: the measured count less ``MARGIN_EPISODES``, as a rate rounded down to 0.01
    (exact in integers: no rate's binary rounding moves a floor)."""
    return max(0, (successes - MARGIN_EPISODES) * 100 // n) / 100


def floors(record: Record) -> dict[str, list[tuple[str, float, int, int]]]:
    """skill -> [(cell, floor, successes, episodes)] for every eligible default cell."""
    out: dict[str, list[tuple[str, float, int, int]]] = {}
    for skill in SKILLS:
        for path in record.files(record.root / "episodes" / "default" / skill):
            family, _ = split_run_name(path.stem)
            if family in NOT_CHECKED or record.declared_reference(path) is not None:
                continue
            df = record.episodes(path)
            if record.problem(path) is not None:
                continue
            first = df["success"].to_numpy(bool)[:CHECK_EPISODES]
            k, n = int(first.sum()), len(first)
            if k / n >= ELIGIBLE_FROM:
                out.setdefault(skill, []).append((path.stem, floor_of(k, n), k, n))
    return out


def thresholds_text(record: Record) -> str:
    lines = [
        "# Minimum success rate per (skill, controller), checked by `python -m benchmark check`",
        "# (and so by the tests and CI) on fresh runs of the first 200 evaluation episodes,",
        "# default profile. Written by `python -m benchmark thresholds` from the committed",
        "# per-episode files, under one rule: every cell whose first 200 episodes succeed at",
        f"# least {ELIGIBLE_FROM:.2f} of the time has a floor at its measured count less "
        f"{MARGIN_EPISODES} episodes,",
        "# as a rate rounded down to 0.01 (the check replays the same episodes bit for bit, so",
        f"# a drop of {CATCHES_DROP:.2f} always fails); the others have none (a floor near 0",
        "# could hardly fail); the random controller is the tables' floor and is not checked.",
        "# A learned family's run is named <family>-seed<K>.",
    ]
    for skill, cells in floors(record).items():
        lines += ["", f"[{skill}]"]
        width = max(len(cell) for cell, *_ in cells)
        for cell, floor, k, n in cells:
            setting = f"{cell:<{width}} = {floor:.2f}"
            lines.append(f"{setting}  # measured {k / n:.3f} ({k}/{n})")
    return "\n".join(lines) + "\n"
