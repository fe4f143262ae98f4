"""Does a run's policy hold better as the average of its last snapshots' weights than as its
final snapshot? For each snapshot from the ``window``-th on, the weights of the ``window``
snapshots ending there are averaged (``average_weights``: stochastic weight averaging along
one run's path, from the snapshots it already saved) and the average plays the run's 200
validation episodes (seeds from 900,000 on, never evaluation seeds), beside the endpoint's own
count from ``validation.json``. A study on a local run under ``runs/`` (its snapshots are not
shipped); it writes nothing to the record and changes no shipped family.

python tools/average_snapshots.py runs/td3/turn-and-shoot/seed3 --window 5
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from baselines.actor_critic.actor_file import average_weights, read_actor_file, write_actor_file
from baselines.registry import family
from benchmark.core.paths import repository_root
from benchmark.skills.rollout import Worlds
from benchmark.training.runs import VALIDATION
from benchmark.training.snapshots import snapshot_files, snapshot_step, snapshot_successes


def study(run: Path, window: int) -> list[tuple[int, int, int, float]]:
    """(endpoint step, the average's successes, the endpoint's, the window's mean count) for
    every endpoint with ``window`` snapshots up to it."""
    config = json.loads((run / "config.json").read_text())
    validation = json.loads((run / VALIDATION).read_text())
    counts, episodes = validation["successes"], validation["episodes"]
    skill, profile = config["skill"], config["profile"]
    fam = family(config["family"])  # its controller for an actor file, as the harness loads it
    results = repository_root() / "results"
    snapshots = snapshot_files(run)
    weights = [read_actor_file(p) for p in snapshots]  # each read once, averaged in many windows
    worlds = Worlds()  # every average plays the environments its snapshots were validated on
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        averaged = Path(tmp) / "averaged.npz"
        for end in range(window - 1, len(snapshots)):
            span = snapshots[end - window + 1 : end + 1]
            write_actor_file(averaged, average_weights(weights[end - window + 1 : end + 1]))
            wins = snapshot_successes(
                averaged,
                skill,
                profile,
                lambda p: fam.make(skill, policy=str(p), root=results),
                episodes,
                worlds,
            )
            own = counts[span[-1].name]
            rows.append(
                (
                    snapshot_step(span[-1].name),
                    wins,
                    own,
                    float(np.mean([counts[p.name] for p in span])),
                )
            )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run folders with snapshots/")
    parser.add_argument("--window", type=int, default=5, help="snapshots averaged (default 5)")
    args = parser.parse_args()
    if args.window < 1:
        print("error: --window must be at least 1", file=sys.stderr)
        return 2
    for run in args.runs:
        if not snapshot_files(run) or not (run / VALIDATION).is_file():
            print(f"error: {run} has no snapshots or no {VALIDATION}", file=sys.stderr)
            return 2
    print("| run | step | averaged | own | window's mean |")
    print("|---|---|---|---|---|")
    for run in args.runs:
        rows = study(run, args.window)
        for step, wins, own, mean in rows:
            print(f"| {run} | {step:,} | {wins} | {own} | {mean:.1f} |")
        a = np.array([r[1:] for r in rows], float)
        better = int((a[:, 0] > a[:, 1]).sum())
        print(
            f"| {run} | mean | {a[:, 0].mean():.1f} | {a[:, 1].mean():.1f} | {a[:, 2].mean():.1f} |"
            f" (averaged above own at {better} of {len(rows)} endpoints)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
