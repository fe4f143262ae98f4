"""``results/composition_handoffs.md``: where a play loses what the product of its primitives
promises (issue 52). For each play cell and each stage, the stage's success on the states the
previous stage handed it, beside its primitive's success on its own skill, and what those
states look like beside the primitive's own starts (``benchmark.protocol.handoffs`` replays
the record's episodes to record them).

A stage *passes* when the play goes on from it at least once: go-to-ball when the turn is
first handed the ball, the turn when the shot is, the shot when the episode scores. The states
are the first each stage is handed (as the play sees them, vision noise included); the
table gives their medians: the ball's distance (go-to-ball), the goal centre's distance and
bearing off the heading, and the robot's speed. A primitive's own success asks more or less of
it than its stage does: go-to-ball's skill ends at a touch where the play needs the ball held,
and turn-and-shoot's at a goal where the play's turn needs only the aim.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from baselines.registry import play_stages
from benchmark.core.paths import split_run_name
from benchmark.core.stats import wilson_interval
from benchmark.protocol.handoffs import HANDOFFS, PROFILE, STARTS
from benchmark.protocol.record import Record
from benchmark.reports.composition import part_files, plays
from benchmark.reports.markdown import interval_text, md_table

OUT = "composition_handoffs.md"
COLUMNS = [
    "play",
    "stage (primitive)",
    "handed",
    "passes [95 %]",
    "primitive on its own skill",
    "handed: ball / goal m, bearing (abs) °, speed m/s",
    "own starts: ball / goal m, bearing (abs) °, speed m/s",
]


def _medians(df: pd.DataFrame, prefix: str) -> str:
    """``0.41 / 2.95 m, 12°, 0.03 m/s``: the fields' medians (— where there is none)."""

    def med(name: str, scale: float = 1.0, absolute: bool = False) -> str:
        values = df[f"{prefix}{name}"].to_numpy(float)
        values = values[~np.isnan(values)]
        if not len(values):
            return "—"
        return f"{np.median(np.abs(values) if absolute else values) * scale:.2f}"

    bearing = med("goal_bearing_rad", 180.0 / math.pi, absolute=True)
    return (
        f"{med('ball_distance_m')} / {med('goal_distance_m')} m, {bearing}°, {med('speed_mps')} m/s"
    )


def _passed(df: pd.DataFrame, k: int) -> np.ndarray:
    """Of the episodes whose stage ``k`` was handed, which went on from it."""
    stages = list(play_stages())
    if k + 1 < len(stages):
        return ~df[f"{stages[k + 1].replace('-', '_')}_speed_mps"].isna().to_numpy()
    return df["success"].astype(str).eq("True").to_numpy()


def handoff_rows(record: Record) -> list[list[str]]:
    """The table's rows, a play's stages in order, from the two files and the record."""
    episodes = pd.read_csv(record.root / HANDOFFS)
    starts = pd.read_csv(record.root / STARTS)
    by_name = {f.name: f for f in plays()}
    rows = []
    for name, df in episodes.groupby("play", sort=False):
        family, seed = split_run_name(name)
        fam = by_name.get(family) or by_name.get(name)
        parts, files = part_files(record, PROFILE, fam, seed) if fam else ({}, [])
        own = dict(zip(parts, files, strict=True)) if files else {}
        for k, (stage, skill) in enumerate(play_stages().items()):
            prefix = f"{stage.replace('-', '_')}_"
            handed = df[~df[f"{prefix}speed_mps"].isna()]
            passed = _passed(handed, k)
            rate = (
                interval_text(passed.mean(), *wilson_interval(int(passed.sum()), len(passed)))
                if len(passed)
                else "—"
            )
            mine = own.get(skill)
            own_rate = f"{mine['success'].mean():.3f}" if mine is not None else "—"
            own_starts = starts[starts["skill"] == skill]
            rows.append(
                [
                    name,
                    f"{stage} ({parts.get(skill, '?')})",
                    f"{len(handed)}",
                    rate,
                    own_rate,
                    _medians(handed, prefix) if len(handed) else "—",
                    _medians(own_starts, ""),
                ]
            )
    return rows


def handoff_table(record: Record) -> str | None:
    """The table's markdown, or None while the record has no hand-off replays."""
    if not (record.root / HANDOFFS).is_file() or not (record.root / STARTS).is_file():
        return None
    lines = [
        "# Hand-offs: what each stage of a play is handed",
        "",
        (__doc__ or "").split("\n\n", 1)[1].replace("\n", " ").strip(),
        "",
        f"Profile `{PROFILE}`, the plays' 500 evaluation episodes (replayed; each outcome "
        "equal to its per-episode file's). *Handed*: the episodes in which the stage got the "
        "ball; *passes*: the share of them it went on from, with a 95 % Wilson interval; "
        "*primitive on its own skill*: the same controller's success on its skill's own "
        "starts (Table II's cell).",
        "",
        *md_table(COLUMNS, handoff_rows(record)),
    ]
    return "\n".join(lines) + "\n"
