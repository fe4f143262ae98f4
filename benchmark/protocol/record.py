"""The record as a value: one results root's per-episode files, listed once and each read once.

A report is a function of a ``Record``: it asks the record for a cell's files, their episodes
and their protocol validity, and never globs or reads the file system for them itself. The
command that starts (``tables``, ``check``, ``ship``, ...) names the root and loads the record;
a record reflects the files as they were when it was loaded, so a command that plays new cells
loads its record after playing them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from benchmark.core.errors import BadInput
from benchmark.core.paths import controller_name, file_name, split_run_name
from benchmark.protocol.store import (
    REFERENCE_COLUMN,
    file_problem,
    protocol_problem,
    read_episodes,
)

# every folder of per-episode files a report reads, relative to the root
EPISODE_FOLDERS = ("episodes", "open_angle/episodes", "ablation")


@dataclass
class Record:
    """The per-episode files under ``root``: listed when loaded, each read at most once."""

    root: Path
    paths: tuple[Path, ...]
    """every per-episode file under the root's episode folders, sorted"""
    _listed: frozenset[Path] = field(init=False, repr=False)
    _by_folder: dict[Path, list[Path]] = field(init=False, repr=False)
    _episodes: dict[Path, pd.DataFrame] = field(init=False, repr=False, default_factory=dict)
    _problems: dict[Path, str | None] = field(init=False, repr=False, default_factory=dict)
    _derived: dict[Callable, Any] = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        self._listed = frozenset(self.paths)
        self._by_folder = {}
        for p in self.paths:  # the reports ask for folders thousands of times
            self._by_folder.setdefault(p.parent, []).append(p)

    @classmethod
    def load(cls, root: Path) -> Record:
        paths = {p for folder in EPISODE_FOLDERS for p in (root / folder).rglob("*.csv")}
        return cls(root, tuple(sorted(p for p in paths if "episodes" in p.relative_to(root).parts)))

    def episodes(self, path: Path) -> pd.DataFrame:
        """A per-episode file's episodes (a copy: a report may add columns to it)."""
        if path not in self._episodes:
            if path not in self._listed:
                raise BadInput(f"{path}: not a per-episode file of the record at {self.root}")
            self._episodes[path] = read_episodes(path)
        return self._episodes[path].copy()

    def has(self, path: Path) -> bool:
        """Whether ``path`` is a per-episode file of the record."""
        return path in self._listed

    def problem(self, path: Path) -> str | None:
        """Why a per-episode file is not the protocol's, or None (``store.file_problem``)."""
        if path not in self._problems:
            self._problems[path] = file_problem(self.root, path, self.episodes(path))
        return self._problems[path]

    def derived(self, report: Callable[[Record], Any]) -> Any:
        """``report(self)``, computed once per record: an intermediate several reports share.
        The caller must not modify what it gets."""
        if report not in self._derived:
            self._derived[report] = report(self)
        return self._derived[report]

    def non_protocol_files(self) -> list[tuple[Path, str]]:
        """The files of ``episodes/`` that are not a run of the evaluation protocol, and why
        (``store.protocol_problem``: their episodes, not their shipped run)."""
        out = []
        for path in self.paths:
            if path.parent.parent.parent == self.root / "episodes":
                problem = protocol_problem(self.episodes(path))
                if problem:
                    out.append((path, problem))
        return out

    def files(self, folder: Path) -> list[Path]:
        """The per-episode files directly inside ``folder``, sorted."""
        return list(self._by_folder.get(folder, ()))

    def cell_files(
        self, skill: str, controller: str, profile: str = "default"
    ) -> list[tuple[int | None, Path]]:
        """(training seed or None, file) of a controller's cell, seeds ascending: its one
        file, or one file per training seed (``<family>-seed<K>.csv``)."""
        folder = self.root / "episodes" / profile / skill
        stem = file_name(controller)
        plain = folder / f"{stem}.csv"
        if plain in self._listed:
            return [(None, plain)]
        seeded = []
        for p in self.files(folder):
            name, seed = split_run_name(p.stem)
            if name == stem and seed is not None:
                seeded.append((seed, p))
        return sorted(seeded)

    def protocol_cell(self, skill: str, controller: str, profile: str) -> pd.DataFrame | None:
        """The episodes of a non-learned controller's one file, or None."""
        files = self.cell_files(skill, controller, profile)
        if len(files) != 1 or files[0][0] is not None:
            return None
        return self.episodes(files[0][1])

    def controllers(self, profile: str) -> list[str]:
        """Every controller (a learned run counts as its family) with a file on a profile."""
        folder = self.root / "episodes" / profile
        names = {
            controller_name(split_run_name(p.stem)[0])
            for parent, paths in self._by_folder.items()
            if parent.parent == folder
            for p in paths
        }
        return sorted(names)

    def declared_reference(self, path: Path) -> str | None:
        """The outside controller a file under a declared row name records, or None."""
        df = self.episodes(path)
        if REFERENCE_COLUMN not in df:
            return None
        references = set(df[REFERENCE_COLUMN])
        if len(references) != 1:
            raise BadInput(
                f"{path}: its {REFERENCE_COLUMN!r} column names {len(references)} controllers"
            )
        return str(references.pop())
