"""The open angle (paper §IV-B and §V): how much a goalie that had watched a shooter would take
away from it. Its replays; ``benchmark.reports.open_angle`` builds the table and figure.

For every shooter with a committed ``default`` per-episode file of shoot-goalie or
shoot-moving-goalie (the random controller, the floor, aside):

- **its best-response goalie** ``y*``: the static goalie's place on the goal line, over the grid
  ``GOALIE_GRID_M``, that would have blocked the most of the goals in that file. A goal that
  crossed at ``y`` is blocked by a goalie at ``g`` when it would not clear it by the paper's
  rule (``|y - g| < robot radius + ball radius + 0.10 m``). Ties go to the grid point nearest
  the centre, then to the lower one. The shooter's own committed goals choose ``y*``: it is
  the goalie that had watched these 500 episodes, then faces them again.
- **the replays**: the 500 evaluation episodes on shoot-goalie with the goalie standing at
  ``y*`` (``best-response``), and a shoot-goalie controller's 500 on shoot-moving-goalie
  (``reactive``; a shoot-moving-goalie controller's reactive cell is its default file). The
  observation, action and success test are the same on both skills, so every controller plays
  either.

Files, under ``results/open_angle/``: ``episodes/best-response/<skill>/<cell>.csv``,
``episodes/reactive/<cell>.csv`` and ``best_response.csv`` (the ``y*`` each replay was played
at, so that a report can tell a replay whose file has changed since).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.paths import controller_name, split_run_name
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.protocol.harness import Cell, make_cell_controller, play, write_records
from benchmark.protocol.record import Record
from benchmark.protocol.store import read_episodes
from benchmark.sim.params import BallParams, FieldParams, RobotParams
from benchmark.skills.base import SkillParams
from benchmark.skills.shoot_moving_goalie import MovingGoalieParams

SHOOTING_SKILLS = ("shoot-goalie", "shoot-moving-goalie")
STATIC_SKILL, REACTIVE_SKILL = SHOOTING_SKILLS
NOT_SHOOTERS = ("random",)  # the floor: its few goals say nothing of a shooter's habit
GRID_STEP_M = 0.01  # ours: 1 cm, a tenth of the clearance the paper's success test asks
GOALIE_GRID_M = tuple(
    float(y)
    for y in np.round(
        np.arange(-MovingGoalieParams().range_m, MovingGoalieParams().range_m + 1e-9, GRID_STEP_M),
        2,
    )
)
"""goalie centres along the goal line (m): the whole of the moving goalie's range"""
BLOCK_REACH_M = RobotParams().radius_m + BallParams().radius_m + SkillParams().goalie_clearance_m
"""a goal crossing closer than this to the goalie's centre would not have cleared it"""
OPEN_ANGLE_DIR = Path("open_angle")  # under results/
BEST_RESPONSE_FILE = "best_response.csv"
assert abs(GOALIE_GRID_M[-1] - MovingGoalieParams().range_m) < 1e-9
assert MovingGoalieParams().range_m + RobotParams().radius_m <= FieldParams().goal_half_width_m


def blocked_counts(goal_y_m: np.ndarray, grid_m: tuple[float, ...] = GOALIE_GRID_M) -> np.ndarray:
    """For each goalie centre of the grid, how many of the goals (crossing y, m) it blocks."""
    y = np.asarray(goal_y_m, dtype=float)[None, :]
    return (np.abs(y - np.asarray(grid_m)[:, None]) < BLOCK_REACH_M).sum(axis=1)


def best_response_y(goal_y_m: np.ndarray, grid_m: tuple[float, ...] = GOALIE_GRID_M) -> float:
    """The grid's goalie centre that blocks the most goals; ties to the centre, then lower."""
    counts = blocked_counts(goal_y_m, grid_m)
    best = counts.max()
    return min((abs(g), g) for g, c in zip(grid_m, counts, strict=True) if c == best)[1]


@dataclass(frozen=True)
class Shooter:
    """One shooter's committed default cell, and where its replays go."""

    skill: str
    cell: str
    """``handcoded``, ``ddpg-seed2``, ...: the default file's name"""
    reference: str | None = None
    """the outside controller behind a declared row name (``store.declared_reference``)"""

    @property
    def controller(self) -> Cell:
        if self.reference is not None:
            return Cell(self.skill, self.reference, row=self.cell)
        family, seed = split_run_name(controller_name(self.cell))
        return Cell(self.skill, family, training_seed=seed)

    def default_path(self, root: Path) -> Path:
        return root / "episodes" / "default" / self.skill / f"{self.cell}.csv"

    def best_response_path(self, root: Path) -> Path:
        folder = root / OPEN_ANGLE_DIR / "episodes" / "best-response" / self.skill
        return folder / f"{self.cell}.csv"

    def reactive_path(self, root: Path) -> Path:
        """A shoot-goalie shooter's replay against the reactive goalie; a shoot-moving-goalie
        shooter's default file is its reactive cell."""
        if self.skill == REACTIVE_SKILL:
            return self.default_path(root)
        return root / OPEN_ANGLE_DIR / "episodes" / "reactive" / f"{self.cell}.csv"

    def goals_y_m(self, root: Path) -> np.ndarray:
        df = read_episodes(self.default_path(root))
        return df.loc[df["success"], "crossing_y"].to_numpy(dtype=float)


def shooters(record: Record) -> list[Shooter]:
    """Every shooter with a committed default file of the shooting skills."""
    out = []
    for skill in SHOOTING_SKILLS:
        for path in record.files(record.root / "episodes" / "default" / skill):
            if split_run_name(path.stem)[0] not in NOT_SHOOTERS:
                out.append(Shooter(skill, path.stem, record.declared_reference(path)))
    return out


def play_replays(
    shooter: Shooter, root: Path, episodes: int = PROTOCOL_EPISODES, workers: int = 2
) -> tuple[float, list[dict], list[dict] | None]:
    """``y*`` and the shooter's episodes against the goalie standing there, then (for a
    shoot-goalie shooter) against the reactive goalie; None where its default file is that."""
    goalie_y = best_response_y(shooter.goals_y_m(root))
    controller = make_cell_controller(shooter.controller)
    label = f"{shooter.skill}/{shooter.cell}"
    best = play(
        controller,
        STATIC_SKILL,
        "default",
        episodes,
        workers,
        label=f"{label} vs goalie at {goalie_y:+.2f} m",
        env_options={"goalie_y_m": goalie_y},
    )
    reactive = None
    if shooter.skill == STATIC_SKILL:
        reactive = play(
            controller, REACTIVE_SKILL, "default", episodes, workers, label=f"{label} vs reactive"
        )
    return goalie_y, best, reactive


def write_replays(
    results: list[tuple[Shooter, float, list[dict], list[dict] | None]], root: Path
) -> list[Path]:
    """Each shooter's replay files and the ``y*`` table, written atomically."""
    written = []
    for shooter, _, best, reactive in results:
        write_records(best, shooter.best_response_path(root))
        written.append(shooter.best_response_path(root))
        if reactive is not None:
            write_records(reactive, shooter.reactive_path(root))
            written.append(shooter.reactive_path(root))
    played = recorded_goalie_y(root)
    played.update({(s.skill, s.cell): y for s, y, _, _ in results})
    rows = [[skill, cell, f"{y:+.2f}"] for (skill, cell), y in sorted(played.items())]
    table = root / OPEN_ANGLE_DIR / BEST_RESPONSE_FILE
    write_text_atomic(table, csv_text(["skill", "cell", "goalie_y_m"], rows))
    return [*written, table]


def recorded_goalie_y(root: Path) -> dict[tuple[str, str], float]:
    """(skill, cell) -> the ``y*`` its best-response replay was played at."""
    table = root / OPEN_ANGLE_DIR / BEST_RESPONSE_FILE
    if not table.is_file():
        return {}
    df = pd.read_csv(table)
    return {(r.skill, r.cell): float(r.goalie_y_m) for r in df.itertuples()}
