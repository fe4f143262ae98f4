"""The results store: where each cell's per-episode file lives under a results root, reading
and validating those files, and which controllers have files.

Cells are named ``<controller>`` or, for a learned family's run, ``<family>-seed<K>``; a file
is ``<root>/episodes/<profile>/<skill>/<cell>.csv``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from baselines.registry import families
from benchmark.core.errors import BadInput
from benchmark.core.paths import controller_name, file_name, policy_dir, split_run_name
from benchmark.core.seeds import PROTOCOL_EPISODES, eval_seeds
from benchmark.training.runs import SHIPPED

# the column naming the outside controller (``module:factory``) behind a declared row name
# (``baselines.registry.declared_name``): how ``reproduce-tables`` finds it again
REFERENCE_COLUMN = "controller"


def read_episodes(path: Path) -> pd.DataFrame:
    """A per-episode file; BadInput if it lacks the columns the tables read."""
    df = pd.read_csv(path)
    missing = {"success", "time_s"} - set(df.columns)
    if missing:
        raise BadInput(f"{path}: not a per-episode file (missing {', '.join(sorted(missing))})")
    df["success"] = df["success"].astype(str).str.lower().map({"true": True, "false": False})
    if df["success"].isna().any():
        raise BadInput(f"{path}: success must be True or False")
    return df


def cell_files(
    root: Path, skill: str, controller: str, profile: str = "default"
) -> list[tuple[int | None, Path]]:
    """(training seed or None, file) of a controller's per-episode records, seeds ascending."""
    folder = root / "episodes" / profile / skill
    stem = file_name(controller)
    plain = folder / f"{stem}.csv"
    if plain.is_file():
        return [(None, plain)]
    seeded = []
    for p in folder.glob(f"{stem}-seed*.csv"):
        suffix = p.stem[len(stem) + len("-seed") :]
        if suffix.isdigit():
            seeded.append((int(suffix), p))
    return sorted(seeded)


def declared_reference(path: Path) -> str | None:
    """The outside controller a per-episode file under a declared row name records, or None."""
    with path.open() as f:
        header = f.readline().rstrip("\n").split(",")
    if REFERENCE_COLUMN not in header:
        return None
    references = set(pd.read_csv(path, usecols=[REFERENCE_COLUMN])[REFERENCE_COLUMN])
    if len(references) != 1:
        raise BadInput(
            f"{path}: its {REFERENCE_COLUMN!r} column names {len(references)} controllers"
        )
    return str(references.pop())


def protocol_cell(root: Path, skill: str, controller: str, profile: str) -> pd.DataFrame | None:
    """The one per-episode file of a non-learned controller, or None."""
    files = cell_files(root, skill, controller, profile)
    if len(files) != 1 or files[0][0] is not None:
        return None
    return read_episodes(files[0][1])


def controllers_with_files(root: Path, profile: str) -> list[str]:
    """Every controller (a learned run counts as its family) with a per-episode file, sorted."""
    files = (root / "episodes" / profile).glob("*/*.csv")
    names = {controller_name(split_run_name(p.stem)[0]) for p in files}
    return sorted(names)


def protocol_problem(df: pd.DataFrame) -> str | None:
    """Why a per-episode file is not a run of the evaluation protocol (design §6), or None."""
    if len(df) != PROTOCOL_EPISODES:
        return f"{len(df)} episodes, not the protocol's {PROTOCOL_EPISODES}"
    if "seed" not in df or df["seed"].tolist() != eval_seeds(PROTOCOL_EPISODES):
        return "not on the evaluation seeds"
    return None


def file_problem(root: Path, path: Path, df: pd.DataFrame) -> str | None:
    """Why a per-episode file under ``root`` is not the protocol's, or None: its episodes
    (``protocol_problem``) or, for a learned run, its shipped run (``shipped_problem``). What
    is not the protocol stays out of every aggregate (a family's pooled entry, its interval,
    the comparisons, claims and transfer) and is shown, marked, on its own."""
    problem = protocol_problem(df)
    if problem is None:
        family, seed = split_run_name(path.stem)
        if seed is not None:
            runs = runs_family(family)
            problem = shipped_problem(policy_dir(runs, path.parent.name, seed, root))
    return problem


def runs_family(name: str) -> str:
    """The family whose shipped runs a learned cell's controller plays (``Family.runs_of``)."""
    return next((f.runs_family for f in families() if f.name == name), name)


def shipped_problem(run: Path) -> str | None:
    """Why a shipped run (``results/policies/<family>/<skill>/seed<K>``) is not the protocol's,
    from the ``shipped.json`` ship wrote beside it, or None."""
    path = run / SHIPPED
    if not path.is_file():
        return None
    record = json.loads(path.read_text())
    if record.get("protocol", True):
        return None
    shown = ", ".join(f"{k} {v['run']}" for k, v in record.get("differs", {}).items())
    return f"its run is not the protocol's ({shown}; shipped with --allow-short)"
