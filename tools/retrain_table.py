"""The fair race's before and after (issue 51): every shipped actor-critic run retrained at
today's protocol, its rate on the default profile's 500 evaluation episodes before (the same
run's cell at an earlier commit of the record) and now, final and best, with 95 % Wilson
intervals, against the paper's DDPG on the skill. A markdown table for closing notes and
commit bodies, read from the committed per-episode files alone.

python tools/retrain_table.py --before 40c7331^
"""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
from pathlib import Path

import pandas as pd

from baselines.registry import learned_families
from benchmark.core.paper import PAPER_SKILLS, TRAINED
from benchmark.core.stats import wilson_interval
from benchmark.protocol.shipping import protocol_differences
from benchmark.reports.markdown import interval_text, md_table
from benchmark.training.snapshots import snapshot_step

REPO = Path(__file__).resolve().parents[1]


def rate(frame: pd.DataFrame | None) -> str:
    if frame is None:
        return "-"
    k, n = int(frame["success"].sum()), len(frame)
    return f"{k}/{n} = " + interval_text(k / n, *wilson_interval(k, n))


def cell(path: str, commit: str | None) -> pd.DataFrame | None:
    """A per-episode file now (``commit`` None) or at ``commit``; None where there is none."""
    if commit is None:
        full = REPO / path
        return pd.read_csv(full) if full.is_file() else None
    shown = subprocess.run(
        ["git", "-C", str(REPO), "show", f"{commit}:{path}"], capture_output=True, text=True
    )
    return pd.read_csv(io.StringIO(shown.stdout)) if shown.returncode == 0 else None


def retrained() -> list[tuple[str, str, int, dict]]:
    """(family, skill, seed, validation.json) of every shipped run at today's protocol config."""
    found = []
    for fam in learned_families():
        shipped_runs = REPO / "results" / "policies" / fam.name
        for record in sorted(shipped_runs.glob("*/seed*/shipped.json")):
            shipped = json.loads(record.read_text())
            config = shipped.get("config")
            if config is None or not shipped.get("protocol", True):
                continue
            skill, seed = shipped["skill"], shipped["training_seed"]
            if protocol_differences(fam, skill, seed, config):
                continue  # shipped at an older protocol: not retrained yet
            validation = record.parent / "validation.json"
            said = json.loads(validation.read_text()) if validation.is_file() else {}
            found.append((fam.name, skill, seed, said))
    return found


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", required=True, help="the commit whose record was before")
    args = parser.parse_args(argv)
    rows = []
    for name, skill, seed, said in retrained():
        if "successes" not in said:
            continue  # not an actor-critic run: no snapshots, no best
        base = f"results/episodes/default/{skill}"
        best = cell(f"{base}/{name}-best-seed{seed}.csv", None)
        paper_skill = PAPER_SKILLS.get(skill)  # the moving goalie is ours: no paper figure
        paper = paper_skill.rows[0].success.get(TRAINED, "-") if paper_skill else "-"
        rows.append(
            [
                name,
                skill,
                seed,
                rate(cell(f"{base}/{name}-seed{seed}.csv", args.before)),
                rate(cell(f"{base}/{name}-seed{seed}.csv", None)),
                f"{rate(best)} at {snapshot_step(said['chosen'])}"
                if best is not None
                else "the final",
                paper,
            ]
        )
    columns = ["family", "skill", "seed", "before", "final", "best", "paper's DDPG"]
    print("\n".join(md_table(columns, rows)))


if __name__ == "__main__":
    main(sys.argv[1:])
