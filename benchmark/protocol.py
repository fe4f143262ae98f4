"""The training protocol of a learned family: every registered skill it has x training seeds
1-3, each run trained (or resumed) into ``runs/`` and shipped into ``results/policies/`` as its
own step. ``make train-<family>`` and ``make ship-<family>`` call these for any registered
family.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from baselines.registry import family
from benchmark.paths import policy_dir, run_dir
from benchmark.runs import CHECKPOINT
from benchmark.skills import SKILLS

PROTOCOL_SEEDS = (1, 2, 3)


def protocol_runs(name: str) -> list[tuple[str, int]]:
    """(skill, training seed) of every run of the family's protocol."""
    fam = family(name)
    return [(skill, seed) for seed in PROTOCOL_SEEDS for skill in SKILLS if fam.has_skill(skill)]


def _finished(name: str, run: Path) -> bool:
    fam = family(name)
    return all((run / f).is_file() for f in fam.shipped_files)


def train_protocol(name: str, ship: bool = False) -> int:
    """Train every run neither shipped nor finished, as many side by side as the cores allow
    (each run its own process); then, if asked, ship the finished ones. The exit status."""
    fam = family(name)
    pending = []
    for skill, seed in protocol_runs(name):
        run = run_dir(name, skill, seed)
        if policy_dir(name, skill, seed).is_dir():
            print(f"{name} {skill} seed {seed}: shipped")
        elif _finished(name, run):
            print(f"{run}: finished")
        else:
            pending.append((skill, seed, (run / CHECKPOINT).is_file()))
    parallel = max(1, (os.cpu_count() or 1) // fam.cores_per_run)

    def train_one(item: tuple[str, int, bool]) -> int:
        skill, seed, resume = item
        cmd = [sys.executable, "-m", "benchmark", "train", name, "--skill", skill]
        cmd += ["--seed", str(seed), *(["--resume"] if resume else [])]
        return subprocess.run(cmd, check=False).returncode

    with ThreadPoolExecutor(parallel) as pool:
        codes = list(pool.map(train_one, pending))
    failed = [item for item, rc in zip(pending, codes, strict=True) if rc != 0]
    for skill, seed, _ in failed:
        print(f"error: {name} {skill} seed {seed} failed", file=sys.stderr)
    if ship and not failed:
        return ship_protocol(name)
    return 1 if failed else 0


def ship_protocol(name: str) -> int:
    """Ship every finished protocol run not yet shipped (a shipped run is left as it is)."""
    status = 0
    for skill, seed in protocol_runs(name):
        if policy_dir(name, skill, seed).is_dir():
            print(f"{name} {skill} seed {seed}: shipped")
            continue
        cmd = [sys.executable, "-m", "benchmark", "ship", name, "--skill", skill]
        status |= subprocess.run([*cmd, "--seed", str(seed)], check=False).returncode
    return status
