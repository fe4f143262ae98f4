"""``results/metadata.json``: what produced the numbers in ``results/``. Written by
``reproduce-tables``: the git commit (and whether the tree had uncommitted changes), Python and
the packages that shape the numbers, the machine, the date, each command's wall time, the seed
ranges and episode counts, and for every shipped policy its path, sha256 and how it was
trained. The check fails when a shipped policy no longer matches its recorded hash."""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys
from datetime import UTC, datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from baselines.registry import learned_families
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import (
    ROBUST_PARAMS,
    TUNED_PARAMS,
    policy_dir,
    repository_root,
    shipped_seeds,
)
from benchmark.core.seeds import (
    DEMO_SEED_BASE,
    EVAL_SEED_BASE,
    PROTOCOL_EPISODES,
    TRAIN_VALIDATION_BASE,
    TUNE_SEED_BASE,
)
from benchmark.skills import SKILLS
from benchmark.training.runs import log_path

METADATA = "metadata.json"
PACKAGES = ("numpy", "pymunk", "gymnasium", "torch", "cma", "pandas", "matplotlib")


# The code an evaluation runs (the reports only read what it wrote): a change here since the
# record's commit may change what a cell would play.
EVALUATION_CODE = (
    "benchmark/core",
    "benchmark/sim",
    "benchmark/skills",
    "benchmark/protocol",
    "baselines",
)


def _git(repo: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True)
    except OSError:
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def code_changed_since(commit: str, repo: Path | None = None) -> list[str] | None:
    """The files of ``EVALUATION_CODE`` that differ between ``commit`` and the checkout
    (committed since or not); None where git cannot say (no git, an unknown commit)."""
    repo = repository_root() if repo is None else repo
    out = _git(repo, "diff", "--name-only", commit, "--", *EVALUATION_CODE)
    return None if out is None else sorted(out.splitlines())


def git_state(repo: Path | None = None) -> dict[str, Any]:
    """The commit checked out, whether the tracked tree differs from it, and which files do
    (None outside git): a record made from uncommitted code says what was uncommitted.
    ``repo``: the repository (default: the root, ``paths.repository_root``)."""
    repo = repository_root() if repo is None else repo
    commit = _git(repo, "rev-parse", "HEAD")
    status = _git(repo, "status", "--porcelain", "--untracked-files=no") if commit else None
    if status is None:
        return {"commit": commit, "dirty": None}
    # what differed from the commit: the code that made the record, if it was not committed
    changed = sorted(line.split(maxsplit=1)[1] for line in status.splitlines() if line.strip())
    return {"commit": commit, "dirty": bool(changed), "uncommitted": changed}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _simd() -> dict[str, str | None]:
    """The CPU's SIMD level as the numerical libraries see it: the highest of NumPy's dispatch
    targets the CPU has (``X86_V3`` is AVX2 and FMA, ``X86_V4`` AVX-512) and the BLAS kernel
    OpenBLAS chose. They pick the summation orders and last bits that docs/protocol.md's
    "Same numbers on every CPU" is about."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # a NumPy without the table: say nothing rather than guess
        numpy_level = None
    else:
        present = [t for t in __cpu_dispatch__ if __cpu_features__.get(t)]
        numpy_level = present[-1] if present else "baseline"
    from threadpoolctl import threadpool_info

    kernels = [i.get("architecture") for i in threadpool_info() if i.get("user_api") == "blas"]
    return {"numpy": numpy_level, "blas": kernels[0] if kernels else None}


def _version(name: str) -> str | None:
    try:
        return version(name)
    except PackageNotFoundError:
        return None


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def training_compute(folder: Path) -> dict[str, float | None]:
    """What a run's processes spent training, from its log: ``training_wall_s`` (the sum of
    its processes' segments) and ``training_cpu_s`` (None where the log did not keep it: an
    unknown, never a guess). CMA-ES logs each generation's own time (and, from issue 51 on,
    the run's CPU seconds so far); an actor-critic log its run's elapsed time, which before
    ``cpu_s`` was logged restarted with every resumed process (so each segment's last value
    counts once, instead of every row's)."""
    log = log_path(folder)
    unknown: dict[str, float | None] = {"training_wall_s": None, "training_cpu_s": None}
    if not log.is_file():
        return unknown
    df = pd.read_csv(log)
    if "wall_s" not in df or not len(df):
        return unknown
    wall = df["wall_s"].to_numpy(dtype=float)
    cpu_s = float(df["cpu_s"].iloc[-1]) if "cpu_s" in df and df["cpu_s"].notna().all() else None
    if "generation" in df:
        return {"training_wall_s": round(float(wall.sum()), 1), "training_cpu_s": cpu_s}
    if cpu_s is not None:
        return {"training_wall_s": round(float(wall[-1]), 1), "training_cpu_s": cpu_s}
    restarts = np.flatnonzero(wall[1:] < wall[:-1])
    return {
        "training_wall_s": round(float(wall[restarts].sum() + wall[-1]), 1),
        "training_cpu_s": None,
    }


def shipped_policies(results: Path) -> list[dict[str, Any]]:
    """Every shipped policy file: its path under the results root, sha256 and training record."""
    out = []
    for fam in learned_families():
        for skill in SKILLS:
            for seed in shipped_seeds(fam.name, skill, results):
                folder = policy_dir(fam.name, skill, seed, results)
                entry: dict[str, Any] = {
                    "family": fam.name,
                    "skill": skill,
                    "training_seed": seed,
                    "path": str((folder / fam.policy_file).relative_to(results)),
                    "sha256": sha256(folder / fam.policy_file),
                    **training_compute(folder),
                }
                if fam.describe_run is not None:
                    said = fam.describe_run(folder)
                    text = json.dumps(said.config, sort_keys=True).encode()
                    entry["config_sha256"] = hashlib.sha256(text).hexdigest()[:12]
                    entry[said.unit] = said.done
                out.append(entry)
                out += [  # the best-validation actor beside a final one, hashed as it
                    {**{k: entry[k] for k in ("family", "skill", "training_seed")},
                     "path": str((folder / name).relative_to(results)),
                     "sha256": sha256(folder / name)}
                    for name in fam.optional_files
                    if (folder / name).is_file()
                ]  # fmt: skip
    for family, path in (
        ("handcoded-tuned", TUNED_PARAMS),
        ("handcoded-robust", ROBUST_PARAMS),
    ):
        tuned = results / path
        if tuned.is_file():
            out.append(
                {
                    "family": family,
                    "skill": "turn-and-shoot",
                    "path": str(tuned.relative_to(results)),
                    "sha256": sha256(tuned),
                }
            )
    return out


def version_differences(recorded: dict[str, str | None]) -> list[str]:
    """The packages that shape the numbers whose installed version is not the one a record
    was made with ("numpy 2.4.6, the record's 2.3.0"); none when they all agree."""
    return [
        f"{name} {_version(name)}, the record's {want}"
        for name, want in recorded.items()
        if want is not None and _version(name) != want
    ]


def machine() -> dict[str, Any]:
    """The machine the numbers were made on: CPU, SIMD level, cores, platform."""
    return {
        "cpu": _cpu_model(),
        "simd": _simd(),
        "cores": os.cpu_count(),
        "platform": platform.platform(),
    }


def metadata(results: Path, commands: dict[str, float], git: dict[str, Any]) -> dict[str, Any]:
    return {
        "git": git,
        "python": sys.version.split()[0],
        "packages": {name: _version(name) for name in PACKAGES},
        "machine": machine(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "commands_wall_s": {name: round(s, 1) for name, s in commands.items()},
        "protocol": {
            "episodes_per_cell": PROTOCOL_EPISODES,
            "evaluation_seeds": f"{EVAL_SEED_BASE}+i, i < {PROTOCOL_EPISODES}",
            "training_validation_seeds_from": TRAIN_VALIDATION_BASE,
            "tuning_seeds_from": TUNE_SEED_BASE,
            "demonstration_seeds_from": DEMO_SEED_BASE,
        },
        "policies": shipped_policies(results),
    }


def write_metadata(results: Path, commands: dict[str, float], git: dict[str, Any]) -> Path:
    path = results / METADATA
    text = json.dumps(metadata(results, commands, git), indent=1) + "\n"
    write_text_atomic(path, text)
    return path


def policy_hash_problems(results: Path) -> list[str]:
    """Each shipped policy that does not match ``metadata.json`` (or the file's absence)."""
    path = results / METADATA
    shipped = shipped_policies(results)
    if not path.is_file():
        return [f"no {path}; run: make reproduce-tables"] if shipped else []
    try:
        recorded = {p["path"]: p["sha256"] for p in json.loads(path.read_text())["policies"]}
    except (ValueError, KeyError, TypeError) as err:
        raise BadInput(f"{path}: corrupt metadata ({err})") from None
    problems = []
    for p in shipped:
        if p["path"] not in recorded:
            problems.append(f"{p['path']} is shipped but not recorded in {path.name}")
        elif recorded[p["path"]] != p["sha256"]:
            problems.append(f"{p['path']} does not match its sha256 in {path.name}")
    return problems
