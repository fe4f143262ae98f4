"""What every claim's verdict is built from (``claims``, ``conjectures``): the verdict words,
the level of every test, and the run-level pieces: a side by name, a family's runs paired with
another side's run, the runs that differ (Holm), and a verdict read run by run."""

from __future__ import annotations

import numpy as np

from baselines.registry import families
from benchmark.core.paths import split_run_name
from benchmark.core.stats import holm_adjusted, mcnemar_exact, stratified_bootstrap_mean
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import Side, sides
from benchmark.reports.markdown import interval_text
from benchmark.reports.presentation import shown

HOLDS, FAILS, UNSURE = "holds", "does not hold", "cannot separate"
SIGNIFICANCE = 0.05  # ours: the level of every test below
FAILS_BELOW = 0.5  # ours: a family "fails" a skill when its interval lies below this rate
SOLVES_FROM = 0.9  # ours: and "solves" it when its interval lies at or above this one
ONE_SIDE_FROM = 0.9  # ours: a run shoots "to one side" when its larger side's share lies above
OPEN_ANGLE_SHARE = (0.35, 0.65)  # the open-angle issue's: a left share this even is "both sides"
OPEN_ANGLE_DROP = 0.05  # the open-angle issue's: at most this much lost to the best response


def side_named(record: Record, skill: str, profile: str, name: str) -> Side | None:
    return next((s for s in sides(record, skill, profile) if s.name == name), None)


def family_side(record: Record, skill: str, profile: str, paper_column: str) -> Side | None:
    """The runs of the family that reproduces one of the paper's columns (``TRAINED``,
    ``CMAES``), pooled, or its one run."""
    family = next(f.name for f in families() if shown(f).paper_column == paper_column)
    pooled = side_named(record, skill, profile, f"{family} (pooled)")
    if pooled is not None:
        return pooled
    runs = [s for s in sides(record, skill, profile) if s.name.startswith(f"{family}-seed")]
    return runs[0] if len(runs) == 1 else None


def ci_text(low: float, high: float, digits: int = 3) -> str:
    """A difference's interval, signed."""
    return interval_text(None, low, high, digits, signed=True)


def family_rate(side: Side) -> tuple[float, float, float]:
    runs = [r["success"].to_numpy(float) for r in side.runs]
    low, high = stratified_bootstrap_mean(runs)
    return float(np.mean([r.mean() for r in runs])), low, high


def runs_minus(a: Side, b: Side) -> list[np.ndarray]:
    """Each run of ``a`` minus ``b``'s one run, episode by episode (the same evaluation seeds):
    run paired with run, so that each of ``b``'s episodes enters each pair once."""
    base = b.runs[0]["success"].to_numpy(float)
    return [r["success"].to_numpy(float) - base for r in a.runs]


def holm_runs(a: Side, b: Side) -> tuple[list[str], list[str]]:
    """The runs of ``a`` significantly worse and better than ``b``'s run: each run's exact
    McNemar against it, Holm-corrected across the runs."""
    diffs = runs_minus(a, b)
    ps = [mcnemar_exact(int((d > 0).sum()), int((d < 0).sum())) for d in diffs]
    names = run_names(a)
    worse = [n for n, d, q in zip(names, diffs, holm_adjusted(ps), strict=True) if q <
             SIGNIFICANCE and d.mean() < 0]  # fmt: skip
    better = [n for n, d, q in zip(names, diffs, holm_adjusted(ps), strict=True) if q <
              SIGNIFICANCE and d.mean() > 0]  # fmt: skip
    return worse, better


def run_names(side: Side) -> list[str]:
    family = split_run_name(side.name.removesuffix(" (pooled)"))[0]
    return [f"{family}-seed{k}" for k in side.seeds] if side.seeds else [side.name]


def runs_verdict(names: list[str], follows: list[bool]) -> tuple[str, str]:
    """(verdict, which runs do not follow) of a claim about a policy, run by run."""
    k, n = sum(follows), len(follows)
    others = [name for name, ok in zip(names, follows, strict=True) if not ok]
    verdict = HOLDS if k == n else FAILS if k == 0 else f"holds for {k} of {n} runs"
    return verdict, (f" (not {', '.join(others)})" if others else "")
