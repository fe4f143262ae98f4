"""What the shipped runs cost to train (``results/compute.{csv,md}``, and docs/protocol.md's
copy of it): per family and skill, the runs, and per run the episodes, environment steps,
compute time and CPU seconds, each read from the runs' shipped logs
(``provenance.training_compute``). CMA-ES counts episodes (64,000 a run); its log keeps no
steps and no CPU time. A figure a log does not hold is "unknown", never a guess."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from baselines.registry import family, learned_families
from benchmark.core.atomic import csv_text
from benchmark.core.paths import policy_dir, shipped_seeds
from benchmark.protocol.provenance import training_compute
from benchmark.protocol.record import Record
from benchmark.protocol.tuning import budget_unit
from benchmark.reports.markdown import md_header
from benchmark.reports.tuning import FINISHED
from benchmark.skills import SKILLS
from benchmark.training.runs import log_path

MD_COLUMNS = [
    "family",
    "skill",
    "runs",
    "episodes per run",
    "env steps per run",
    "compute per run (s)",
    "CPU per run (s)",
    "steps/s",
    "steps/CPU-s",
]
HEADER = [
    "family",
    "skill",
    "runs",
    "episodes_per_run",
    "env_steps_per_run",
    "wall_s_per_run",
    "cpu_s_per_run",
    "steps_per_s",
    "steps_per_cpu_s",
    "runs_with_cpu_s",
]


def run_compute(folder: Path) -> dict[str, float | None]:
    """One shipped run: its episodes, steps (None for CMA-ES), wall and CPU seconds."""
    if not log_path(folder).is_file():
        return {"episodes": None, "steps": None, **training_compute(folder)}
    df = pd.read_csv(log_path(folder))
    if "generation" in df:
        episodes, steps = float(df["evaluations"].iloc[-1]), None
    else:  # a row per episode; a family whose log keeps no steps (a plug-in's) has none
        episodes = float(len(df))
        steps = float(df["step"].iloc[-1]) if "step" in df and len(df) else None
    return {"episodes": episodes, "steps": steps, **training_compute(folder)}


def _mean(values: list[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return float(np.mean(known)) if known and len(known) == len(values) else None


def compute_rows(record: Record) -> list[dict]:
    rows = []
    for fam in learned_families():
        for skill in SKILLS:
            runs = [run_compute(policy_dir(fam.name, skill, k, record.root)) for k in
                    shipped_seeds(fam.name, skill, record.root)]  # fmt: skip
            if not runs:
                continue
            steps = _mean([r["steps"] for r in runs])
            wall = _mean([r["training_wall_s"] for r in runs])
            with_cpu = [r["training_cpu_s"] for r in runs if r["training_cpu_s"] is not None]
            per_cpu = [r["steps"] / r["training_cpu_s"] for r in runs
                       if r["steps"] is not None and r["training_cpu_s"]]  # fmt: skip
            rows.append(
                {
                    "family": fam.name,
                    "skill": skill,
                    "runs": len(runs),
                    "episodes_per_run": _mean([r["episodes"] for r in runs]),
                    "env_steps_per_run": steps,
                    "wall_s_per_run": wall,
                    # the mean over the runs whose logs kept it
                    "cpu_s_per_run": float(np.mean(with_cpu)) if with_cpu else None,
                    "steps_per_s": steps / wall if steps is not None and wall else None,
                    # each run's env steps per CPU second, over the runs that logged CPU time
                    "steps_per_cpu_s": float(np.mean(per_cpu)) if per_cpu else None,
                    "runs_with_cpu_s": len(with_cpu),
                }
            )
    return rows


def _shown(value: float | None, digits: int = 0) -> str:
    return "unknown" if value is None else f"{value:,.{digits}f}"


def compute_tables(record: Record) -> tuple[str, str]:
    rows = compute_rows(record)
    csv = csv_text(HEADER, ([_csv(r[h]) for h in HEADER] for r in rows))
    md = [
        "# What the shipped runs cost to train",
        "",
        "Per run, the mean over a cell's shipped runs, from their logs: compute is the time "
        "the run's processes spent training, summed over a resumed run's processes (validation "
        "and the curve not counted); CPU seconds only where the log kept them (runs trained "
        "from issue 38 on), their mean over those runs, and steps/CPU-s each such run's env "
        "steps per CPU second, averaged. CMA-ES counts episodes; its log keeps no steps.",
        "",
        *md_header(MD_COLUMNS),
    ]
    for r in rows:
        cpu = _shown(r["cpu_s_per_run"])
        if r["runs_with_cpu_s"] and r["runs_with_cpu_s"] < r["runs"]:
            cpu += f" ({r['runs_with_cpu_s']} of {r['runs']})"
        md.append(
            f"| {r['family']} | {r['skill']} | {r['runs']} | {_shown(r['episodes_per_run'])} | "
            f"{_shown(r['env_steps_per_run'])} | {_shown(r['wall_s_per_run'])} | {cpu} | "
            f"{_shown(r['steps_per_s'], 1)} | {_shown(r['steps_per_cpu_s'], 1)} |"
        )
    return csv, "\n".join([*md, "", *tuning_effort(record.root)]) + "\n"


def tuning_effort(results: Path) -> list[str]:
    """The tuning's effort per (family, skill), from each committed study's record
    (``results/tuning/<family>/<skill>.csv``): its trials, the steps a trial may train, the
    steps its trials did train (to where each ended or was pruned) and their CPU seconds."""
    lines = ["## What the tuning cost", ""]
    found = sorted(p for p in (results / "tuning").glob("*/*.csv"))
    if not found:
        return [*lines, "No family's tuning is committed yet (`python -m benchmark tune`)."]
    lines += md_header(["family", "skill", "trials (pruned)", "steps a trial", "steps trained",
                        "CPU s"])  # fmt: skip
    for path in found:
        df = pd.read_csv(path)
        pruned = int((df["state"] == "pruned").sum())
        finished = int(df["state"].isin(FINISHED).sum())
        killed = int((df["state"] == "fail").sum())
        shown_killed = f"; {killed} killed, tried again" if killed else ""
        trained = int(df["last_step"].fillna(0).sum())
        unit = budget_unit(family(path.parent.name))
        shown = "" if unit == "steps" else f" {unit}"  # the columns count steps unless said
        lines.append(
            f"| {path.parent.name} | {path.stem} | {finished} ({pruned}{shown_killed}) | "
            f"{int(df['steps'].max()):,}{shown} | {trained:,}{shown} | {_cpu_cell(df['cpu_s'])} |"
        )
    return lines


def _cpu_cell(cpu_s: pd.Series) -> str:
    """A study's CPU seconds; "unknown" for the trials whose logs kept none."""
    if cpu_s.notna().all():
        return f"{cpu_s.sum():,.0f}"
    known = int(cpu_s.notna().sum())
    return "unknown" if not known else f"{cpu_s.sum():,.0f} ({known} of {len(cpu_s)} trials)"


def _csv(value) -> str:
    if value is None:
        return ""
    return f"{value:.1f}" if isinstance(value, float) else str(value)
