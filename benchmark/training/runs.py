"""Training-run plumbing shared by the learned families: checkpoints, logs, shipping.

A run lives in a folder of its own (by default ``runs/<family>/<skill>/seed<K>/``, git-ignored):
``checkpoint.pkl`` (everything needed to resume exactly), ``log.csv`` (one row per generation
or episode) and the family's policy files. Shipping a finished run into
``results/policies/<family>/<skill>/seed<K>/`` is an explicit command that never replaces a
shipped run unless told to.

Checkpoints are pickles: they hold the optimiser's full state (for CMA-ES the strategy object
with its random generator), which no simpler format keeps exactly. Load only your own runs.
"""

from __future__ import annotations

import lzma
import pickle
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from benchmark.core.atomic import csv_text, write_atomic, write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.progress import Progress

CHECKPOINT = "checkpoint.pkl"
LOG = "log.csv"
SHIPPED_LOG = "log.csv.xz"  # a log as shipped: xz holds no name or time, so bytes depend on it only
POLICY = "policy.json"  # the policy a CMA-ES run ships
ACTOR = "actor.npz"  # the actor a DDPG run ships: its final snapshot (older runs: its best)
BEST = "best.npz"  # the best-validation snapshot, beside actor.npz when it is another one
CONFIG = "config.json"  # a DDPG run's config, shipped beside its actor
VALIDATION = "validation.json"  # how a DDPG run chose its actor among its snapshots
DIAGNOSTICS = "diagnostics.csv"  # a DDPG or TD3 run's critic diagnostics
CURVE = "curve.csv"  # a DDPG or TD3 run's Fig. 4 curve: each snapshot on 100 evaluation episodes
SHIPPED = "shipped.json"  # what ship verified and recorded of a shipped run
CHECKPOINT_FORMAT = 1


class RunError(BadInput):
    """A run folder or checkpoint that cannot be used as asked (reported in one line)."""


def save_checkpoint(run: Path, family: str, config: dict[str, Any], state: dict[str, Any]) -> None:
    """Write the run's checkpoint atomically: a kill leaves the previous one intact."""
    payload = {"format": CHECKPOINT_FORMAT, "family": family, "config": config, "state": state}
    write_atomic(run / CHECKPOINT, lambda p: Path(p).write_bytes(pickle.dumps(payload, protocol=5)))


def load_checkpoint(run: Path, family: str, config: dict[str, Any]) -> dict[str, Any]:
    """The saved state of a run with exactly this family and config; RunError otherwise."""
    path = run / CHECKPOINT
    if not path.is_file():
        raise RunError(f"no checkpoint to resume at {path}")
    try:
        payload = pickle.loads(path.read_bytes())
    except Exception as err:  # a truncated or foreign file fails in many ways
        raise RunError(f"{path}: corrupt or truncated checkpoint ({type(err).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise RunError(f"{path}: not a checkpoint of this benchmark")
    if payload.get("family") != family:
        raise RunError(f"{path}: a {payload.get('family')} checkpoint, not {family}")
    saved = payload.get("config", {})
    diff = sorted(k for k in set(saved) | set(config) if saved.get(k) != config.get(k))
    if diff:
        shown = ", ".join(f"{k}={saved.get(k)!r} (asked {config.get(k)!r})" for k in diff)
        raise RunError(f"{path}: checkpoint of another config: {shown}")
    return payload["state"]


def write_log(run: Path, header: Sequence[str], rows: Sequence[dict[str, Any]]) -> Path:
    """Rewrite the run's log atomically; it always matches the last checkpoint."""
    path = run / LOG
    write_text_atomic(path, csv_text(list(header), ([r[h] for h in header] for r in rows)))
    return path


def log_path(folder: Path) -> Path:
    """A run's log: ``log.csv`` in a run folder, ``log.csv.xz`` where it was shipped."""
    shipped = folder / SHIPPED_LOG
    return shipped if shipped.is_file() else folder / LOG


def read_log_text(folder: Path) -> str:
    path = log_path(folder)
    data = path.read_bytes()
    return (lzma.decompress(data) if path.name == SHIPPED_LOG else data).decode()


def compress_log(source: Path, dest: Path) -> Path:
    """``source`` (a log.csv) xz-compressed to ``dest`` (the strongest preset: a shipped log
    is written once and read by the reports; 43 % smaller than gzip -9 on the shipped logs)."""
    data = lzma.compress(source.read_bytes(), preset=9 | lzma.PRESET_EXTREME)
    write_atomic(dest, lambda p: Path(p).write_bytes(data))
    return dest


def has_checkpoint(run: Path, resume: bool) -> bool:
    """Whether ``--resume`` resumes: a run killed before its first checkpoint has nothing to
    resume from, so it starts over (and says so) instead of being refused; a folder holding a
    policy but no checkpoint is not such a run, and stays refused."""
    finished = any((run / name).exists() for name in (POLICY, ACTOR))
    if resume and not (run / CHECKPOINT).is_file() and not finished:
        print(f"{run}: no checkpoint yet (stopped before its first): starting it over", flush=True)
        return False
    return resume


def prepare_new_run(run: Path) -> None:
    """Refuse to start over a run folder that already holds a checkpoint or a policy."""
    if run.exists() and not run.is_dir():
        raise RunError(f"{run} exists and is not a folder")
    for name in (CHECKPOINT, POLICY, ACTOR):
        if (run / name).exists():
            raise RunError(f"{run} already holds a run ({name}); pass --resume or another --out")
    run.mkdir(parents=True, exist_ok=True)


def open_run(run: Path, family: str, config: dict[str, Any], resume: bool) -> dict | None:
    """Every trainer's start: the checkpoint's state of a run that resumes (``has_checkpoint``),
    or None once the folder is ready for a new one (``prepare_new_run``)."""
    if has_checkpoint(run, resume):
        return load_checkpoint(run, family, config)
    prepare_new_run(run)
    return None


def run_progress(family: str, skill: str, seed: int, total: int, unit: str, done: int, show: bool):
    """Every trainer's progress bar, ``FAMILY SKILL seed K``, ``done`` of ``total`` ``unit``s
    (a resumed run starts where its checkpoint was); silent unless ``show``."""
    progress = Progress(total, f"{family} {skill} seed {seed}", unit, done=done, piped_lines=show)
    progress.enabled &= show
    return progress


def tree_bytes(folder: Path) -> int:
    """The size of every file under ``folder`` (0 for a folder that is not there)."""
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) if folder.is_dir() else 0


def copy_run(
    run: Path,
    dest: Path,
    files: Sequence[str],
    folders: Sequence[str] = (),
    force: bool = False,
    budget: tuple[Path, int] | None = None,
) -> list[Path]:
    """Copy a finished run's small artefacts into ``results/``; never checkpoints. Its log
    ships xz-compressed (``log.csv.xz``: a DDPG shoot-goalie log is 1.5 MB of text, 0.1 MB so).
    ``budget`` (a folder holding ``dest``, and its bytes): a copy that would take the folder
    past it is refused whole, before ``dest`` changes."""
    missing = [name for name in files if not (run / name).is_file()]
    missing += [name for name in folders if not (run / name).is_dir()]
    if missing:
        raise RunError(f"{run} is not a finished run (missing {', '.join(missing)})")
    if dest.exists() and not force:
        raise RunError(f"{dest} already holds a shipped run; pass --force to replace it")
    staging = dest.with_name(f".{dest.name}.shipping")
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    for name in files:
        if name == LOG:
            compress_log(run / name, staging / SHIPPED_LOG)
        else:
            shutil.copy2(run / name, staging / name)
    for name in folders:
        shutil.copytree(run / name, staging / name)
    if budget is not None:
        tree, limit = budget
        total = tree_bytes(tree) - tree_bytes(dest)  # the staged copy is already inside it
        if total > limit:
            shutil.rmtree(staging)
            raise RunError(
                f"shipping {run} would put {tree} at {total / 1e6:.2f} MB, over its budget of "
                f"{limit / 1e6:.2f} MB (POLICIES_BUDGET_BYTES): nothing shipped"
            )
    if dest.exists():
        shutil.rmtree(dest)
    staging.rename(dest)
    shipped = [SHIPPED_LOG if name == LOG else name for name in files]
    return [dest / name for name in (*shipped, *folders)]
