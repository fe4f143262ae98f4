"""What each study does (its declaration: ``benchmark.studies``), and the one runner.

A study's ``Steps`` are: ``play`` (its episodes into the run's root), ``tables`` (its table
files, as a function of the record alone) and ``figures``; ``finish`` is the paper's
provenance. ``run_study`` plays a study, loads the ``Record`` once, writes every study's
tables from it (a study's episodes can move another's tables: a perturbation names the
transfer table's cause, a play the composition claim), then the study's own figures.
``every_table`` is the union the runner writes and ``check`` holds the committed files to.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from baselines.registry import best_choice, is_play
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import PLAY_BEST_CHOICE, PLAY_BEST_ON_PLAY_CHOICE
from benchmark.protocol import composition, handoffs
from benchmark.protocol.ablation import evaluate_ablation, shipped_runs, write_ablation_episodes
from benchmark.protocol.open_angle import play_replays, shooters, write_replays
from benchmark.protocol.provenance import write_metadata
from benchmark.protocol.record import Record
from benchmark.protocol.reproduce import available_cells, perturbation_cells, planned_cells
from benchmark.reports import ablation, open_angle
from benchmark.reports.aggregate import profiles_figure
from benchmark.reports.composition import composition_tables
from benchmark.reports.doc_blocks import sync_doc_blocks
from benchmark.reports.figures import (
    fig5_goal_line,
    learned_renderings,
    renderings,
    training_figures,
)
from benchmark.reports.handoffs import OUT as HANDOFF_TABLE
from benchmark.reports.handoffs import handoff_table
from benchmark.reports.notebook import run_notebook
from benchmark.reports.report import paper_tables
from benchmark.reports.transfer import perturbation_figure, perturbation_tables
from benchmark.studies import MISSING, STUDIES, Study, dest
from benchmark.studies.cells import play_available, play_cells


@dataclass(frozen=True)
class StudyRun:
    """One run of a study: where it reads and writes, and its flags."""

    results: Path
    """the committed record: its shipped policies and choices are read from here"""
    root: Path
    """where this run writes: ``results`` for the protocol, a scratch folder else"""
    episodes: int
    workers: int
    protocol: bool
    """the protocol's episode count: only then does a run write its tables into results/"""
    address: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    """the study's own flags, by their destination names"""
    git: dict | None = None
    """the checkout's state as the run began (the record names it)"""
    repo: Path | None = None
    """the repository whose docs quote the record: given only when ``root`` is the record"""

    def flag(self, name: str) -> Any:
        return self.options.get(dest(name))


Files = dict[Path, str]


def _no_figures(record: Record, run: StudyRun) -> list[Path]:
    return []


@dataclass(frozen=True)
class Steps:
    play: Callable[[StudyRun], None]
    tables: Callable[[Record], Files]
    figures: Callable[[Record, StudyRun], list[Path]] = _no_figures
    finish: Callable[[StudyRun, float], None] | None = None
    """after the figures, given the run's start (``time.perf_counter``)"""


def _pair(names: tuple[str, str], built: tuple[str, str] | None, root: Path) -> Files:
    return {} if built is None else {root / n: text for n, text in zip(names, built, strict=True)}


# -- the paper's tables (reproduce-tables) ------------------------------------------------------


def _reproduce(run: StudyRun) -> None:
    if not run.protocol:  # a folder of its own, made anew: a user's other scratch files stay out
        shutil.rmtree(run.root / "episodes", ignore_errors=True)
    cells, skipped = planned_cells(run.results, run.root)  # refused before anything plays
    for line in skipped:
        print(line)
    play_cells(cells, run.episodes, run.workers, run.root, run.flag("--world"), run.address)


def paper_figures(record: Record, renders: bool) -> list[Path]:
    """Fig. 5, the families' profile figure, the open angle, the training figures and (with
    ``renders``) the episode renderings: every figure ``reproduce-tables`` draws."""
    paths = [fig5_goal_line(record), profiles_figure(record), open_angle.open_angle_figure(record)]
    paths += training_figures(record)
    if renders:
        paths += renderings(record.root) + learned_renderings(record.root)
    return [p for p in paths if p is not None]


def _reproduce_finish(run: StudyRun, started: float) -> None:
    if run.repo is not None:
        notebook = run_notebook(run.repo)
        if notebook is not None:
            print(f"wrote {notebook}")  # what the notebook shows is the record's
    wall = time.perf_counter() - started
    print(f"wrote {write_metadata(run.root, {'reproduce-tables': wall}, run.git or {})}")


# -- perturbations ------------------------------------------------------------------------------


def _perturbations(run: StudyRun) -> None:
    cells = perturbation_cells(run.results)
    wanted = run.flag("--family")
    if wanted:
        unknown = sorted(set(wanted) - {c.controller for c, _ in cells})
        if unknown:
            raise BadInput(f"--family {', '.join(unknown)}: no such controller has cells")
        cells = [(c, why) for c, why in cells if c.controller in wanted]
    play_available(cells, run.episodes, run.workers, run.root, run.address, run.flag(MISSING))


def _perturbation_tables(record: Record) -> Files:
    return _pair(
        ("perturbations.csv", "perturbations.md"), perturbation_tables(record), record.root
    )


def _perturbation_figures(record: Record, run: StudyRun) -> list[Path]:
    path = perturbation_figure(record, record.root / "fig_perturbations.png")
    return [] if path is None else [path]


# -- the turn-and-shoot ablation ----------------------------------------------------------------


def _ablation(run: StudyRun) -> None:
    if not shipped_runs(run.results):
        raise BadInput("no ablation run is shipped (make train-ablation ship-ablation)")
    results = evaluate_ablation(run.results, run.episodes, run.workers)
    moved = [(run.root / path.relative_to(run.results), records) for path, records in results]
    for path in write_ablation_episodes(moved):
        print(f"wrote {path}")


def _ablation_tables(record: Record) -> Files:
    return ablation.ablation_files(record.root) if shipped_runs(record.root) else {}


def _ablation_figures(record: Record, run: StudyRun) -> list[Path]:
    return [ablation.write_ablation_figure(record.root)] if shipped_runs(record.root) else []


# -- the open angle -----------------------------------------------------------------------------


def _open_angle(run: StudyRun) -> None:
    committed = Record.load(run.results)
    todo = shooters(committed)
    if not todo:
        raise BadInput("no shoot-goalie or shoot-moving-goalie cell has a default file yet")
    if run.flag(MISSING):
        measured = open_angle.measure(committed)
        ready = {m.shooter for m in measured if m.best_response is not None}
        ready &= {m.shooter for m in measured if m.reactive is not None}
        todo = [s for s in todo if s not in ready]
    replays = []
    for shooter in todo:
        goalie_y, best, reactive = play_replays(shooter, run.results, run.episodes, run.workers)
        replays.append((shooter, goalie_y, best, reactive))
        print(f"{shooter.skill}/{shooter.cell}: y* = {goalie_y:+.2f} m")
    for path in write_replays(replays, run.root):
        print(f"wrote {path}")


def _open_angle_tables(record: Record) -> Files:
    built = open_angle.open_angle_tables(record)
    return _pair(("open_angle.csv", "open_angle.md"), built, record.root)


def _open_angle_figures(record: Record, run: StudyRun) -> list[Path]:
    path = open_angle.open_angle_figure(record)
    return [] if path is None else [path]


# -- composition --------------------------------------------------------------------------------


def _composition(run: StudyRun) -> None:
    if run.flag("--handoffs"):  # the record's own play cells, as they are: no choice made again
        _replay_handoffs(run)
        return
    missing = run.flag(MISSING)
    if run.protocol and not missing:
        rows = composition.choose_best(run.results, composition.VALIDATION_EPISODES, run.workers)
        for r in (r for r in rows if r["chosen"]):
            print(
                f"play-best takes {r['skill']} from {r['controller']} "
                f"({r['successes']}/{r['validation_episodes']} validation episodes)"
            )
        print(f"wrote {composition.write_choice(rows, run.results / PLAY_BEST_CHOICE)}")
    on_play = run.results / PLAY_BEST_ON_PLAY_CHOICE
    if run.protocol and not (missing and on_play.is_file()):
        best = best_choice(run.results / PLAY_BEST_CHOICE)
        episodes = composition.VALIDATION_EPISODES
        known = composition.known_scores(on_play, episodes)
        rows = composition.choose_on_play(run.results, best, episodes, run.workers, known)
        for r in (r for r in rows if r["chosen"]):
            print(
                f"play-best-on-play takes {r['skill']} from {r['controller']} "
                f"(the play {r['successes']}/{r['validation_episodes']} on attack's validation)"
            )
        print(f"wrote {composition.write_choice(rows, on_play)}")
    cells = [(c, why) for c, why in available_cells(run.results) if is_play(c.controller)]
    play_available(cells, run.episodes, run.workers, run.root, run.address, missing)


def _replay_handoffs(run: StudyRun) -> None:
    if not run.protocol:
        raise BadInput("--handoffs replays the record's own 500-episode play cells")
    cells = [(c, why) for c, why in available_cells(run.results) if is_play(c.controller)]
    played = [c for c, why in cells if why is None and c.profile == handoffs.PROFILE]
    record = Record.load(run.results)
    out = partial(print, flush=True)
    for path in handoffs.write_handoffs(record, played, run.workers, out=out):
        print(f"wrote {path}")


def _composition_tables(record: Record) -> Files:
    files = _pair(("composition.csv", "composition.md"), composition_tables(record), record.root)
    handed = handoff_table(record)
    if handed is not None:
        files[record.root / HANDOFF_TABLE] = handed
    return files


STEPS: dict[str, Steps] = {
    "reproduce-tables": Steps(
        _reproduce,
        paper_tables,
        lambda record, run: paper_figures(record, renders=not run.flag("--no-renders")),
        _reproduce_finish,
    ),
    "perturbations": Steps(_perturbations, _perturbation_tables, _perturbation_figures),
    "ablation": Steps(_ablation, _ablation_tables, _ablation_figures),
    "open-angle": Steps(_open_angle, _open_angle_tables, _open_angle_figures),
    "composition": Steps(_composition, _composition_tables),
}


def every_table(record: Record) -> Files:
    """Every study's table files from the record: path and content."""
    files: Files = {}
    for study in STUDIES:
        files |= STEPS[study.name].tables(record)
    return files


def write_tables(record: Record, repo: Path | None = None) -> list[Path]:
    """Write every table; with ``repo`` (the record is its results/), the docs' quoted blocks
    after them."""
    tables = every_table(record)
    for path, text in tables.items():
        write_text_atomic(path, text)
    return list(tables) + (sync_doc_blocks(repo) if repo is not None else [])


def stale_tables(record: Record) -> list[Path]:
    """The committed table files that differ from what the record gives."""
    return [
        p for p, text in every_table(record).items() if not p.is_file() or p.read_text() != text
    ]


def run_study(study: Study, run: StudyRun) -> None:
    """Play the study, then (for the protocol, or a study whose runs elsewhere make a record of
    their own) every table and the study's figures from the record loaded once."""
    steps = STEPS[study.name]
    started = time.perf_counter()
    steps.play(run)
    if run.protocol or study.scratch_tables:
        record = Record.load(run.root)
        for path in write_tables(record, run.repo):
            print(f"wrote {path}")
        for path in steps.figures(record, run):
            print(f"wrote {path}")
    if steps.finish is not None:
        steps.finish(run, started)
    print(f"{study.name} took {time.perf_counter() - started:.1f} s")
