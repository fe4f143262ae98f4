"""The one table builder behind Tables II and III and the reality-gap table.

A table is the paper's grid (a row per skill, or hand-coded variant, from each ``SkillSpec``; a
column per registered family with a ``column``) and, below it, every other controller with
per-episode files (the ``random`` floor, outside controllers) as a row of its own. What a cell
shows is a ``Measure``: the success rate with its interval, or the time to success. A learned
family's cell pools the training seeds of the protocol; a seed that is not (a short run shipped
with ``--allow-short``, a file of fewer episodes) stays out of the pooled entry and its
interval, and is shown marked in its own row, the pooled entry naming it as left out.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from baselines.family import Family
from baselines.registry import families, never_plays
from benchmark.core.atomic import csv_text
from benchmark.core.paper import PaperRow
from benchmark.core.stats import (
    iqm,
    mean_std,
    run_level_interval,
    stratified_bootstrap_mean,
    wilson_interval,
)
from benchmark.protocol.record import Record
from benchmark.reports.markdown import interval_text, md_header, runs_rate_text
from benchmark.reports.presentation import shown
from benchmark.skills import SKILLS

NOT_AVAILABLE = "not available: no per-episode file"
NOT_APPLICABLE = "not applicable"  # a cell that can never exist (baselines.registry.never_plays)


@dataclass(frozen=True)
class Row:
    """A row of the paper's grid: a skill, or a hand-coded variant of it."""

    label: str
    skill: str
    paper: PaperRow

    @property
    def handcoded(self) -> str:
        return self.paper.handcoded


@dataclass(frozen=True)
class Column:
    heading: str
    family: Family

    def controller(self, row: Row) -> str:
        return row.handcoded if shown(self.family).row_controller else self.family.name


def table_rows() -> list[Row]:
    """Every registered skill's rows, in registration order."""
    return [Row(p.label, spec.name, p) for spec in SKILLS.values() for p in spec.rows]


def table_columns(time: bool = False) -> list[Column]:
    """The registered families with a column (``time``: those with a Table III column)."""
    return [
        Column(shown(f).column, f)
        for f in families()
        if shown(f).column and (shown(f).time_column or not time)
    ]


def fmt(x: float | None, digits: int = 4) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def fmt_significant(x: float | None) -> str:
    """Six significant digits, for a number that can be tiny (a p-value): fixed decimals would
    write p = 1.4e-17 as 0.000000."""
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.6g}"


def p_text(p: float) -> str:
    """ "p = 1.5e-97"; a p-value that underflowed to 0 (below the smallest double) is
    "p < 1e-300", never "p = 0"."""
    return "p < 1e-300" if p == 0 else f"p = {p:.2g}"


def _mark(problem: str | None) -> str:
    return "" if problem is None else f" **not the protocol: {problem}**"


def _status(problem: str | None) -> str:
    return "measured" if problem is None else f"NOT THE PROTOCOL: {problem}"


@dataclass(frozen=True)
class Measure:
    """What a table's cells show, as functions of the per-episode files."""

    header: list[str]
    paper: Callable[[Row, Column], tuple[dict[str, Any], str]]
    """(csv fields, text such as "paper 0.99") of the paper's value for a cell"""
    of_file: Callable[[pd.DataFrame], tuple[dict[str, Any], str, Any]]
    """(csv fields, text, value to pool) of one per-episode file"""
    pooled: Callable[[list[Any]], tuple[dict[str, Any], str]]
    """(csv fields, text) over a learned family's training seeds"""
    per_seed: bool
    """whether each training seed's text also goes into a table of its own"""


def success_measure(paper_value: Callable[[Row, Column], str]) -> Measure:
    """Success rates with 95 % Wilson intervals; ``paper_value`` is the paper's, as text."""

    def paper(row: Row, col: Column) -> tuple[dict[str, Any], str]:
        ref = paper_value(row, col)
        return {"paper": ref}, f"paper {ref}" if ref else "not in the paper"

    def of_file(df: pd.DataFrame) -> tuple[dict[str, Any], str, Any]:
        n, k = len(df), int(df["success"].sum())
        lo, hi = wilson_interval(k, n)
        fields = {
            "episodes": n,
            "successes": k,
            "success_rate": fmt(k / n),
            "ci95_low": fmt(lo),
            "ci95_high": fmt(hi),
        }
        success = df["success"].to_numpy(float)
        return fields, f"{interval_text(k / n, lo, hi)}, n = {n}", success

    def pooled(runs: list[Any]) -> tuple[dict[str, Any], str]:
        rates, sizes = [float(r.mean()) for r in runs], [r.size for r in runs]
        wins = [int(r.sum()) for r in runs]
        mean = float(np.mean(rates))
        lo, hi = stratified_bootstrap_mean(runs)
        middle = iqm(rates)  # the interquartile mean over runs (rliable's IQM)
        iqm_lo, iqm_hi = run_level_interval(runs, "iqm")
        fields = {
            "episodes": sum(sizes),
            "success_rate": fmt(mean),
            "ci95_low": fmt(lo),
            "ci95_high": fmt(hi),
            "seeds_min": fmt(min(rates)),
            "seeds_max": fmt(max(rates)),
            "iqm": fmt(middle),
            "iqm_ci95_low": fmt(iqm_lo),
            "iqm_ci95_high": fmt(iqm_hi),
        }
        if len(set(rates)) == 1 and rates[0] in (0.0, 1.0):  # every run none or all: said so
            return fields, runs_rate_text(wins, sizes, lo, hi)
        # with fewer than four runs the IQM cuts nothing: it is the mean, and not repeated
        shown_iqm = f", IQM {interval_text(middle, iqm_lo, iqm_hi)}" if len(rates) >= 4 else ""
        text = (
            f"{interval_text(mean, lo, hi)} over {len(rates)} seeds{shown_iqm} (range "
            f"{min(rates):.3f}–{max(rates):.3f}; n = {min(sizes)} each)"
        )
        return fields, text

    return Measure(SUCCESS_HEADER, paper, of_file, pooled, per_seed=True)


FEW_SUCCESSES = 10  # ours: a mean time from fewer successes than this is marked


def _few(n: int) -> str:
    return f" (fewer than {FEW_SUCCESSES} successes)" if n < FEW_SUCCESSES else ""


def _std(std: float) -> str:
    """A sample std, or "—" for a single success (it has none)."""
    return "—" if np.isnan(std) else f"{std:.2f}"


def time_measure(paper_time: Callable[[Row, Column], tuple[float, float] | None]) -> Measure:
    """Mean ± sample std of the time to success; ``paper_time`` is the paper's (mean, std)."""

    def paper(row: Row, col: Column) -> tuple[dict[str, Any], str]:
        ref = paper_time(row, col)
        pm, ps = ref if ref else ("", "")
        return {"paper_mean_s": pm, "paper_std_s": ps}, (
            f"paper {pm} ± {ps}" if ref else "not in the paper"
        )

    def of_file(df: pd.DataFrame) -> tuple[dict[str, Any], str, Any]:
        times = df.loc[df["success"], "time_s"].to_numpy()
        mean, std = mean_std(times)
        fields = {"successes": len(times), "time_mean_s": fmt(mean, 3), "time_std_s": fmt(std, 3)}
        if not len(times):
            return fields, "no success", times
        return fields, f"{mean:.2f} ± {_std(std)}, n = {len(times)}{_few(len(times))}", times

    def pooled(runs: list[np.ndarray]) -> tuple[dict[str, Any], str]:
        """The mean over the seeds of each seed's mean time to success (a seed without a
        success has none, and is left out), with a stratified bootstrap interval over those
        seeds and their successful episodes: a family's time is its runs', as its rate is."""
        timed = [t for t in runs if len(t)]
        successes = sum(len(t) for t in runs)
        fields = {"successes": successes, "time_mean_s": "", "time_std_s": ""}
        if not timed:
            return fields, f"no success over {len(runs)} seeds"
        mean = float(np.mean([t.mean() for t in timed]))
        lo, hi = run_level_interval(timed, "mean")
        fields.update(
            time_mean_s=fmt(mean, 3), time_ci95_low_s=fmt(lo, 3), time_ci95_high_s=fmt(hi, 3)
        )
        per_seed = " / ".join(
            "—, n = 0" if not len(t) else f"{t.mean():.2f} ± {_std(mean_std(t)[1])}, n = {len(t)}"
            for t in runs
        )
        text = (
            f"{interval_text(mean, lo, hi, 2)}, the mean of {len(timed)} seeds' means"
            f"{_few(successes)} (each seed: {per_seed})"
        )
        if len(timed) < len(runs):
            text += f" ({len(timed)} of {len(runs)} seeds succeeded)"
        return fields, text

    return Measure(TIME_HEADER, paper, of_file, pooled, per_seed=False)


SUCCESS_HEADER = [
    "row",
    "skill",
    "family",
    "controller",
    "training_seed",
    "episodes",
    "successes",
    "success_rate",
    "ci95_low",
    "ci95_high",
    "seeds_min",
    "seeds_max",
    "iqm",
    "iqm_ci95_low",
    "iqm_ci95_high",
    "paper",
    "status",
]
TIME_HEADER = [
    "row",
    "skill",
    "family",
    "controller",
    "training_seed",
    "successes",
    "time_mean_s",
    "time_std_s",
    "time_ci95_low_s",
    "time_ci95_high_s",
    "paper_mean_s",
    "paper_std_s",
    "status",
]


def _cell(
    record: Record,
    profile: str,
    measure: Measure,
    base: dict[str, Any],
    skill: str,
    controller: str,
    ref_text: str,
) -> tuple[list[dict[str, Any]], str, list[tuple[int, str]]]:
    """(csv rows, markdown text, (seed, text) per training seed) of one cell."""
    files = record.cell_files(skill, controller, profile)
    if not files:
        never = never_plays(controller, skill)
        if never is not None:
            return [{**base, "status": f"{NOT_APPLICABLE}: {never}"}], "not applicable", []
        return [{**base, "status": NOT_AVAILABLE}], f"not yet available ({ref_text})", []
    rows, values, seeds, left_out = [], [], [], []
    text = ""
    for seed, path in files:
        df = record.episodes(path)
        problem = record.problem(path)
        fields, text, value = measure.of_file(df)
        if problem is None:
            values.append(value)
        else:
            left_out.append(seed)
        rows.append(
            {
                **base,
                **fields,
                "training_seed": "" if seed is None else seed,
                "status": _status(problem),
            }
        )
        text = f"{text}{_mark(problem)}"
        if seed is not None:
            seeds.append((seed, text))
    if files[0][0] is None:
        return rows, f"{text} ({ref_text})", seeds
    if not values:  # no protocol seed at all: nothing to pool
        return rows, f"no training seed of the protocol ({ref_text})", seeds
    fields, pooled_text = measure.pooled(values)
    status = f"over {len(values)} training seeds"
    if left_out:
        out = ", ".join(map(str, left_out))
        status += f"; seed {out} left out: not the protocol"
        pooled_text += f" **seed {out} left out: not the protocol**"
    rows.append({**base, **fields, "training_seed": "all seeds", "status": status})
    return rows, f"{pooled_text} ({ref_text})", seeds


def other_controllers(
    record: Record, profile: str, columns: list[Column] | None = None
) -> list[str]:
    """Controllers with per-episode files that are neither a column (of ``columns``, default
    Table II's) nor a row's hand-coded controller: the random floor, outside controllers,
    families without a column there (CMA-ES in Table III, which has no CMA-ES column)."""
    columns = table_columns() if columns is None else columns
    shown = {c.family.name for c in columns} | {r.handcoded for r in table_rows()}
    return [c for c in record.controllers(profile) if c not in shown]


def build_table(
    record: Record,
    profile: str,
    measure: Measure,
    columns: list[Column],
    title: str,
    notes: list[str],
) -> tuple[str, str]:
    """(csv, markdown) of one table."""
    rows = table_rows()
    csv_rows, md_cells, per_seed = [], {}, []
    for row in rows:
        for col in columns:
            ctrl = col.controller(row)
            paper_fields, ref_text = measure.paper(row, col)
            base = {
                "row": row.label,
                "skill": row.skill,
                "family": col.heading,
                "controller": ctrl,
                **paper_fields,
            }
            out, md_cells[row.label, col.heading], seeds = _cell(
                record, profile, measure, base, row.skill, ctrl, ref_text
            )
            csv_rows += out
            if measure.per_seed and row.label == row.skill:
                per_seed += [f"| {row.skill} | {col.heading} | {s} | {t} |" for s, t in seeds]
    md = [
        f"# {title}",
        "",
        *md_header(["skill", *(c.heading for c in columns)]),
    ]
    for row in rows:
        cells = " | ".join(md_cells[row.label, c.heading] for c in columns)
        md.append(f"| {row.label} | {cells} |")
    if per_seed:
        md += [
            "",
            "Per training seed (95 % Wilson intervals):",
            "",
            *md_header(["skill", "family", "training seed", "success rate"]),
            *per_seed,
        ]
    others = other_controllers(record, profile, columns)
    if others:
        md += [
            "",
            "Other controllers (not in the paper; the random one is the floor):",
            "",
            *md_header(["controller", *SKILLS]),
        ]
        for ctrl in others:
            texts = []
            for skill in SKILLS:
                base = {"row": skill, "skill": skill, "family": "other", "controller": ctrl}
                out, text, _ = _cell(
                    record, profile, measure, base, skill, ctrl, "not in the paper"
                )
                csv_rows += out
                texts.append(text.removesuffix(" (not in the paper)"))
            md.append(f"| {ctrl} | " + " | ".join(texts) + " |")
    md += ["", *(f"{note}\n" for note in notes if note)]
    header = measure.header
    csv_out = csv_text(header, ([r.get(h, "") for h in header] for r in csv_rows))
    return csv_out, "\n".join(md).rstrip() + "\n"
