"""The open angle (paper §IV-B and §V) from the per-episode files: how one-sided each shooter
is, and what a goalie that had watched it takes away (``benchmark.protocol.open_angle`` plays
the replays). ``results/open_angle.{csv,md}`` and ``fig_open_angle.png``.

Per shooter (a run, a hand-coded controller) and per learned family pooled over its runs:

- **the split**: of its goals on its default cell, those that cross left (y > 0, the side of
  the goal's centre where shoot-goalie's goalie stands) and right; the left share with a 95 %
  Wilson interval, and the split's entropy in bits (1: an even split, 0: one side only);
- **against the best-response goalie**: its success with the goalie standing at its ``y*``
  beside its default success, the difference with a paired bootstrap interval over the 500
  episodes and the exact McNemar p;
- **against the reactive goalie**: its success on shoot-moving-goalie, with a Wilson interval.

A pooled family stacks its runs' episodes (each its own ``y*``): its share and rates are over
all of them, and its McNemar count treats the same seed under two training seeds as two
pairs, as ``benchmark.reports.comparisons`` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmark.core.atomic import csv_text, write_atomic
from benchmark.core.paths import split_run_name
from benchmark.core.stats import (
    binary_entropy_bits,
    mcnemar_exact,
    paired_mean_interval,
    wilson_interval,
)
from benchmark.protocol.open_angle import (
    REACTIVE_SKILL,
    SHOOTING_SKILLS,
    Shooter,
    best_response_y,
    blocked_counts,
    recorded_goalie_y,
    shooters,
)
from benchmark.protocol.record import Record
from benchmark.reports.markdown import interval_text, md_header, sections
from benchmark.reports.plotting import subplots
from benchmark.reports.tables import fmt, fmt_significant, p_text

HEADER = [
    "skill",
    "controller",
    "runs",
    "goals",
    "left",
    "right",
    "left_share",
    "left_ci95_low",
    "left_ci95_high",
    "entropy_bits",
    "goalie_y_m",
    "blocked_goals",
    "default_rate",
    "best_response_rate",
    "difference",
    "ci95_low",
    "ci95_high",
    "mcnemar_p",
    "reactive_rate",
    "reactive_ci95_low",
    "reactive_ci95_high",
]


@dataclass(frozen=True)
class Measured:
    """One shooter's default, best-response and reactive episodes, as success arrays."""

    shooter: Shooter
    goals_y_m: np.ndarray
    goalie_y_m: float
    default: np.ndarray
    best_response: np.ndarray | None
    reactive: np.ndarray | None
    problem: str | None


def _successes(record: Record, path: Path) -> np.ndarray | None:
    return record.episodes(path)["success"].to_numpy(bool) if record.has(path) else None


def measure(record: Record) -> list[Measured]:
    """Every shooter's measurements; a replay played at another ``y*`` than its default file
    now gives (the file changed since) counts as missing."""
    played = recorded_goalie_y(record.root)
    out = []
    for s in shooters(record):
        default = record.episodes(s.default_path(record.root))
        goals = default.loc[default["success"], "crossing_y"].to_numpy(float)
        y = best_response_y(goals)
        best = _successes(record, s.best_response_path(record.root))
        if played.get((s.skill, s.cell)) != y:
            best = None
        problem = record.problem(s.default_path(record.root))
        out.append(
            Measured(
                s,
                goals,
                y,
                default["success"].to_numpy(bool),
                best,
                _successes(record, s.reactive_path(record.root)),
                problem,
            )
        )
    return out


def _mean_or_nan(values: list[float]) -> float:
    kept = [v for v in values if not math.isnan(v)]
    return float(np.mean(kept)) if kept else math.nan


def _row(skill: str, name: str, group: list[Measured]) -> dict:
    goals = np.concatenate([m.goals_y_m for m in group])
    left, n = int((goals > 0).sum()), len(goals)
    low, high = wilson_interval(left, n)
    row = {
        "skill": skill,
        "controller": name,
        "runs": len(group),
        "goals": n,
        "left": left,
        "right": n - left,
        "left_share": left / n if n else math.nan,
        "left_ci95_low": low,
        "left_ci95_high": high,
        # a goalie faces one policy: a family's entropy is its runs' mean (those that scored)
        "entropy_bits": _mean_or_nan(
            [binary_entropy_bits(int((m.goals_y_m > 0).sum()), len(m.goals_y_m)) for m in group]
        ),
        "goalie_y_m": group[0].goalie_y_m if len(group) == 1 else math.nan,
        "blocked_goals": sum(int(blocked_counts(m.goals_y_m, (m.goalie_y_m,))[0]) for m in group),
        "default_rate": float(np.mean(np.concatenate([m.default for m in group]))),
    }
    if all(m.best_response is not None for m in group):
        a = np.concatenate([m.default for m in group])
        b = np.concatenate([m.best_response for m in group])
        d_low, d_high = paired_mean_interval(b.astype(float) - a)
        row |= {
            "episodes": len(b),
            "best_response_successes": int(b.sum()),
            "best_response_rate": float(b.mean()),
            "difference": float(b.mean() - a.mean()),
            "ci95_low": d_low,
            "ci95_high": d_high,
            "mcnemar_p": mcnemar_exact(int((a & ~b).sum()), int((b & ~a).sum())),
        }
    if all(m.reactive is not None for m in group):
        r = np.concatenate([m.reactive for m in group])
        r_low, r_high = wilson_interval(int(r.sum()), len(r))
        row |= {"reactive_rate": float(r.mean()), "reactive_ci95_low": r_low}
        row |= {"reactive_ci95_high": r_high}
    return row


def open_angle_rows(record: Record) -> list[dict]:
    """A row per shooter, then per learned family with two runs or more (protocol runs only).
    The open-angle table, its figure and the claims share them: computed once per record."""
    return [dict(r) for r in record.derived(_open_angle_rows)]


def _open_angle_rows(record: Record) -> list[dict]:
    measured = measure(record)
    rows = []
    for skill in SHOOTING_SKILLS:
        mine = [m for m in measured if m.shooter.skill == skill]
        for m in mine:
            rows.append({**_row(skill, m.shooter.cell, [m]), "problem": m.problem})
        by_family: dict[str, list[Measured]] = {}
        for m in mine:
            family, seed = split_run_name(m.shooter.cell)
            if seed is not None and m.problem is None:
                by_family.setdefault(family, []).append(m)
        for family, group in by_family.items():
            if len(group) > 1:
                rows.append({**_row(skill, f"{family} (pooled)", group), "problem": None})
    return rows


def _csv(rows: list[dict]) -> str:
    def cell(key: str, value) -> str:
        if isinstance(value, str):
            return value
        if isinstance(value, int):
            return str(value)
        if key == "mcnemar_p":
            return fmt_significant(value)
        return fmt(value, 2) if key == "goalie_y_m" else fmt(value)

    return csv_text(HEADER, ([cell(k, r.get(k, math.nan)) for k in HEADER] for r in rows))


def _md_row(r: dict) -> str:
    def rate(key: str) -> str:
        return fmt(r.get(key, math.nan), 3) or "—"

    split = f"{r['left']} / {r['right']}"
    share = (
        interval_text(r["left_share"], r["left_ci95_low"], r["left_ci95_high"], digits=2)
        if r["goals"]
        else "—"
    )
    y = f"{r['goalie_y_m']:+.2f}" if not math.isnan(r["goalie_y_m"]) else "per run"
    best = "replay missing"
    if "difference" in r:
        best = (
            f"{r['best_response_rate']:.3f}: {r['difference']:+.3f} "
            f"[{r['ci95_low']:+.3f}, {r['ci95_high']:+.3f}], {p_text(r['mcnemar_p'])}"
        )
    reactive = "replay missing"
    if "reactive_rate" in r:
        reactive = (
            f"{r['reactive_rate']:.3f} [{r['reactive_ci95_low']:.3f}, "
            f"{r['reactive_ci95_high']:.3f}]"
        )
    mark = f" **not the protocol: {r['problem']}**" if r.get("problem") else ""
    return (
        f"| {r['controller']}{mark} | {split} | {share} | {fmt(r['entropy_bits'], 2) or '—'} | "
        f"{y} | {r['blocked_goals']} | {rate('default_rate')} | {best} | {reactive} |"
    )


def open_angle_tables(record: Record) -> tuple[str, str] | None:
    """(csv, markdown), or None before any replay is played."""
    if not recorded_goalie_y(record.root):
        return None
    rows = open_angle_rows(record)
    md = [
        "# The open angle: how one-sided each shooter is, and what a goalie that watched it "
        "takes away",
        "",
        "Computed from the per-episode files (`python -m benchmark open-angle` plays the "
        "replays; `benchmark/protocol/open_angle.py` and `benchmark/reports/open_angle.py` say "
        "how). Left / right: a shooter's goals on its default cell by the side of the goal's "
        "centre they cross (left: y > 0). Share: the left share with its 95 % Wilson interval; "
        "entropy: of that split, in bits (1 even, 0 one side; a family's is its runs' mean: "
        "a goalie faces one policy at a time, and a pooled share mixes runs that may favour "
        "opposite sides). y\\*: the static goalie's place "
        "(m, 1 cm grid over ±0.51 m) that would have blocked the most of those goals; blocked: "
        "how many it would have. Best response: the same 500 evaluation episodes replayed on "
        "shoot-goalie with the goalie standing at y\\*, minus the default success, with a paired "
        "bootstrap interval and the exact McNemar p. Reactive: success on shoot-moving-goalie "
        "(a shoot-moving-goalie shooter's default cell). Pooled rows stack a family's runs, "
        "each against its own y\\*.",
    ]
    for skill, mine in sections(rows, "skill", SHOOTING_SKILLS):
        default = "static goalie at 0" if skill != REACTIVE_SKILL else "reactive goalie"
        md += [
            "",
            f"## {skill} (default cell: {default})",
            "",
            *md_header(
                [
                    "controller",
                    "left / right",
                    "left share",
                    "entropy",
                    "y\\* (m)",
                    "blocked",
                    "default",
                    "best response: rate, difference",
                    "reactive",
                ]
            ),
            *(_md_row(r) for r in mine),
        ]
    return _csv(rows), "\n".join(md) + "\n"


MAX_HEIGHT_IN = 10.6  # at 110 dpi, 1,166 px: within a 1920 x 1200 screen


def open_angle_figure(record: Record, path: Path | None = None) -> Path | None:
    """Each shooter's left share (Wilson interval) and its success on its default cell, against
    its best-response goalie and against the reactive goalie; None before any replay."""
    if not recorded_goalie_y(record.root):
        return None
    path = path or record.root / "fig_open_angle.png"
    rows = [r for r in open_angle_rows(record) if not r.get("problem")]
    # a row a shooter, 0.28 in each, until the figure would pass a 1200 px screen: then the
    # rows (and their labels) shrink to fit it
    height = min(0.28 * len(rows) + 1.6, MAX_HEIGHT_IN)
    label_size = min(7.0, 7.0 * (MAX_HEIGHT_IN - 1.6) / (0.28 * max(len(rows), 1)))
    fig, (share_ax, rate_ax) = subplots(1, 2, figsize=(10, height), sharey=True)
    labels = [f"{r['skill'].replace('shoot-', '')}: {r['controller']}" for r in rows]
    ys = np.arange(len(rows))[::-1]
    for y, r in zip(ys, rows, strict=True):
        if r["goals"]:
            err = [[r["left_share"] - r["left_ci95_low"]], [r["left_ci95_high"] - r["left_share"]]]
            share_ax.errorbar(r["left_share"], y, xerr=err, fmt="o", color="C0", ms=4, capsize=2)
        for key, marker, colour in (
            ("default_rate", "o", "0.3"),
            ("best_response_rate", "x", "C3"),
            ("reactive_rate", "^", "C2"),
        ):
            if not math.isnan(r.get(key, math.nan)):
                rate_ax.plot(r[key], y, marker, color=colour, ms=5)
    share_ax.axvspan(0.35, 0.65, color="C0", alpha=0.1, label="0.35-0.65")
    share_ax.axvline(0.5, color="C0", lw=0.6)
    share_ax.set_xlim(-0.02, 1.02)
    share_ax.set_xlabel("share of goals to the left (95 % Wilson)")
    share_ax.legend(fontsize=7, loc="lower right")
    for marker, colour, label in (
        ("o", "0.3", "default cell"),
        ("x", "C3", "goalie at its y*"),
        ("^", "C2", "reactive goalie"),
    ):
        rate_ax.plot([], [], marker, color=colour, label=label)
    rate_ax.set_xlim(-0.02, 1.02)
    rate_ax.set_xlabel("success rate (500 episodes)")
    rate_ax.legend(fontsize=7, loc="lower left")
    share_ax.set_yticks(ys, labels, fontsize=label_size)
    for ax in (share_ax, rate_ax):
        ax.grid(axis="x", lw=0.3)
    fig.suptitle("The open angle: one-sidedness and success against a goalie that watched")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))
    return path
