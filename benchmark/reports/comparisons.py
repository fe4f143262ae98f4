"""Paired comparisons between controllers, from the per-episode files only.

Every cell plays the same evaluation seeds, so two cells are paired episode by episode. For
each skill and profile and each pair of controllers — every learned run, and each learned
family pooled over its training seeds — this gives the success difference with a bootstrap
interval over the paired episodes and an exact McNemar p-value from the discordant episodes,
and the time difference over the episodes both solved with its bootstrap interval.

A pooled family pairs each of its runs with each run of the other side on the same episodes
and stacks those pairs: its McNemar count then treats a seed's episode as independent of the
same seed's episode under another training seed, which it is not quite (say so beside it).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from baselines.registry import is_learned
from benchmark.core.atomic import csv_text
from benchmark.core.paths import controller_name, split_run_name
from benchmark.core.run_pairs import run_pairs_interval, run_pairs_mean
from benchmark.core.stats import (
    holm_adjusted,
    mcnemar_exact,
    paired_mean_interval,
    two_family_interval,
)
from benchmark.protocol.record import Record
from benchmark.reports.markdown import md_header
from benchmark.reports.tables import fmt, fmt_significant
from benchmark.sim.params import TABLE_PROFILES

HEADER = [
    "profile",
    "skill",
    "a",
    "b",
    "pairs",
    "a_rate",
    "b_rate",
    "difference",
    "ci95_low",
    "ci95_high",
    "only_a",
    "only_b",
    "mcnemar_p",
    "run_pairs_differ",
    "both_solved",
    "time_difference_s",
    "time_ci95_low",
    "time_ci95_high",
]


@dataclass(frozen=True)
class Side:
    """A controller as compared: one run, or a learned family's runs pooled."""

    name: str
    runs: tuple[pd.DataFrame, ...]
    pooled: bool = False
    seeds: tuple[int, ...] = ()
    """a pooled side's training seeds, one per run"""

    @functools.cached_property
    def successes(self) -> tuple[np.ndarray, ...]:
        """Each run's per-episode successes (read once however often the side is compared)."""
        return tuple(r["success"].to_numpy(bool) for r in self.runs)

    @functools.cached_property
    def times_s(self) -> tuple[np.ndarray, ...]:
        """Each run's per-episode times."""
        return tuple(r["time_s"].to_numpy() for r in self.runs)


def sides(record: Record, skill: str, profile: str) -> list[Side]:
    """Every controller with protocol files for the skill: each run, then each learned
    family's runs pooled (where it has more than one). A file or a shipped run that is not
    the protocol's is no side (``store.file_problem``)."""
    folder = record.root / "episodes" / profile / skill
    single, by_family = [], {}
    for path in record.files(folder):
        df = record.episodes(path)
        if record.problem(path):
            continue
        single.append(Side(controller_name(path.stem), (df,)))
        family, seed = split_run_name(path.stem)
        if seed is not None and is_learned(family):
            by_family.setdefault(family, []).append((seed, df))
    pooled = [
        Side(
            f"{family} (pooled)",
            tuple(df for _, df in runs),
            pooled=True,
            seeds=tuple(k for k, _ in runs),
        )
        for family, runs in by_family.items()
        if len(runs) > 1
    ]
    return single + pooled


def compare(a: Side, b: Side, matched: bool = False, memo: dict | None = None) -> dict:
    """The paired figures of ``a`` against ``b`` (positive: ``a`` better or slower).
    ``matched``: the two sides hold the same runs (one controller on two profiles), paired run
    with run rather than every run with every run. ``memo``: ``two_family_interval``'s, kept
    by a caller comparing many pairs."""
    diffs, times, only_a, only_b = [], {}, 0, 0
    runs_a, runs_b = range(len(a.runs)), range(len(b.runs))
    pairs = (
        list(zip(runs_a, runs_b, strict=True))
        if matched
        else [(i, j) for i in runs_a for j in runs_b]
    )
    for i, j in pairs:
        sa, sb = a.successes[i], b.successes[j]
        diffs.append(sa.astype(int) - sb.astype(int))
        only_a += int(np.sum(sa & ~sb))
        only_b += int(np.sum(~sa & sb))
        both = sa & sb
        times[i, j] = a.times_s[i][both] - b.times_s[j][both]
    d, t = np.concatenate(diffs), np.concatenate(list(times.values()))
    pooled = not matched and (a.pooled or b.pooled)
    if pooled:  # a family's time is its runs': the mean over run pairs, runs resampled
        time_difference = run_pairs_mean(times)
        t_low, t_high = run_pairs_interval(times, len(a.runs), len(b.runs))
    else:
        time_difference = float(t.mean()) if t.size else math.nan
        t_low, t_high = paired_mean_interval(t)
    if pooled:
        # a pooled side is runs, not episodes: each run pair's own McNemar, Holm-corrected
        # across the pairs, and an interval that redraws each side's runs on its own; no
        # single p stacks one run's episodes with several runs' (it overstated the evidence)
        low, high = two_family_interval(
            [x.astype(float) for x in a.successes],
            [y.astype(float) for y in b.successes],
            memo=memo,
        )
        ps = [mcnemar_exact(int((e > 0).sum()), int((e < 0).sum())) for e in diffs]
        differ = sum(q < 0.05 for q in holm_adjusted(ps))
        p_value, run_pairs = math.nan, f"{differ} of {len(diffs)}"
    else:
        low, high = paired_mean_interval(d)
        p_value, run_pairs = mcnemar_exact(only_a, only_b), ""
    rate = lambda side: float(np.mean([s.mean() for s in side.successes]))  # noqa: E731
    return {
        "a": a.name,
        "b": b.name,
        "pairs": d.size,
        "a_rate": rate(a),
        "b_rate": rate(b),
        "difference": float(d.mean()),
        "ci95_low": low,
        "ci95_high": high,
        "only_a": only_a,
        "only_b": only_b,
        "mcnemar_p": p_value,
        "run_pairs_differ": run_pairs,
        "both_solved": t.size,
        "time_difference_s": time_difference,
        "time_ci95_low": t_low,
        "time_ci95_high": t_high,
    }


def _related(a: Side, b: Side) -> bool:
    """A family's pooled side against one of its own runs says nothing new."""
    fa, fb = a.name.removesuffix(" (pooled)"), b.name.removesuffix(" (pooled)")
    return (a.pooled and split_run_name(b.name)[0] == fa) or (
        b.pooled and split_run_name(a.name)[0] == fb
    )


def comparisons(record: Record, skills: list[str]) -> list[dict]:
    rows, memo = [], {}
    for profile in TABLE_PROFILES:
        for skill in skills:
            found = sides(record, skill, profile)
            for i, a in enumerate(found):
                for b in found[i + 1 :]:
                    if not _related(a, b):
                        rows.append(
                            {"profile": profile, "skill": skill, **compare(a, b, memo=memo)}
                        )
    return rows


def _p(p: float) -> str:
    return f"{p:.2g}" if p < 0.001 else f"{p:.3f}"


def _shown_p(r: dict) -> str:
    """A single-run pair's McNemar p; a pooled pair's count of run pairs that differ."""
    if r["run_pairs_differ"]:
        return f"{r['run_pairs_differ']} run pairs differ"
    return _p(r["mcnemar_p"])


def comparisons_tables(record: Record, skills: list[str]) -> tuple[str, str]:
    """(csv of every pair, markdown of the pairs between non-seed sides)."""
    rows = comparisons(record, skills)

    def cell(r: dict, h: str) -> str:
        v = r[h]
        if isinstance(v, str) or h in ("pairs", "only_a", "only_b", "both_solved"):
            return str(v)
        return fmt_significant(v) if h == "mcnemar_p" else fmt(v)

    csv_out = csv_text(HEADER, ([cell(r, h) for h in HEADER] for r in rows))
    md = [
        "# Paired comparisons",
        "",
        "Every pair of controllers on the same evaluation episodes (`comparisons.csv` holds "
        "every pair, each learned run included; below, the pairs between non-seed sides). "
        "Difference = success rate of A minus B, with a 95 % percentile bootstrap interval over "
        "the paired episodes; McNemar = exact two-sided p from the episodes only one side "
        "solved; Δt = mean time of A minus B over the episodes both solved (s), bootstrap "
        "interval. A pooled family is its runs: its difference is the mean of its runs' rates "
        "minus the other side's, with an interval that redraws each side's runs (and their "
        "episodes) on its own, and in place of one p, how many of its run pairs differ "
        "(each pair's exact McNemar, Holm-corrected across the pairs, p < 0.05); its only A / "
        "only B count the episodes over all its run pairs, and its Δt is the mean over run "
        "pairs of each pair's mean, its interval drawing each side's runs, then each pair's "
        "episodes.",
    ]
    for profile in TABLE_PROFILES:
        for skill in skills:
            shown = [
                r
                for r in rows
                if r["profile"] == profile
                and r["skill"] == skill
                and split_run_name(r["a"])[1] is None
                and split_run_name(r["b"])[1] is None
            ]
            if not shown:
                continue
            md += [
                "",
                f"## {skill} ({profile})",
                "",
                *md_header(
                    [
                        "A",
                        "B",
                        "A rate",
                        "B rate",
                        "difference [95 %]",
                        "only A / only B",
                        "McNemar p",
                        "Δt s [95 %] (n)",
                    ]
                ),
            ]
            for r in shown:
                dt = (
                    "—"
                    if not r["both_solved"]
                    else f"{r['time_difference_s']:+.2f} [{r['time_ci95_low']:+.2f}, "
                    f"{r['time_ci95_high']:+.2f}] ({r['both_solved']})"
                )
                md.append(
                    f"| {r['a']} | {r['b']} | {r['a_rate']:.3f} | {r['b_rate']:.3f} | "
                    f"{r['difference']:+.3f} [{r['ci95_low']:+.3f}, {r['ci95_high']:+.3f}] | "
                    f"{r['only_a']} / {r['only_b']} | {_shown_p(r)} | {dt} |"
                )
    return csv_out, "\n".join(md) + "\n"
