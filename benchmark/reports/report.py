"""The result tables, computed from the per-episode files only: Tables II and III and the
reality-gap table (one builder, ``benchmark.reports.tables``), and each learned family's Table I.

A cell whose controller has no per-episode file yet says so; no number is ever filled in by
hand. Learned families have one file per training seed: each seed gets its own row and an
``all seeds`` row gives the mean and the range across seeds.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from baselines.registry import families
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.config import field_docs
from benchmark.core.paper import TABLE1 as PAPER_TABLE1
from benchmark.protocol.record import Record
from benchmark.reports.aggregate import aggregate_tables
from benchmark.reports.cards import cards
from benchmark.reports.claims import claims_table
from benchmark.reports.comparisons import comparisons_tables
from benchmark.reports.compute import compute_tables
from benchmark.reports.markdown import md_header
from benchmark.reports.notes import (
    PROFILE,
    family_notes,
    first_guess_note,
    reality_gap_note,
    times_note,
    tuning_gain,
)
from benchmark.reports.presentation import shown
from benchmark.reports.summary import summary_table
from benchmark.reports.tables import (
    Column,
    Row,
    build_table,
    success_measure,
    table_columns,
    time_measure,
)
from benchmark.reports.transfer import transfer_tables
from benchmark.skills import SKILLS

__all__ = ["PROFILE", "paper_tables", "table1", "write_table1"]


def _paper_success(row: Row, col: Column) -> str:
    value = row.paper.success.get(shown(col.family).paper_column)
    return "" if value is None else str(value)


def _paper_time(row: Row, col: Column) -> tuple[float, float] | None:
    return row.paper.time_s.get(shown(col.family).paper_column)


def _real_robot(row: Row, col: Column) -> str:
    runs = SKILLS[row.skill].real_robot
    if shown(col.family).paper_column != "trained" or runs is None:
        return ""
    k, n = runs
    return f"{k}/{n} = {k / n:.3f} on real robots"


def table2(record: Record, profile: str = PROFILE) -> tuple[str, str]:
    """The paper's Table II: success rate per skill and family on the default profile."""
    return build_table(
        record,
        profile,
        success_measure(_paper_success),
        table_columns(),
        "Table II: success rate (default profile)",
        [
            "Our rate with its 95 % Wilson interval [low, high] over n evaluation episodes, the "
            "paper's value in parentheses. A learned family's entry is its mean over training "
            "seeds with a 95 % stratified bootstrap interval over seeds and episodes (Agarwal "
            "et al., NeurIPS 2021), then the seeds' range; with a handful of seeds that interval "
            "is wide (it resamples the runs), and more seeds are one sweep plan away; its "
            "bounds carry a Monte Carlo error of up to about 0.015 where the runs disagree "
            "(1,000 resamples: docs/protocol.md). Paired tests "
            "between controllers: `comparisons.md`; the paper's claims: `claims.md`. The "
            "fine-tuned row's learned columns repeat the turn-and-shoot runs, as the paper's "
            "table does.",
            tuning_gain(record, profile),
            first_guess_note(record, profile),
            *family_notes(record, profile),
        ],
    )


def table_reality_gap(record: Record) -> tuple[str, str]:
    """The §IV-C stand-in: every family on the reality-gap profile, beside the paper's
    real-robot runs of its trained policies."""
    return build_table(
        record,
        "reality-gap",
        success_measure(_real_robot),
        table_columns(),
        "Reality gap: success rate on the reality-gap profile",
        [
            "The stand-in for the paper's real-robot runs (§IV-C); no policy is trained or "
            "tuned on this profile. 95 % Wilson intervals [low, high] over n episodes; the "
            "paper's real-robot result of its trained policies in parentheses.",
            reality_gap_note(record),
        ],
    )


def table3(record: Record, profile: str = PROFILE) -> tuple[str, str]:
    """Time to success, mean and sample std over successful episodes: (csv, markdown)."""
    return build_table(
        record,
        profile,
        time_measure(_paper_time),
        table_columns(time=True),
        "Table III: time to success in s (default profile)",
        [
            "Mean ± sample standard deviation over the successful episodes of the 500, the "
            "paper's beside. A learned family's time is its runs': the mean over its seeds of "
            "each seed's mean time to success (a seed without a success left out), with a 95 % "
            "stratified bootstrap interval over those seeds and their successful episodes, "
            "and each seed's own mean ± std and n. The fine-tuned row's learned columns repeat "
            "the turn-and-shoot runs.",
            times_note(record, profile),
        ],
    )


def paper_tables(record: Record) -> dict[Path, str]:
    """The paper's tables and what the record adds to them (comparisons, transfer, claims,
    compute, the aggregate, the model cards): each file's path and content. The studies
    beyond them write their own (``benchmark.studies.steps``)."""
    root = record.root
    t2_csv, t2_md = table2(record)
    t3_csv, t3_md = table3(record)
    rg_csv, rg_md = table_reality_gap(record)
    cmp_csv, cmp_md = comparisons_tables(record, list(SKILLS))
    tr_csv, tr_md = transfer_tables(record)
    compute_csv, compute_md = compute_tables(record)
    aggregated = aggregate_tables(record)
    extra = {}
    if aggregated is not None:
        extra = {root / "aggregate.csv": aggregated[0], root / "aggregate.md": aggregated[1]}
    return {
        **extra,
        **cards(record),
        root / "compute.csv": compute_csv,
        root / "compute.md": compute_md,
        root / "transfer.csv": tr_csv,
        root / "transfer.md": tr_md,
        root / "comparisons.csv": cmp_csv,
        root / "comparisons.md": cmp_md,
        root / "claims.md": claims_table(record),
        root / "table2_success.csv": t2_csv,
        root / "table2_success.md": t2_md,
        root / "table2_summary.md": summary_table(record),
        root / "table3_time.csv": t3_csv,
        root / "table3_time.md": t3_md,
        root / "table_reality_gap.csv": rg_csv,
        root / "table_reality_gap.md": rg_md,
    }


# -- Table I: each learned family that declares one -------------------------------------------


def _table1_value(value: Any) -> str:
    if value is None:
        return "uniform"  # demo_fraction: no fixed share
    if isinstance(value, str):
        return value
    return f"{value:,}" if isinstance(value, int) else f"{value:g}"


def table1(config_cls: type, title: str, about: str) -> tuple[str, str]:
    """A family's configs per skill beside the paper's Table I: (csv, markdown)."""
    skills = [s for s in SKILLS if s in getattr(config_cls, "per_skill", SKILLS)]
    configs = {skill: config_cls(skill=skill).resolved() for skill in skills}
    docs = field_docs(config_cls)
    rows = []
    md = [
        f"# {title}",
        "",
        about,
        "",
        *md_header(["hyperparameter", *skills, "paper", "meaning"]),
    ]
    for f in dataclasses.fields(config_cls):
        if f.name in ("skill", "seed", "profile"):
            continue
        values = [getattr(configs[s], f.name) for s in skills]
        paper = PAPER_TABLE1.get(f.name, "")
        if isinstance(paper, dict):
            paper = " / ".join(paper.get(s, "—") for s in skills)  # — : a skill of ours
        rows.append(
            {
                "hyperparameter": f.name,
                **dict(zip(skills, values, strict=True)),
                "paper": paper,
                "meaning": docs.get(f.name, ""),
            }
        )
        shown = " | ".join(_table1_value(v) for v in values)
        md.append(f"| {f.name} | {shown} | {paper or 'not given'} | {docs.get(f.name, '')} |")
    header = ["hyperparameter", *skills, "paper", "meaning"]
    return csv_text(header, ([r.get(h, "") for h in header] for r in rows)), "\n".join(md) + "\n"


def write_table1(root: Path) -> list[Path]:
    paths = []
    for fam in families():
        if shown(fam).table1 is None:
            continue
        stem, title, about = shown(fam).table1
        csv_out, md = table1(fam.config, title, about)
        for path, text in (
            (root / f"{stem}.csv", csv_out),
            (root / f"{stem}.md", md),
        ):
            write_text_atomic(path, text)
            paths.append(path)
    return paths
