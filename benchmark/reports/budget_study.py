"""The budget study (issue 51): one seed of each of ddpg, td3 and sac per primitive skill,
trained to the study's cap (``benchmark/protocol/plans/budget-study.toml``) and validated
every 10,000 steps on the 200 validation episodes, and the one budget per skill it sets.

**The rule.** A family's curve has converged at the first snapshot where its best so far is
within ``TOLERANCE`` (0.01) of its best over the whole study; a skill's budget is the largest
of its families' converged steps, so that every family has reached its plateau by then. A
curve whose converged step is the cap may still climb past it: the budget is then the cap, and
the table says which family holds it there.

``results/budget_study.csv`` is the study's record: every finished run's validation counts as
``validation.json`` measured them, one row a snapshot. ``collect`` adds the finished runs found
under runs/ (a run replaces its own earlier rows, and the rows of runs not on this machine
stay), and the Markdown table and the figure are computed from the CSV alone.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baselines.registry import family
from benchmark.core.atomic import csv_text, write_atomic, write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.protocol.plans import BUDGET_STUDY_PLAN, load_plan, plan_runs
from benchmark.protocol.sweep import finished
from benchmark.reports.plotting import subplots
from benchmark.training.runs import VALIDATION
from benchmark.training.snapshots import snapshot_step

TOLERANCE = 0.01
"""how far below its study-wide best a family's best so far may be and count as converged"""
HEADER = ["family", "skill", "training_seed", "step", "successes", "episodes", "cap_steps"]
STUDY = "budget_study"


@dataclass(frozen=True)
class Curve:
    """One run's validation curve: the rate of each snapshot, in step order."""

    family: str
    skill: str
    steps: np.ndarray
    rates: np.ndarray
    episodes: int
    cap_steps: int

    @property
    def best_so_far(self) -> np.ndarray:
        return np.maximum.accumulate(self.rates)


def converged_step(steps: Iterable[int], rates: Iterable[float], tolerance: float = TOLERANCE):
    """The first of ``steps`` at which the best so far of ``rates`` is within ``tolerance`` of
    their maximum (a pure function of the two arrays, for the tests and the table)."""
    steps, rates = np.asarray(list(steps)), np.asarray(list(rates), float)
    if len(steps) == 0 or len(steps) != len(rates):
        raise ValueError("converged_step needs one rate per step, and at least one")
    best = np.maximum.accumulate(rates)
    # inclusive, and safe from rounding: 0.91 - 0.01 is 0.9000000000000001 in floating point
    return int(steps[np.argmax(best >= rates.max() - tolerance - 1e-9)])


def skill_budget(curves: list[Curve], families: tuple[str, ...]) -> tuple[int, str] | None:
    """A skill's budget and the family that sets it, or None while a family's run is missing."""
    by_family = {c.family: c for c in curves}
    if set(families) - set(by_family):
        return None
    steps = {f: converged_step(by_family[f].steps, by_family[f].rates) for f in families}
    holder = max(families, key=lambda f: (steps[f], f))
    return steps[holder], holder


def collect(root: Path) -> list[dict[str, str]]:
    """The rows of every finished run of the study under ``root``'s runs/."""
    rows = []
    for run in plan_runs(load_plan(BUDGET_STUDY_PLAN)):
        folder = root / run.folder
        if not finished(family(run.family), folder):
            continue
        validation = json.loads((folder / VALIDATION).read_text())
        cap = json.loads((folder / "config.json").read_text())["total_steps"]
        for name, successes in sorted(validation["successes"].items()):
            rows.append(
                {
                    "family": run.family,
                    "skill": run.skill,
                    "training_seed": str(run.seed),
                    "step": str(snapshot_step(name)),
                    "successes": str(successes),
                    "episodes": str(validation["episodes"]),
                    "cap_steps": str(cap),
                }
            )
    return rows


def read_rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != HEADER:
            raise BadInput(f"{path}: not a budget-study record (columns {reader.fieldnames})")
        return list(reader)


def merged(existing: list[dict[str, str]], found: list[dict[str, str]]) -> list[dict[str, str]]:
    """``found``'s runs replace their own rows of ``existing``; the other runs' rows stay."""
    key = ("family", "skill", "training_seed")
    replaced = {tuple(r[k] for k in key) for r in found}
    kept = [r for r in existing if tuple(r[k] for k in key) not in replaced]
    order = {s: i for i, s in enumerate(load_plan(BUDGET_STUDY_PLAN).skills)}
    families = load_plan(BUDGET_STUDY_PLAN).families
    return sorted(
        kept + found,
        key=lambda r: (
            order[r["skill"]],
            families.index(r["family"]),
            int(r["training_seed"]),
            int(r["step"]),
        ),
    )


def curves_of(rows: list[dict[str, str]]) -> list[Curve]:
    runs: dict[tuple[str, str, str], list[dict[str, str]]] = {}
    for r in rows:
        runs.setdefault((r["family"], r["skill"], r["training_seed"]), []).append(r)
    out = []
    for (fam, skill, _), part in runs.items():
        episodes = {int(r["episodes"]) for r in part}
        if len(episodes) != 1:
            raise BadInput(f"budget study: {fam} {skill} mixes validation sizes {episodes}")
        (n,) = episodes
        out.append(
            Curve(
                fam,
                skill,
                np.array([int(r["step"]) for r in part]),
                np.array([int(r["successes"]) / n for r in part]),
                n,
                int(part[0]["cap_steps"]),
            )
        )
    return out


def study_markdown(curves: list[Curve]) -> str:
    plan = load_plan(BUDGET_STUDY_PLAN)
    lines = [
        "# The budget study",
        "",
        "One seed (1) of each family per primitive skill, trained to the study's cap with every "
        "other value its protocol config, each 10,000-step snapshot on the 200 validation "
        "episodes (seeds from 900,000; never the evaluation seeds). A curve has converged at "
        f"the first snapshot where its best so far is within {TOLERANCE} of its best over the "
        "study; a skill's budget is the largest converged step of its families (the cap, if a "
        "family's converges only there). Written by `python -m benchmark budget-study` from "
        "`results/budget_study.csv`; benchmark/reports/budget_study.py states the rule.",
        "",
        "| skill | family | cap | best (step) | final | converged at | budget |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for skill in plan.skills:
        mine = [c for c in curves if c.skill == skill]
        budget = skill_budget(mine, plan.families)
        for fam in plan.families:
            (curve,) = [c for c in mine if c.family == fam] or [None]
            if curve is None:
                lines.append(f"| {skill} | {fam} | | not trained yet | | | |")
                continue
            best = int(np.argmax(curve.rates))  # the first of equals
            converged = converged_step(curve.steps, curve.rates)
            climbing = " (the cap: may still climb)" if converged == curve.cap_steps else ""
            sets = ""
            if budget is not None and budget[1] == fam:
                sets = f"**{budget[0]:,}**"
            lines.append(
                f"| {skill} | {fam} | {curve.cap_steps:,} | {curve.rates[best]:.3f} "
                f"({int(curve.steps[best]):,}) | {curve.rates[-1]:.3f} | {converged:,}{climbing} "
                f"| {sets} |"
            )
        if budget is None:
            lines.append(f"| {skill} | | | | | | pending: a family's run is missing |")
    lines.append("")
    return "\n".join(lines)


def study_figure(curves: list[Curve], path: Path) -> Path:
    plan = load_plan(BUDGET_STUDY_PLAN)
    fig, axes = subplots(1, len(plan.skills), figsize=(4.2 * len(plan.skills), 3.4))
    for ax, skill in zip(np.atleast_1d(axes), plan.skills, strict=True):
        for i, fam in enumerate(plan.families):
            for c in curves:
                if (c.family, c.skill) != (fam, skill):
                    continue
                colour = f"C{i}"
                ax.plot(c.steps / 1000, c.rates, lw=0.8, alpha=0.5, color=colour)
                ax.plot(c.steps / 1000, c.best_so_far, lw=1.6, color=colour, label=fam)
                ax.axvline(converged_step(c.steps, c.rates) / 1000, color=colour, lw=0.6, ls=":")
        ax.set_title(skill, fontsize=9)
        ax.set_xlabel("training steps (thousands)", fontsize=8)
        ax.set_ylabel("validation success (200 episodes)", fontsize=8)
        ax.set_ylim(-0.02, 1.02)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Budget study: each snapshot (thin), the best so far (thick), converged (dotted)")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=100))
    return path


def write_study(results: Path, runs_root: Path | None) -> list[Path]:
    """Merge the finished runs under ``runs_root`` (None: none) into the study's CSV, then write
    its table and figure from the CSV."""
    csv_path = results / f"{STUDY}.csv"
    existing = read_rows(csv_path)
    found = collect(runs_root) if runs_root is not None else []
    rows = merged(existing, found)
    if not rows:
        raise BadInput(
            "budget study: no finished run under runs/ and no results/budget_study.csv (train "
            "it: python -m benchmark sweep --plan benchmark/protocol/plans/budget-study.toml)"
        )
    text = csv_text(HEADER, ([r[h] for h in HEADER] for r in rows))
    paths = []
    if found:
        write_text_atomic(csv_path, text)
        paths.append(csv_path)
    curves = curves_of(list(csv.DictReader(io.StringIO(text))))
    md = results / f"{STUDY}.md"
    write_text_atomic(md, study_markdown(curves))
    paths.append(md)
    paths.append(study_figure(curves, results / f"{STUDY}.png"))
    return paths
