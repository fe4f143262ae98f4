"""Each learned family across skills at the level of runs (``results/aggregate.{csv,md}`` and
``fig_profiles.png``; Agarwal et al., NeurIPS 2021): its mean and IQM across the paper's three
primitives and across every skill it has runs of, the probability that a run of one family
beats a run of another, and one performance profile per skill. The unit is the training run:
a run's score is its success rate on its 500 default evaluation episodes, from the committed
per-episode files; a run that is not the protocol's stays out (``store.file_problem``)."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import numpy as np

from baselines.registry import families
from benchmark.core.atomic import csv_text, write_atomic
from benchmark.core.paper import PAPER_SKILLS
from benchmark.core.stats import (
    aggregate_interval,
    mean_probability_of_improvement,
    performance_profile,
)
from benchmark.protocol.record import Record
from benchmark.reports.markdown import interval_text, md_header
from benchmark.reports.notes import budgets_text
from benchmark.reports.plotting import subplots
from benchmark.reports.tables import fmt
from benchmark.skills import SKILLS

PRIMITIVES = tuple(PAPER_SKILLS)
"""the paper's three skills, which every learned family of the paper trains"""
TAUS = np.linspace(0.0, 1.0, 101)
AGGREGATE_HEADER = ["family", "skills", "statistic", "value", "ci95_low", "ci95_high", "runs"]
IMPROVEMENT_HEADER = ["family_x", "family_y", "skills", "p_x_beats_y", "ci95_low", "ci95_high"]


def family_runs(record: Record, profile: str = "default") -> dict[str, dict]:
    """family -> skill -> [each protocol run's per-episode successes], for every learned family
    that plays runs of its own skills (the plays, made of other runs, aside)."""
    out: dict[str, dict[str, list[np.ndarray]]] = {}
    for fam in families():
        if not fam.learned or fam.composition:
            continue
        for skill in SKILLS:
            runs = []
            for seed, path in record.cell_files(skill, fam.name, profile):
                df = record.episodes(path)
                if seed is not None and record.problem(path) is None:
                    runs.append(df["success"].to_numpy(float))
            if runs:
                out.setdefault(fam.name, {})[skill] = runs
    return out


def aggregate_rows(runs: dict[str, dict]) -> list[dict]:
    rows = []
    for name, by_skill in runs.items():
        scopes = {"primitives": PRIMITIVES}
        if set(by_skill) != set(PRIMITIVES):
            scopes["all"] = tuple(by_skill)
        for scope, skills in scopes.items():
            if not all(s in by_skill for s in skills):
                continue  # a family without a run of every primitive has no primitives score
            for statistic in ("mean", "iqm"):
                tasks = [by_skill[s] for s in skills]
                point, low, high = aggregate_interval(tasks, statistic)
                rows.append(
                    {
                        "family": name,
                        "skills": scope if scope == "primitives" else " ".join(skills),
                        "statistic": statistic,
                        "value": point,
                        "ci95_low": low,
                        "ci95_high": high,
                        "runs": sum(len(t) for t in tasks),
                    }
                )
    return rows


def improvement_rows(runs: dict[str, dict]) -> list[dict]:
    """P(X > Y) for every pair of families, over the primitives both have runs of."""
    rows = []
    for x, y in combinations(runs, 2):
        skills = [s for s in PRIMITIVES if s in runs[x] and s in runs[y]]
        if not skills:
            continue
        tasks = [
            (np.array([r.mean() for r in runs[x][s]]), np.array([r.mean() for r in runs[y][s]]))
            for s in skills
        ]
        point, low, high = mean_probability_of_improvement(tasks)
        rows.append(
            {
                "family_x": x,
                "family_y": y,
                "skills": " ".join(skills),
                "p_x_beats_y": point,
                "ci95_low": low,
                "ci95_high": high,
            }
        )
    return rows


def aggregate_tables(record: Record) -> tuple[str, str] | None:
    """(csv, markdown); None while no learned family has a run."""
    runs = family_runs(record)
    if not runs:
        return None
    rows, pairs = aggregate_rows(runs), improvement_rows(runs)
    # one column per name: a pair's skills and interval share the aggregate rows' columns
    header = [*AGGREGATE_HEADER, *(h for h in IMPROVEMENT_HEADER if h not in AGGREGATE_HEADER)]
    csv = csv_text(header, ([_csv(r.get(h)) for h in header] for r in [*rows, *pairs]))
    md = [
        "# The learned families across skills, at the level of runs",
        "",
        "A run's score is its success rate on the 500 default evaluation episodes. Mean: the "
        "mean over skills of each skill's mean run score; IQM: the interquartile mean of every "
        "run score of those skills pooled (Agarwal et al., NeurIPS 2021); 95 % stratified "
        "bootstrap intervals that redraw each skill's runs and their episodes. With a handful "
        "of runs a skill (each row says how many), a family's interval is wide: it resamples "
        "those runs.",
        "",
        *md_header(["family", "skills", "runs", "mean", "IQM"]),
    ]
    by_key: dict[tuple[str, str], dict[str, dict]] = {}
    for r in rows:
        by_key.setdefault((r["family"], r["skills"]), {})[r["statistic"]] = r
    for (name, skills), stat in by_key.items():
        mean, middle = stat["mean"], stat["iqm"]
        md.append(
            f"| {name} | {skills} | {mean['runs']} | {_interval(mean)} | {_interval(middle)} |"
        )
    md += [
        "",
        "## Probability of improvement",
        "",
        "P(X > Y): the chance that a run of X scores above a run of Y on the same skill (a tie "
        "counts half), averaged over the primitives both have runs of, with a 95 % bootstrap "
        "interval over each side's runs. 0.5 is no difference. "
        + budgets_note(
            record, sorted({p["family_x"] for p in pairs} | {p["family_y"] for p in pairs})
        ),
        "",
        *md_header(["X", "Y", "skills", "P(X > Y)"]),
    ]
    for p in pairs:
        shown = interval_text(p["p_x_beats_y"], p["ci95_low"], p["ci95_high"], digits=2)
        md.append(f"| {p['family_x']} | {p['family_y']} | {p['skills']} | {shown} |")
    return csv, "\n".join(md) + "\n"


def budgets_note(record: Record, names: list[str]) -> str:
    """What each family's shipped runs trained for on the primitives, from their own records:
    a comparison across families is one of budgets too, and says so."""
    parts = []
    for fam in families():
        if fam.name not in names or fam.describe_run is None or not fam.trains:
            continue
        unit = fam.budget_field.replace("total_steps", "steps") if fam.budget_field else ""
        parts.append(f"{fam.name} {budgets_text(record, fam, PRIMITIVES)} {unit}".rstrip())
    if not parts:
        return ""
    return (
        f"The families' runs trained for unequal budgets ({', '.join(PRIMITIVES)}): "
        f"{'; '.join(parts)}; a probability of improvement compares them as trained."
    )


def _interval(r: dict) -> str:
    return interval_text(r["value"], r["ci95_low"], r["ci95_high"])


def _csv(value) -> str:
    if value is None:
        return ""
    return fmt(value) if isinstance(value, float) else str(value)


def profiles_figure(record: Record) -> Path | None:
    """``fig_profiles.png``: per skill, each family's fraction of runs above each success
    rate tau, with its bootstrap band over runs."""
    runs = family_runs(record)
    skills = [s for s in SKILLS if any(s in by_skill for by_skill in runs.values())]
    if not skills:
        return None
    cols = min(3, len(skills))
    rows = -(-len(skills) // cols)
    fig, axes = subplots(rows, cols, figsize=(5.2 * cols, 3.6 * rows), squeeze=False)
    colours = {name: f"C{i % 10}" for i, name in enumerate(runs)}
    for ax, skill in zip(axes.flat, skills, strict=False):
        for name, by_skill in runs.items():
            if skill not in by_skill:
                continue
            scores = np.array([r.mean() for r in by_skill[skill]])
            profile, low, high = performance_profile(scores, TAUS)
            label = f"{name} ({len(scores)})"
            ax.step(TAUS, profile, where="post", color=colours[name], lw=1.2, label=label)
            ax.fill_between(TAUS, low, high, step="post", color=colours[name], alpha=0.12)
        ax.set_title(skill, fontsize=10)
        ax.set_xlabel("success rate τ", fontsize=9)
        ax.set_ylabel("fraction of runs > τ", fontsize=9)
        ax.set_xlim(0, 1)
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=7, loc="lower left", title="family (runs)", title_fontsize=7)
    for ax in list(axes.flat)[len(skills) :]:
        ax.axis("off")
    fig.suptitle("Performance profiles over training runs (default profile, 500 episodes a run)")
    fig.tight_layout()
    path = record.root / "fig_profiles.png"
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=100))
    return path
