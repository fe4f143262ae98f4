"""Tables II and III, computed from the per-episode CSV files only.

A cell whose controller family has no per-episode file yet says so; no number is ever filled
in by hand. Learned families have one file per training seed: each seed gets its own row and
an ``all seeds`` row gives the mean and the range across seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.io import csv_text, write_text_atomic
from benchmark.paths import RESULTS_DIR
from benchmark.stats import intervals_overlap, mean_std, wilson_interval

PROFILE = "default"  # SPEC §6: Tables II and III are on the default profile
FAMILIES = (("hand-coded", None), ("trained", "ddpg"), ("CMA-ES", "cmaes"))


@dataclass(frozen=True)
class Row:
    label: str
    skill: str
    handcoded: str  # the hand-coded controller of this row
    paper_success: dict[str, float]
    paper_time: dict[str, tuple[float, float]] | None  # None: not in the paper's Table III


ROWS = (
    Row(
        "go-to-ball",
        "go-to-ball",
        "handcoded",
        {"hand-coded": 1.0, "trained": 0.999, "CMA-ES": 0.02},
        {"hand-coded": (1.46, 0.47), "trained": (2.11, 1.19)},
    ),
    Row(
        "turn-and-shoot",
        "turn-and-shoot",
        "handcoded",
        {"hand-coded": 0.71, "trained": 0.878, "CMA-ES": 0.186},
        {"hand-coded": (2.11, 0.99), "trained": (2.35, 2.01)},
    ),
    Row(
        "turn-and-shoot (fine-tuned)",
        "turn-and-shoot",
        "handcoded-tuned",
        {"hand-coded": 0.948, "trained": 0.878, "CMA-ES": 0.186},
        None,
    ),
    Row(
        "shoot-goalie",
        "shoot-goalie",
        "handcoded",
        {"hand-coded": 0.978, "trained": 0.99, "CMA-ES": 1.0},
        {"hand-coded": (1.59, 0.36), "trained": (1.56, 0.76)},
    ),
)
TIME_FAMILIES = ("hand-coded", "trained")  # the paper's Table III


def read_episodes(path: Path) -> pd.DataFrame:
    df = pd.read_csv(path)
    missing = {"success", "time_s"} - set(df.columns)
    if missing:
        raise ValueError(f"{path}: not a per-episode file (missing {', '.join(sorted(missing))})")
    df["success"] = df["success"].astype(str).str.lower().map({"true": True, "false": False})
    if df["success"].isna().any():
        raise ValueError(f"{path}: success must be True or False")
    return df


def cell_files(
    root: Path, skill: str, controller: str, profile: str = PROFILE
) -> list[tuple[int | None, Path]]:
    """(training seed or None, file) of a controller's per-episode records, seeds ascending."""
    folder = root / "episodes" / profile / skill
    plain = folder / f"{controller}.csv"
    if plain.is_file():
        return [(None, plain)]
    seeded = []
    for p in folder.glob(f"{controller}-seed*.csv"):
        suffix = p.stem[len(controller) + len("-seed") :]
        if suffix.isdigit():
            seeded.append((int(suffix), p))
    return sorted(seeded)


def _fmt(x: float, digits: int = 4) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def _controller_of(row: Row, family_controller: str | None) -> str:
    return row.handcoded if family_controller is None else family_controller


def _csv(header: list[str], rows: list[dict]) -> str:
    return csv_text(header, ([r.get(h, "") for h in header] for r in rows))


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
    "paper_mean_s",
    "paper_std_s",
    "status",
]


def success_table(
    root: Path, profile: str, paper: dict[tuple[str, str], str], title: str, note: str
) -> tuple[str, str]:
    """Success rates with 95 % Wilson intervals beside the paper's: (csv, markdown).

    ``paper`` maps (row label, family) to the paper's value as text ("" where it has none).
    """
    rows, md_cells = [], {}
    for row in ROWS:
        for family, fam_ctrl in FAMILIES:
            ctrl = _controller_of(row, fam_ctrl)
            ref = paper.get((row.label, family), "")
            ref_txt = f"paper {ref}" if ref else "not in the paper"
            base = {
                "row": row.label,
                "skill": row.skill,
                "family": family,
                "controller": ctrl,
                "paper": ref,
            }
            files = cell_files(root, row.skill, ctrl, profile)
            if not files:
                rows.append({**base, "status": "not available: no per-episode file"})
                md_cells[row.label, family] = f"not yet available ({ref_txt})"
                continue
            rates = []
            for seed, path in files:
                df = read_episodes(path)
                n, k = len(df), int(df["success"].sum())
                lo, hi = wilson_interval(k, n)
                rates.append(k / n)
                rows.append(
                    {
                        **base,
                        "training_seed": "" if seed is None else seed,
                        "episodes": n,
                        "successes": k,
                        "success_rate": _fmt(k / n),
                        "ci95_low": _fmt(lo),
                        "ci95_high": _fmt(hi),
                        "status": "measured",
                    }
                )
                md_cells[row.label, family] = f"{k / n:.3f} [{lo:.3f}, {hi:.3f}] ({ref_txt})"
            if files[0][0] is not None:
                mean = float(np.mean(rates))
                rows.append(
                    {
                        **base,
                        "training_seed": "all seeds",
                        "success_rate": _fmt(mean),
                        "ci95_low": _fmt(min(rates)),
                        "ci95_high": _fmt(max(rates)),
                        "status": f"mean over {len(rates)} seeds; ci columns give the range",
                    }
                )
                md_cells[row.label, family] = (
                    f"{mean:.3f} over {len(rates)} seeds ({min(rates):.3f}–{max(rates):.3f}) "
                    f"({ref_txt})"
                )
    md = [
        f"# {title}",
        "",
        note,
        "",
        "| skill | " + " | ".join(f for f, _ in FAMILIES) + " |",
        "|---|" + "---|" * len(FAMILIES),
    ]
    for row in ROWS:
        cells = " | ".join(md_cells[row.label, f] for f, _ in FAMILIES)
        md.append(f"| {row.label} | {cells} |")
    return _csv(SUCCESS_HEADER, rows), "\n".join(md) + "\n"


def tuning_gain(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    """Whether fine-tuning moved turn-and-shoot beyond the first guess's 95 % interval."""
    cells = []
    for ctrl in ("handcoded", "handcoded-tuned"):
        files = cell_files(root, "turn-and-shoot", ctrl, profile)
        if not files:
            return ""
        df = read_episodes(files[0][1])
        cells.append(wilson_interval(int(df["success"].sum()), len(df)))
    verdict = "overlap" if intervals_overlap(*cells) else "are apart"
    return (
        f"Fine-tuned vs first-guess turn-and-shoot: the 95 % intervals {verdict} "
        f"([{cells[1][0]:.3f}, {cells[1][1]:.3f}] vs [{cells[0][0]:.3f}, {cells[0][1]:.3f}])."
    )


def table2(root: Path = RESULTS_DIR, profile: str = PROFILE) -> tuple[str, str]:
    """The paper's Table II: success rate per skill and family on the default profile."""
    paper = {(r.label, f): str(v) for r in ROWS for f, v in r.paper_success.items()}
    csv_out, md = success_table(
        root,
        profile,
        paper,
        "Table II: success rate (default profile)",
        "Our rate with its 95 % Wilson interval [low, high], the paper's value in parentheses.",
    )
    gain = tuning_gain(root, profile)
    return csv_out, md + (f"\n{gain}\n" if gain else "")


# Paper §IV-C: the trained policies on real robots (successes, runs).
PAPER_REAL_ROBOT = {"go-to-ball": (6, 7), "turn-and-shoot": (33, 36), "shoot-goalie": (11, 12)}


def table_reality_gap(root: Path = RESULTS_DIR) -> tuple[str, str]:
    """The §IV-C stand-in: every family on the reality-gap profile, beside the paper's
    real-robot runs of its trained policies."""
    paper = {
        (r.label, "trained"): f"{PAPER_REAL_ROBOT[r.skill][0]}/{PAPER_REAL_ROBOT[r.skill][1]}"
        f" = {PAPER_REAL_ROBOT[r.skill][0] / PAPER_REAL_ROBOT[r.skill][1]:.3f} on real robots"
        for r in ROWS
        if r.label == r.skill
    }
    return success_table(
        root,
        "reality-gap",
        paper,
        "Reality gap: success rate on the reality-gap profile",
        "The stand-in for the paper's real-robot runs (§IV-C); no policy is trained or tuned on "
        "this profile. 95 % Wilson intervals [low, high]; the paper's real-robot result of its "
        "trained policies in parentheses.",
    )


def table3(root: Path = RESULTS_DIR, profile: str = PROFILE) -> tuple[str, str]:
    """Time to success, mean and sample std over successful episodes: (csv, markdown)."""
    rows, md_cells = [], {}
    for row in ROWS:
        for family, fam_ctrl in FAMILIES:
            if family not in TIME_FAMILIES:
                continue
            ctrl = _controller_of(row, fam_ctrl)
            pm, ps = row.paper_time[family] if row.paper_time else ("", "")
            paper_txt = f"paper {pm} ± {ps}" if row.paper_time else "not in the paper"
            base = {
                "row": row.label,
                "skill": row.skill,
                "family": family,
                "controller": ctrl,
                "paper_mean_s": pm,
                "paper_std_s": ps,
            }
            files = cell_files(root, row.skill, ctrl, profile)
            if not files:
                rows.append({**base, "status": "not available: no per-episode file"})
                md_cells[row.label, family] = f"not yet available ({paper_txt})"
                continue
            means = []
            for seed, path in files:
                df = read_episodes(path)
                times = df.loc[df["success"], "time_s"].to_numpy()
                mean, std = mean_std(times)
                means.append(mean)
                rows.append(
                    {
                        **base,
                        "training_seed": "" if seed is None else seed,
                        "successes": len(times),
                        "time_mean_s": _fmt(mean, 3),
                        "time_std_s": _fmt(std, 3),
                        "status": "measured",
                    }
                )
                md_cells[row.label, family] = f"{mean:.2f} ± {std:.2f} ({paper_txt})"
            if files[0][0] is not None:
                rows.append(
                    {
                        **base,
                        "training_seed": "all seeds",
                        "time_mean_s": _fmt(float(np.nanmean(means)), 3),
                        "status": f"mean over {len(means)} seeds",
                    }
                )
                md_cells[row.label, family] = (
                    f"{np.nanmean(means):.2f} over {len(means)} seeds ({paper_txt})"
                )
    md = [
        "# Table III: time to success in s (default profile)",
        "",
        "Mean ± sample standard deviation over the successful episodes; the paper's beside.",
        "",
        "| skill | " + " | ".join(TIME_FAMILIES) + " |",
        "|---|" + "---|" * len(TIME_FAMILIES),
    ]
    for row in ROWS:
        cells = " | ".join(md_cells[row.label, f] for f in TIME_FAMILIES)
        md.append(f"| {row.label} | {cells} |")
    return _csv(TIME_HEADER, rows), "\n".join(md) + "\n"


def build_tables(root: Path = RESULTS_DIR) -> dict[Path, str]:
    """Every table file's path and content."""
    t2_csv, t2_md = table2(root)
    t3_csv, t3_md = table3(root)
    rg_csv, rg_md = table_reality_gap(root)
    return {
        root / "table2_success.csv": t2_csv,
        root / "table2_success.md": t2_md,
        root / "table3_time.csv": t3_csv,
        root / "table3_time.md": t3_md,
        root / "table_reality_gap.csv": rg_csv,
        root / "table_reality_gap.md": rg_md,
    }


def write_tables(root: Path = RESULTS_DIR) -> list[Path]:
    tables = build_tables(root)
    for path, text in tables.items():
        write_text_atomic(path, text)
    return list(tables)


def stale_tables(root: Path = RESULTS_DIR) -> list[Path]:
    """The committed table files that differ from what the per-episode files give."""
    return [p for p, text in build_tables(root).items() if not p.is_file() or p.read_text() != text]
