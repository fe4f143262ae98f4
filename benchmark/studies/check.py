"""The CI threshold check: fresh evaluations against ``results/thresholds.toml``, and the
committed tables against the committed per-episode files."""

from __future__ import annotations

import json
import tomllib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from benchmark.core.cluster import run_on_ray
from benchmark.core.errors import BadInput
from benchmark.core.paths import split_run_name
from benchmark.core.progress import Progress
from benchmark.core.seeds import CHECK_EPISODES, eval_seeds
from benchmark.core.stats import wilson_interval
from benchmark.core.workers import fork_pool, worker_context
from benchmark.protocol.harness import Cell, evaluate, play_cell
from benchmark.protocol.provenance import (
    METADATA,
    code_changed_since,
    policy_hash_problems,
    version_differences,
)
from benchmark.protocol.record import Record
from benchmark.reports.markdown import interval_text
from benchmark.skills import SKILLS
from benchmark.skills.rollout import Worlds
from benchmark.studies.steps import stale_tables


@dataclass(frozen=True)
class Threshold:
    skill: str
    controller: str
    min_success: float
    training_seed: int | None = None  # a learned family's run: key ``<family>-seed<K>``

    @property
    def name(self) -> str:
        return Cell(self.skill, self.controller, training_seed=self.training_seed).name


def load_thresholds(path: Path) -> list[Threshold]:
    """``[skill]`` tables of ``controller = minimum success rate``; bad files raise ValueError."""
    if not path.is_file():
        raise BadInput(f"no thresholds file at {path}")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise BadInput(f"{path}: corrupt thresholds file ({err})") from None
    out = []
    for skill, cells in data.items():
        if skill not in SKILLS or not isinstance(cells, dict):
            raise BadInput(f"{path}: [{skill}] is not a skill table")
        for controller, value in cells.items():
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not 0.0 <= value <= 1.0
            ):
                raise BadInput(f"{path}: {skill}.{controller} must be a rate in [0, 1]")
            family, training_seed = split_run_name(controller)
            out.append(Threshold(skill, family, float(value), training_seed))
    if not out:
        raise BadInput(f"{path}: no thresholds listed")
    return out


def threshold_line(
    t: Threshold, episodes: int = CHECK_EPISODES, workers: int = 2, worlds: Worlds | None = None
) -> tuple[bool, str]:
    """(passed, report line) of one threshold on a fresh run of its cell (on ``worlds``, the
    environments a check's cells share, if given)."""
    records = evaluate(threshold_cell(t), episodes, workers, eval_seeds(episodes), worlds=worlds)
    return threshold_verdict(t, records)


def threshold_cell(t: Threshold) -> Cell:
    return Cell(t.skill, t.controller, training_seed=t.training_seed)


def threshold_verdict(t: Threshold, records: list[dict]) -> tuple[bool, str]:
    """(passed, report line) of one threshold on its cell's fresh records."""
    k = sum(r["success"] for r in records)
    rate = k / len(records)
    lo, hi = wilson_interval(k, len(records))
    passed = rate >= t.min_success
    verdict = "ok  " if passed else "FAIL"
    return passed, (
        f"{verdict} {t.skill}/{t.name}: success {rate:.3f} "
        f"{interval_text(None, lo, hi)} over {len(records)} episodes, "
        f"threshold {t.min_success:.3f}"
    )


def _answers(
    thresholds: list[Threshold], episodes: int, workers: int, address: str | None, root: Path
) -> Iterator[tuple[int | None, Any]]:
    """(index, verdict) of each threshold as its cell finishes, and (None, the record's
    problems): on ``workers`` forks, each playing whole cells on the ``Worlds`` it keeps while
    one of them finds the record's problems beside the cells (where the cells' own workers
    left a core idle as the parent recomputed every table); one after another in this process
    for one worker; or the cells as tasks of the Ray cluster at ``address``."""
    if address is None and workers > 1:
        tasks = [(None, _record_problems_at, (root,))]
        tasks += [(i, _threshold_in_worker, (t, episodes)) for i, t in enumerate(thresholds)]
        with fork_pool(workers, Worlds()) as pool:
            yield from pool.imap_unordered(_indexed, tasks)
        return
    if address is None:
        worlds = Worlds()  # one for every cell, as reproduce-tables plays them
        for i, t in enumerate(thresholds):
            yield i, threshold_line(t, episodes, 1, worlds)
    else:
        calls = [(threshold_cell(t), episodes, eval_seeds(episodes)) for t in thresholds]
        for i, (records, _) in run_on_ray(play_cell, calls, address):
            yield i, threshold_verdict(thresholds[i], records)
    yield None, _record_problems_at(root)


def _indexed(task: tuple) -> tuple[int | None, Any]:
    index, fn, args = task
    return index, fn(*args)


def _threshold_in_worker(t: Threshold, episodes: int) -> tuple[bool, str]:
    return threshold_line(t, episodes, 1, worker_context())


def _record_problems_at(root: Path) -> list[str]:
    return record_problems(Record.load(root))


def record_problems(record: Record) -> list[str]:
    """The FAIL lines of the record itself: per-episode files not of the protocol, shipped
    policies that changed, tables that do not match the files they are computed from."""
    lines = [
        f"FAIL {path} is not a run of the protocol ({problem}); re-run it with 500 "
        "episodes or restore it: git checkout -- results/"
        for path, problem in record.non_protocol_files()
    ]
    lines += [
        f"FAIL {problem} (a shipped policy changed since reproduce-tables)"
        for problem in policy_hash_problems(record.root)
    ]
    lines += [
        f"FAIL {path} does not match the per-episode files; run: python -m benchmark tables "
        "(after restoring any non-protocol per-episode file)"
        for path in stale_tables(record)
    ]
    return lines


def run_check(
    thresholds_path: Path,
    episodes: int = CHECK_EPISODES,
    workers: int = 2,
    *,
    root: Path,
    out: Callable[[str], None] | None = None,
    address: str | None = None,
) -> tuple[bool, list[str]]:
    """(all passed, report lines): every threshold, then the record's own problems. ``out``
    (the command's print) takes each threshold's line instead, as its cell finishes, under a
    progress bar over the cells (on stderr), so that a check shows its life as it goes; the
    lines answered are then the rest. ``address``: the cells as tasks of that Ray cluster."""
    thresholds = load_thresholds(thresholds_path)
    progress = Progress(len(thresholds), "check", "cell", piped_lines=True)
    progress.enabled &= out is not None
    progress.piped_lines &= out is not None
    results: list[tuple[bool, str]] = [(False, "")] * len(thresholds)
    problems: list[str] = []
    for i, answer in _answers(thresholds, episodes, workers, address, root):
        if i is None:
            problems = answer
            continue
        results[i] = answer
        if out is not None:
            progress.clear()
            out(answer[1])
        progress.advance(1, thresholds[i].name)
    progress.close()
    lines = ([] if out is not None else [line for _, line in results]) + problems
    differ = version_differences(recorded_versions(root))
    if differ:  # said plainly, not failed: a floor still holds or not on these versions
        lines.append("note: installed versions differ from the record's: " + "; ".join(differ))
    older = record_older_than_code(root)
    if older:  # said, not failed: most code changes leave every episode as it was
        lines.append(older)
    return all(ok for ok, _ in results) and not problems, lines


def _metadata(root: Path) -> dict:
    path = root / METADATA
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text())
    except ValueError:
        return {}
    return data if isinstance(data, dict) else {}


def recorded_versions(root: Path) -> dict[str, str | None]:
    """The package versions ``metadata.json`` says the record was made with."""
    try:
        return dict(_metadata(root).get("packages", {}))
    except (TypeError, ValueError):
        return {}


def record_older_than_code(root: Path, repo: Path | None = None) -> str | None:
    """A note when the code that plays episodes changed since the commit ``metadata.json``
    names as the record's: the record is older than the code (None: the same, or unknown)."""
    git = _metadata(root).get("git")
    commit = git.get("commit") if isinstance(git, dict) else None
    if not isinstance(commit, str):
        return None
    changed = code_changed_since(commit, repo)
    if not changed:
        return None
    shown = ", ".join(changed[:5]) + (f" and {len(changed) - 5} more" if len(changed) > 5 else "")
    return (
        f"note: the record is older than the code: it was made by {commit[:7]}, and since then "
        f"{len(changed)} file(s) of the code that plays episodes changed ({shown}); "
        "make reproduce-tables makes it anew"
    )
