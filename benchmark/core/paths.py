"""Every path into ``results/`` (the shipped record), ``runs/`` (training, git-ignored) and
``scratch/`` (short or non-protocol runs), all under one root.

The root is ``$SSL_BENCH_ROOT`` if set, else the repository this package was installed from
(an editable install, ``pip install -e .``), else the current folder (a non-editable install
has no repository): so ``ssl-bench evaluate`` run from any folder reads the shipped policies
and writes where docs/cli.md says.
"""

from __future__ import annotations

import os
from pathlib import Path

from benchmark.core.errors import BadInput


def repository_root() -> Path:
    """The folder ``results/``, ``runs/`` and ``scratch/`` live in."""
    if os.environ.get("SSL_BENCH_ROOT"):
        return Path(os.environ["SSL_BENCH_ROOT"]).resolve()
    here = Path(__file__).resolve().parents[2]
    if (here / "pyproject.toml").is_file() and (here / "benchmark").is_dir():
        return here
    return Path.cwd()


def results_dir() -> Path:
    """The shipped record: ``results/`` under the root, resolved when asked."""
    return repository_root() / "results"


def scratch_dir() -> Path:
    """Short or non-protocol runs; never read by the tables."""
    return repository_root() / "scratch"


def runs_dir() -> Path:
    """Training runs; shipping one into results/ is an explicit step."""
    return repository_root() / "runs"


# Files of a results root, relative to it
TUNED_PARAMS = Path("policies/handcoded-tuned/turn-and-shoot.json")
TUNING_SWEEP = Path("tuning/turn-and-shoot_sweep.csv")
ROBUST_PARAMS = Path("policies/handcoded-robust/turn-and-shoot.json")
ROBUST_SWEEP = Path("tuning/turn-and-shoot_robust_sweep.csv")
THRESHOLDS = Path("thresholds.toml")
# play-best's primitives, chosen on validation seeds (python -m benchmark composition --choose)
PLAY_BEST_CHOICE = Path("composition/play_best.csv")
# play-best-on-play's, chosen on the play's own validation episodes (composition --choose)
PLAY_BEST_ON_PLAY_CHOICE = Path("composition/play_best_on_play.csv")


def policy_dir(family: str, skill: str, training_seed: int, root: Path) -> Path:
    """Where a learned family's shipped run of one skill and training seed lives."""
    return root / "policies" / family / skill / f"seed{training_seed}"


def learned_render(family: str, skill: str) -> str:
    """The GIF of a trained family's training seed 1 run on a skill, relative to a results
    root (``figures`` draws it, the run's card shows it)."""
    return f"renders/{skill}_{family}-seed1.gif"


def shipped_seeds(family: str, skill: str, root: Path) -> list[int]:
    """The training seeds of a family's shipped runs of a skill, ascending."""
    folder = root / "policies" / family / skill
    seeds = []
    for p in folder.glob("seed*"):
        suffix = p.name.removeprefix("seed")
        if p.is_dir() and suffix.isdigit():
            seeds.append(int(suffix))
    return sorted(seeds)


def run_dir(family: str, skill: str, training_seed: int, root: Path) -> Path:
    """The default folder of a training run."""
    return root / family / skill / f"seed{training_seed}"


def file_name(controller: str) -> str:
    """A controller's name as a file name: ``mypkg.ctl:make`` is ``mypkg.ctl+make`` (a colon
    is not allowed in Windows file names; a plus sign is in no module path or identifier)."""
    return controller.replace(":", "+")


def controller_name(file_stem: str) -> str:
    """The controller a per-episode file's name stands for (``file_name`` undone)."""
    return file_stem.replace("+", ":")


def split_run_name(name: str) -> tuple[str, int | None]:
    """``cmaes-seed2`` -> (``cmaes``, 2); ``handcoded`` -> (``handcoded``, None)."""
    family, sep, seed = name.rpartition("-seed")
    if sep and family and seed.isdigit():
        return family, int(seed)
    return name, None


def learned_policy_file(
    family: str,
    skill: str,
    filename: str,
    policy: str | None,
    training_seed: int | None,
    results: Path,
) -> Path:
    """A learned family's policy: the given file, or the shipped run of a training seed under
    the record ``results``."""
    if policy is not None:
        return Path(policy)
    seeds = ", ".join(map(str, shipped_seeds(family, skill, results))) or "none yet"
    if training_seed is None:
        raise BadInput(
            f"{family} {skill} needs a training seed (--training-seed K, or training_seed=K "
            f"in the API; shipped: {seeds}) or a policy file"
        )
    path = policy_dir(family, skill, training_seed, results) / filename
    if not path.is_file():
        raise BadInput(
            f"{family} has no shipped {skill} run of seed {training_seed} (shipped: {seeds})"
        )
    return path
