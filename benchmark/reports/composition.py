"""Primitive skills composed into a play (``results/composition.{csv,md}``), from the
per-episode files only.

For every play cell (a family with a ``composition``: ``play-handcoded``, ``play-best``,
``play-<family>-seed<K>``) on each table profile: its success with a Wilson interval and mean
time to success; where its failures ended (the play's stage in the last decision: go-to-ball,
turn or shoot) and how often it went back to go-to-ball after losing the ball (the records'
``stage`` and ``returns`` columns, the play's episode notes); and beside it the product of
its primitives' success rates on their own skills (the same profile's files of the cells its
``Composition.parts`` names), the rate independent hand-overs would give, with the difference and
its bootstrap interval (the four samples resampled each on its own).

An end-to-end learner is any learned family with files of the play's skill that is not a play;
each of its runs, and the family pooled, is paired with each play on the same evaluation
episodes (difference, bootstrap interval, exact McNemar: ``benchmark.reports.comparisons``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from baselines.family import Family
from baselines.registry import families
from benchmark.core.atomic import csv_text
from benchmark.core.errors import BadInput
from benchmark.core.paths import results_dir, split_run_name
from benchmark.core.stats import product_difference_interval, wilson_interval
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import compare, sides
from benchmark.reports.markdown import md_header, sections
from benchmark.reports.tables import fmt, fmt_significant
from benchmark.sim.params import TABLE_PROFILES

STAGES = ("go-to-ball", "turn", "shoot")  # a play's stages, as its records name them
HEADER = [
    "profile",
    "play",
    "episodes",
    "successes",
    "success_rate",
    "ci95_low",
    "ci95_high",
    "mean_time_s",
    *(f"failed_in_{s.replace('-', '_')}" for s in STAGES),
    "returned_episodes",
    "mean_returns",
    "parts",
    *(f"part_rate_{i}" for i in (1, 2, 3)),
    "product",
    "difference",
    "difference_ci95_low",
    "difference_ci95_high",
]
E2E_HEADER = [
    "profile",
    "end_to_end",
    "play",
    "pairs",
    "end_to_end_rate",
    "play_rate",
    "difference",
    "ci95_low",
    "ci95_high",
    "only_end_to_end",
    "only_play",
    "mcnemar_p",
    "run_pairs_differ",
]


def plays() -> list[Family]:
    return [f for f in families() if f.composition]


def _protocol_file(record: Record, path: Path) -> pd.DataFrame | None:
    df = record.episodes(path)
    return None if record.problem(path) else df


def play_rows(record: Record, profile: str) -> list[dict]:
    """One row per play cell with a protocol file on ``profile`` (``HEADER``)."""
    rows = []
    for fam in plays():
        skill = fam.skills[0]
        for seed, path in record.cell_files(skill, fam.name, profile):
            df = _protocol_file(record, path)
            if df is None:
                continue
            rows.append(_play_row(record, profile, fam, seed, path.stem, df))
    return rows


def part_files(
    record: Record, profile: str, fam: Family, seed: int | None
) -> tuple[dict[str, str], list[pd.DataFrame]]:
    """Its primitives (skill -> cell) and their per-episode files (none if one is missing)."""
    try:
        # the committed record's choice: a short run's play-best plays it too (make_controller)
        parts = dict(fam.composition.parts(seed, results_dir()))
    except BadInput:
        return {}, []
    found = []
    for skill, cell in parts.items():
        path = record.root / "episodes" / profile / skill / f"{cell}.csv"
        df = _protocol_file(record, path) if record.has(path) else None
        if df is None:
            return parts, []
        found.append(df)
    return parts, found


def _play_row(
    record: Record, profile: str, fam: Family, seed: int | None, name: str, df: pd.DataFrame
) -> dict:
    success = df["success"].to_numpy(bool)
    n, k = len(df), int(success.sum())
    low, high = wilson_interval(k, n)
    failed = df.loc[~success, "stage"].value_counts() if "stage" in df else pd.Series(dtype=int)
    returns = df["returns"].to_numpy(int) if "returns" in df else np.zeros(n, int)
    row = {
        "profile": profile,
        "play": name,
        "episodes": n,
        "successes": k,
        "success_rate": k / n,
        "ci95_low": low,
        "ci95_high": high,
        "mean_time_s": float(df.loc[success, "time_s"].mean()) if k else math.nan,
        **{f"failed_in_{s.replace('-', '_')}": int(failed.get(s, 0)) for s in STAGES},
        "returned_episodes": int((returns > 0).sum()),
        "mean_returns": float(returns.mean()),
        "parts": "",
        **{f"part_rate_{i}": math.nan for i in (1, 2, 3)},
        "product": math.nan,
        "difference": math.nan,
        "difference_ci95_low": math.nan,
        "difference_ci95_high": math.nan,
    }
    parts, files = part_files(record, profile, fam, seed)
    if files:
        rates = [float(f["success"].mean()) for f in files]
        product = float(np.prod(rates))
        d_low, d_high = product_difference_interval(
            success, [f["success"].to_numpy(bool) for f in files]
        )
        row.update(
            parts=" · ".join(f"{s}: {c}" for s, c in parts.items()),
            **{f"part_rate_{i}": r for i, r in enumerate(rates, 1)},
            product=product,
            difference=k / n - product,
            difference_ci95_low=d_low,
            difference_ci95_high=d_high,
        )
    return row


def end_to_end_rows(record: Record, profile: str) -> list[dict]:
    """Each end-to-end learner's runs (and the family pooled) paired with each play."""
    play_names = {f.name for f in plays()}
    rows = []
    for skill in sorted({f.skills[0] for f in plays()}):
        found = sides(record, skill, profile)
        is_play = lambda s: split_run_name(s.name.removesuffix(" (pooled)"))[0] in play_names  # noqa: E731
        learned = [s for s in found if not is_play(s) and ("-seed" in s.name or s.pooled)]
        for e2e in learned:
            for play in (s for s in found if is_play(s) and not s.pooled):
                c = compare(e2e, play)
                rows.append(
                    {
                        "profile": profile,
                        "end_to_end": e2e.name,
                        "play": play.name,
                        "pairs": c["pairs"],
                        "end_to_end_rate": c["a_rate"],
                        "play_rate": c["b_rate"],
                        "difference": c["difference"],
                        "ci95_low": c["ci95_low"],
                        "ci95_high": c["ci95_high"],
                        "only_end_to_end": c["only_a"],
                        "only_play": c["only_b"],
                        "mcnemar_p": c["mcnemar_p"],
                        "run_pairs_differ": c["run_pairs_differ"],
                    }
                )
    return rows


def _cell(v: object, h: str) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, bool | int | np.integer):
        return str(int(v))
    return fmt_significant(v) if h == "mcnemar_p" else fmt(v)


def composition_tables(record: Record) -> tuple[str, str] | None:
    """(csv, markdown) of ``results/composition``: the plays, then end to end against them;
    None while no play has a per-episode file."""
    rows = [r for p in TABLE_PROFILES for r in play_rows(record, p)]
    if not rows:
        return None
    e2e = [r for p in TABLE_PROFILES for r in end_to_end_rows(record, p)]
    out = csv_text(HEADER, ([_cell(r[h], h) for h in HEADER] for r in rows))
    if e2e:
        out += "\n" + csv_text(E2E_HEADER, ([_cell(r[h], h) for h in E2E_HEADER] for r in e2e))
    md = [
        "# Primitive skills composed into a play",
        "",
        "`attack` (`SSL/Attack-v0`): fetch a resting ball anywhere on the field and score past "
        "shoot-goalie's static goalie, 30 s. A play composes the three primitives "
        "(`baselines/plays`): go-to-ball until the ball is held, turn-and-shoot's controller "
        "turning toward the goal with its kick withheld, then shoot-goalie's controller, back to "
        "go-to-ball whenever the ball is lost. 500 evaluation episodes a cell. *Failed in*: the "
        "stage of the last decision of a failed episode. *Back*: episodes in which the play went "
        "back to go-to-ball at least once (mean returns an episode). *Product*: the product of "
        "its primitives' success rates on their own skills (same profile), what independent "
        "hand-overs would give; *difference* = the play's rate minus it, with a 95 % bootstrap "
        "interval (the play's and each primitive's episodes resampled each on its own).",
    ]
    for profile, shown in sections(rows, "profile", TABLE_PROFILES):
        md += _profile_section(profile, shown)
    md += ["", "## End to end against the plays", "", *_end_to_end_section(e2e)]
    return out, "\n".join(md) + "\n"


PLAY_COLUMNS = [
    "play",
    "success [95 %]",
    "time s",
    "failed in go-to-ball / turn / shoot",
    "back (mean)",
    "primitives' rates",
    "product",
    "difference [95 %]",
]


def _profile_section(profile: str, shown: list[dict]) -> list[str]:
    """One profile's plays: a row each, then what their primitives are."""
    md = ["", f"## {profile}", "", *md_header(PLAY_COLUMNS), *map(_play_md, shown)]
    chosen = sorted({r["parts"] for r in shown if r["play"] == "play-best" and r["parts"]})
    return md + [
        "",
        "play-FAMILY-seedK's primitives are FAMILY-seedK's, play-handcoded's the hand-coded "
        "ones" + (f"; play-best's (chosen on validation seeds): {chosen[0]}." if chosen else "."),
    ]


def _play_md(r: dict) -> str:
    unknown = math.isnan(r["product"])  # a primitive without a file: no product to compare
    rates = "—" if unknown else " · ".join(f"{r[f'part_rate_{i}']:.3f}" for i in (1, 2, 3))
    diff = (
        "—"
        if unknown
        else f"{r['difference']:+.3f} [{r['difference_ci95_low']:+.3f}, "
        f"{r['difference_ci95_high']:+.3f}]"
    )
    product = "—" if unknown else f"{r['product']:.3f}"
    time = "—" if math.isnan(r["mean_time_s"]) else f"{r['mean_time_s']:.2f}"
    return (
        f"| {r['play']} | {r['success_rate']:.3f} [{r['ci95_low']:.3f}, "
        f"{r['ci95_high']:.3f}] | {time} | {r['failed_in_go_to_ball']} / "
        f"{r['failed_in_turn']} / {r['failed_in_shoot']} | {r['returned_episodes']} "
        f"({r['mean_returns']:.2f}) | {rates} | {product} | {diff} |"
    )


E2E_COLUMNS = [
    "profile",
    "end to end",
    "play",
    "E2E rate",
    "play rate",
    "difference [95 %]",
    "only E2E / only play",
    "McNemar p",
]


def _end_to_end_section(e2e: list[dict]) -> list[str]:
    if not e2e:
        return [
            "No end-to-end learner has per-episode files of `attack` yet (issue 30, item 3: "
            "TD3 trained on `attack` from `play-handcoded`'s demonstrations)."
        ]
    md = [
        "Each run (and the family pooled) paired with each play on the same episodes; exact "
        "McNemar.",
        "",
        *md_header(E2E_COLUMNS),
    ]
    for r in e2e:
        md.append(
            f"| {r['profile']} | {r['end_to_end']} | {r['play']} | {r['end_to_end_rate']:.3f}"
            f" | {r['play_rate']:.3f} | {r['difference']:+.3f} [{r['ci95_low']:+.3f}, "
            f"{r['ci95_high']:+.3f}] | {r['only_end_to_end']} / {r['only_play']} | "
            + (
                f"{r['run_pairs_differ']} run pairs differ |"
                if r["run_pairs_differ"]
                else f"{fmt_significant(r['mcnemar_p'])} |"
            )
        )
    return md
