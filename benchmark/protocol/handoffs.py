"""The hand-off table's episodes (issue 52): what each stage of a play is handed, against the
starts its primitive was made for.

Every play cell of the record is played again on the default profile, on its own evaluation
seeds, with the play recording the state each stage is first handed (``Play.handoffs``:
``baselines.plays.play.HANDOFF_FIELDS``). The replays are the record's own episodes: each
one's outcome must equal its committed per-episode file's, or nothing is written. Beside them,
each primitive's own starting states on the same seeds, seen through the same fields
(``own_starts``), so that ``benchmark.reports.handoffs`` can set a stage's success on what it
was handed beside its primitive's on its own skill.

``results/composition/handoffs.csv``: one row per (play cell, episode); ``results/composition/
handoff_starts.csv``: one row per (primitive skill, episode).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from baselines.registry import play_stages, recording_handoffs
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import PROTOCOL_EPISODES, eval_seeds
from benchmark.protocol.harness import Cell, evaluate, make_cell_controller
from benchmark.protocol.record import Record
from benchmark.skills import skill_class
from benchmark.skills.observations import ATTACK_VIEWS, HANDOFF_FIELDS, AttackObs, handoff_state

HANDOFFS = Path("composition/handoffs.csv")
STARTS = Path("composition/handoff_starts.csv")
PROFILE = "default"
STAGE_FIELDS = [f"{s.replace('-', '_')}_{f}" for s in play_stages() for f in HANDOFF_FIELDS]
HEADER = ["play", "episode", "seed", "success", "stage", "returns", *STAGE_FIELDS]
STARTS_HEADER = ["skill", "episode", "seed", *HANDOFF_FIELDS]


def _value(v) -> str:
    if isinstance(v, float):
        return "" if np.isnan(v) else f"{v:.6f}"
    return str(v)


def handoff_rows(
    record: Record, cells: list[Cell], workers: int = 2, out: Callable[[str], None] = print
) -> list[list[str]]:
    """Each play cell's episodes again, with its hand-offs; ValueError if an outcome differs
    from the cell's committed file (the replay would not be of the record's episodes)."""
    rows = []
    for cell in cells:
        recording = recording_handoffs(make_cell_controller(cell))
        records = evaluate(cell, PROTOCOL_EPISODES, workers, controller=recording)
        committed = record.episodes(cell.episodes_path(record.root))
        if [bool(r["success"]) for r in records] != committed["success"].astype(bool).tolist():
            raise ValueError(f"{cell.name}: the replay's outcomes are not its committed file's")
        rows += [[cell.name, *(_value(r[h]) for h in HEADER[1:])] for r in records]
        out(f"{cell.name}: {sum(bool(r['success']) for r in records)}/{len(records)} replayed")
    return rows


def own_starts(skill: str, episodes: int = PROTOCOL_EPISODES) -> np.ndarray:
    """``HANDOFF_FIELDS`` of the primitive's own first observations on the evaluation seeds
    (rows; NaN where its observation has no such field: go-to-ball sees no goal)."""
    env = skill_class(skill)(profile=PROFILE)
    view = list(ATTACK_VIEWS[skill])
    rows = np.full((episodes, len(AttackObs)), np.nan)
    for k, seed in enumerate(eval_seeds(episodes)):
        obs, _ = env.reset(seed=seed)
        rows[k, view] = obs
    env.close()
    return handoff_state(rows)


def write_handoffs(record: Record, cells: list[Cell], workers: int = 2, out=print) -> list[Path]:
    """Both files under the record's root (only the protocol's record: 500 episodes a cell)."""
    rows = handoff_rows(record, cells, workers, out)
    starts = []
    for skill in play_stages().values():
        seeds = eval_seeds(PROTOCOL_EPISODES)
        for k, state in enumerate(own_starts(skill)):
            starts.append([skill, k, int(seeds[k]), *(_value(float(v)) for v in state)])
    paths = [record.root / HANDOFFS, record.root / STARTS]
    write_text_atomic(paths[0], csv_text(HEADER, rows))
    write_text_atomic(paths[1], csv_text(STARTS_HEADER, starts))
    return paths
