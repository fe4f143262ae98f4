"""Tables II and III, computed from the per-episode CSV files only.

A cell whose controller family has no per-episode file yet says so; no number is ever filled
in by hand. Learned families have one file per training seed: each seed gets its own row and
an ``all seeds`` row gives the mean and the range across seeds.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from baselines.ddpg.config import DdpgConfig
from baselines.td3.config import Td3Config
from benchmark.config import field_docs
from benchmark.errors import BadInput
from benchmark.io import csv_text, write_text_atomic
from benchmark.paths import RESULTS_DIR, TUNED_PARAMS_PATH
from benchmark.seeds import PROTOCOL_EPISODES, eval_seeds
from benchmark.skills import SKILLS
from benchmark.stats import intervals_overlap, mean_std, wilson_interval

PROFILE = "default"  # SPEC §6: Tables II and III are on the default profile
TD3_LABEL = "TD3 (not in the paper)"
FAMILIES = (
    ("hand-coded", None),
    ("trained", "ddpg"),
    ("CMA-ES", "cmaes"),
    (TD3_LABEL, "td3"),
)


@dataclass(frozen=True)
class Row:
    label: str
    skill: str
    handcoded: str  # the hand-coded controller of this row
    paper_handcoded: float | None  # the paper's hand-coded success rate of this row
    paper_handcoded_time: tuple[float, float] | None  # None: not in the paper's Table III


ROWS = (
    Row("go-to-ball", "go-to-ball", "handcoded", 1.0, (1.46, 0.47)),
    Row("turn-and-shoot", "turn-and-shoot", "handcoded", 0.71, (2.11, 0.99)),
    Row("turn-and-shoot (fine-tuned)", "turn-and-shoot", "handcoded-tuned", 0.948, None),
    Row("shoot-goalie", "shoot-goalie", "handcoded", 0.978, (1.59, 0.36)),
)
# The learned families' values belong to the (skill, family): the fine-tuned row shows the same
# learned policies as the turn-and-shoot row, as the paper's Table II repeats 0.878 and 0.186.
PAPER_LEARNED_SUCCESS = {
    ("go-to-ball", "trained"): 0.999,
    ("go-to-ball", "CMA-ES"): 0.02,
    ("turn-and-shoot", "trained"): 0.878,
    ("turn-and-shoot", "CMA-ES"): 0.186,
    ("shoot-goalie", "trained"): 0.99,
    ("shoot-goalie", "CMA-ES"): 1.0,
}
PAPER_LEARNED_TIME = {
    ("go-to-ball", "trained"): (2.11, 1.19),
    ("turn-and-shoot", "trained"): (2.35, 2.01),
    ("shoot-goalie", "trained"): (1.56, 0.76),
}
TIME_FAMILIES = ("hand-coded", "trained", TD3_LABEL)  # the paper's Table III, and ours


def paper_success(row: Row, family: str) -> float | None:
    if family == "hand-coded":
        return row.paper_handcoded
    return PAPER_LEARNED_SUCCESS.get((row.skill, family))


def paper_time(row: Row, family: str) -> tuple[float, float] | None:
    if family == "hand-coded":
        return row.paper_handcoded_time
    return PAPER_LEARNED_TIME.get((row.skill, family))


def read_episodes(path: Path) -> pd.DataFrame:
    df = pd.read_csv(path)
    missing = {"success", "time_s"} - set(df.columns)
    if missing:
        raise BadInput(f"{path}: not a per-episode file (missing {', '.join(sorted(missing))})")
    df["success"] = df["success"].astype(str).str.lower().map({"true": True, "false": False})
    if df["success"].isna().any():
        raise BadInput(f"{path}: success must be True or False")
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


def protocol_problem(df: pd.DataFrame) -> str | None:
    """Why a per-episode file is not a run of the evaluation protocol (SPEC §6), or None."""
    if len(df) != PROTOCOL_EPISODES:
        return f"{len(df)} episodes, not the protocol's {PROTOCOL_EPISODES}"
    if "seed" not in df or df["seed"].tolist() != eval_seeds(PROTOCOL_EPISODES):
        return "not on the evaluation seeds"
    return None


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


def _status(problem: str | None) -> str:
    return "measured" if problem is None else f"NOT THE PROTOCOL: {problem}"


def _mark(problem: str | None) -> str:
    return "" if problem is None else f" **not the protocol: {problem}**"


def success_table(
    root: Path, profile: str, paper: dict[tuple[str, str], str], title: str, notes: list[str]
) -> tuple[str, str]:
    """Success rates with 95 % Wilson intervals beside the paper's: (csv, markdown).

    ``paper`` maps (row label, family) to the paper's value as text (absent where it has none).
    A learned family's cell gives the mean over its training seeds and their range; each seed's
    rate and interval follow in a table of their own.
    """
    rows, md_cells, per_seed = [], {}, []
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
            rates, sizes = [], []
            for seed, path in files:
                df = read_episodes(path)
                problem = protocol_problem(df)
                n, k = len(df), int(df["success"].sum())
                lo, hi = wilson_interval(k, n)
                rates.append(k / n)
                sizes.append(n)
                rows.append(
                    {
                        **base,
                        "training_seed": "" if seed is None else seed,
                        "episodes": n,
                        "successes": k,
                        "success_rate": _fmt(k / n),
                        "ci95_low": _fmt(lo),
                        "ci95_high": _fmt(hi),
                        "status": _status(problem),
                    }
                )
                text = f"{k / n:.3f} [{lo:.3f}, {hi:.3f}], n = {n}{_mark(problem)}"
                if seed is None:
                    md_cells[row.label, family] = f"{text} ({ref_txt})"
                elif row.label == row.skill:  # the fine-tuned row repeats the same runs
                    per_seed.append(f"| {row.skill} | {family} | {seed} | {text} |")
            if files[0][0] is not None:
                mean = float(np.mean(rates))
                rows.append(
                    {
                        **base,
                        "training_seed": "all seeds",
                        "episodes": sum(sizes),
                        "success_rate": _fmt(mean),
                        "seeds_min": _fmt(min(rates)),
                        "seeds_max": _fmt(max(rates)),
                        "status": f"mean over {len(rates)} training seeds",
                    }
                )
                md_cells[row.label, family] = (
                    f"{mean:.3f} over {len(rates)} seeds (range {min(rates):.3f}–"
                    f"{max(rates):.3f}; n = {min(sizes)} each) ({ref_txt})"
                )
    md = [
        f"# {title}",
        "",
        "| skill | " + " | ".join(f for f, _ in FAMILIES) + " |",
        "|---|" + "---|" * len(FAMILIES),
    ]
    for row in ROWS:
        cells = " | ".join(md_cells[row.label, f] for f, _ in FAMILIES)
        md.append(f"| {row.label} | {cells} |")
    if per_seed:
        md += [
            "",
            "Per training seed (95 % Wilson intervals):",
            "",
            "| skill | family | training seed | success rate |",
            "|---|---|---|---|",
            *per_seed,
        ]
    md += ["", *(f"{note}\n" for note in notes if note)]
    return _csv(SUCCESS_HEADER, rows), "\n".join(md).rstrip() + "\n"


def _protocol_cell(root: Path, skill: str, controller: str, profile: str) -> pd.DataFrame | None:
    files = cell_files(root, skill, controller, profile)
    if len(files) != 1 or files[0][0] is not None:
        return None
    return read_episodes(files[0][1])


def tuning_gain(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    """Whether fine-tuning moved turn-and-shoot beyond the first guess's 95 % interval."""
    cells = []
    for ctrl in ("handcoded", "handcoded-tuned"):
        df = _protocol_cell(root, "turn-and-shoot", ctrl, profile)
        if df is None:
            return ""
        cells.append(wilson_interval(int(df["success"].sum()), len(df)))
    verdict = "overlap" if intervals_overlap(*cells) else "are apart"
    return (
        f"Fine-tuned vs first-guess turn-and-shoot: the 95 % intervals {verdict} "
        f"([{cells[1][0]:.3f}, {cells[1][1]:.3f}] vs [{cells[0][0]:.3f}, {cells[0][1]:.3f}])."
    )


def first_guess_note(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    """Why our first-guess turn-and-shoot is far above the paper's 0.71."""
    df = _protocol_cell(root, "turn-and-shoot", "handcoded", profile)
    if df is None:
        return ""
    return (
        f"Our first-guess turn-and-shoot scores {df['success'].mean():.3f} where the paper's "
        "scores 0.71: its proportional turn slows below 0.5 rad/s inside the post window, so "
        "the 33 ms latency and kicking while turning cost less than the window's half-angle, "
        "and its 5 rad/s cap stays under the ~7.3 rad/s a full-strength dribbler holds. The "
        "paper does not publish its hand-coded skill; we did not weaken ours to match."
    )


def cmaes_note(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    """Where our CMA-ES differs from the paper's (0.02, 0.186, 1.0), from the episode files."""
    parts = []
    for skill, why in (
        (
            "go-to-ball",
            "a linear map of the robot-frame ball position already steers at the ball and "
            "turns the dribbler to it; a seed that stays low has settled in a local optimum",
        ),
        (
            "turn-and-shoot",
            "holding the ball until the time limit returns 0, more than nearly every kick "
            "(the kick reward is negative unless the shot is aimed inside the posts), so the "
            "search settles on never kicking",
        ),
        (
            "shoot-goalie",
            "every failure returns -1, so from x0 = 0 with sigma 0.1 the landscape is flat "
            "until a candidate happens to turn off the goalie and kick hard; a seed that "
            "never finds it drifts",
        ),
    ):
        files = cell_files(root, skill, "cmaes", profile)
        if not files or files[0][0] is None:
            continue
        rates, reasons = [], []
        for seed, path in files:
            df = read_episodes(path)
            rates.append(f"seed {seed} {df['success'].mean():.3f}")
            reasons.append(f"seed {seed} mostly {df['end_reason'].mode().iloc[0]}")
        parts.append(f"{skill}: {', '.join(rates)} ({'; '.join(reasons)}): {why}.")
    if not parts:
        return ""
    return (
        "CMA-ES against the paper's 0.02 / 0.186 / 1.0, same states, actions and rewards as "
        "DDPG, not tuned toward the paper: " + " ".join(parts)
    )


# The targets each learned family was trained for (its issue's), on every training seed:
# DDPG the paper's 0.999 / 0.878 / 0.99 within noise; TD3 past the paper on turn-and-shoot.
LEARNED_TARGETS = {
    "ddpg": {"go-to-ball": 0.99, "turn-and-shoot": 0.85, "shoot-goalie": 0.97},
    "td3": {"go-to-ball": 0.99, "turn-and-shoot": 0.90, "shoot-goalie": 0.97},
}


def learned_note(
    family: str, label: str, config_cls: type, root: Path = RESULTS_DIR, profile: str = PROFILE
) -> str:
    """Where a learned family's runs stand against their targets, from the episode files."""
    targets = LEARNED_TARGETS[family]
    parts, met, missed = [], [], []
    for skill in SKILLS:
        files = cell_files(root, skill, family, profile)
        if not files or files[0][0] is None:
            continue
        runs, rates = [], []
        for seed, path in files:
            df = read_episodes(path)
            rates.append(df["success"].mean())
            failures = df.loc[~df["success"].astype(bool), "end_reason"]
            why = f" (failures mostly {failures.mode().iloc[0]})" if len(failures) else ""
            runs.append(f"seed {seed} {rates[-1]:.3f}{why}")
        parts.append(f"{skill}: {', '.join(runs)}.")
        (met if min(rates) >= targets[skill] else missed).append(f"{skill} (>= {targets[skill]})")
    if not parts:
        return ""
    steps = [f"{config_cls(skill=s).resolved().total_steps:,}" for s in SKILLS]
    verdict = []
    if met:
        verdict.append(f"every seed reaches its target for {', '.join(met)}")
    if missed:
        verdict.append(f"not every seed does for {', '.join(missed)}")
    return (
        f"{label} after {' / '.join(steps)} training steps per run: "
        + " ".join(parts)
        + " "
        + "; ".join(verdict).capitalize()
        + "."
    )


def ddpg_note(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    label = "DDPG (the paper's: 0.999 / 0.878 / 0.99)"
    return learned_note("ddpg", label, DdpgConfig, root, profile)


def td3_note(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    return learned_note(
        "td3",
        "TD3 (ours: clipped double-Q, target smoothing, full-speed kicks; see "
        "ablation_turn_and_shoot.md)",
        Td3Config,
        root,
        profile,
    )


def table2(root: Path = RESULTS_DIR, profile: str = PROFILE) -> tuple[str, str]:
    """The paper's Table II: success rate per skill and family on the default profile."""
    paper = {
        (r.label, f): str(v)
        for r in ROWS
        for f, _ in FAMILIES
        if (v := paper_success(r, f)) is not None
    }
    return success_table(
        root,
        profile,
        paper,
        "Table II: success rate (default profile)",
        [
            "Our rate with its 95 % Wilson interval [low, high] over n evaluation episodes, the "
            "paper's value in parentheses. The fine-tuned row's learned columns repeat the "
            "turn-and-shoot runs, as the paper's table does.",
            tuning_gain(root, profile),
            first_guess_note(root, profile),
            ddpg_note(root, profile),
            cmaes_note(root, profile),
            td3_note(root, profile),
        ],
    )


# Paper §IV-C: the trained policies on real robots (successes, runs).
PAPER_REAL_ROBOT = {"go-to-ball": (6, 7), "turn-and-shoot": (33, 36), "shoot-goalie": (11, 12)}


def reality_gap_note(root: Path = RESULTS_DIR) -> str:
    """Why the fine-tuned turn-and-shoot collapses on the reality-gap profile."""
    df = _protocol_cell(root, "turn-and-shoot", "handcoded-tuned", "reality-gap")
    params = root / TUNED_PARAMS_PATH.relative_to(RESULTS_DIR)
    if df is None or not params.is_file():
        return ""
    cap = json.loads(params.read_text())["params"]["max_turn_radps"]
    lost = int((df["end_reason"] == "ball_lost").sum())
    return (
        f"The fine-tuned turn-and-shoot scores {df['success'].mean():.3f} here, {lost} of "
        f"{len(df)} episodes losing the ball: among the many sweep candidates that scored "
        f"every tuning episode, the shortest-time tie-break chose a {cap} rad/s turn cap, and "
        "the reality-gap dribbler (4 m/s²) holds the ball only up to about 6.5 rad/s "
        "(ω² × 0.0945 m ≤ 4 m/s²). Tuning on `default` overfits it."
    )


def table_reality_gap(root: Path = RESULTS_DIR) -> tuple[str, str]:
    """The §IV-C stand-in: every family on the reality-gap profile, beside the paper's
    real-robot runs of its trained policies."""
    paper = {}
    for r in ROWS:
        k, n = PAPER_REAL_ROBOT[r.skill]
        paper[r.label, "trained"] = f"{k}/{n} = {k / n:.3f} on real robots"
    return success_table(
        root,
        "reality-gap",
        paper,
        "Reality gap: success rate on the reality-gap profile",
        [
            "The stand-in for the paper's real-robot runs (§IV-C); no policy is trained or "
            "tuned on this profile. 95 % Wilson intervals [low, high] over n episodes; the "
            "paper's real-robot result of its trained policies in parentheses.",
            reality_gap_note(root),
        ],
    )


def times_note(root: Path = RESULTS_DIR, profile: str = PROFILE) -> str:
    """How our hand-coded times compare with the paper's, and the likely reason."""
    ratios = []
    for row in ROWS:
        df = _protocol_cell(root, row.skill, row.handcoded, profile)
        if df is None or row.paper_handcoded_time is None:
            continue
        ratios.append(df.loc[df["success"], "time_s"].mean() / row.paper_handcoded_time[0])
    if not ratios:
        return ""
    lo, hi = (1 - max(ratios)) * 100, (1 - min(ratios)) * 100
    return (
        f"Our hand-coded times are {lo:.0f}–{hi:.0f} % shorter than the paper's. The paper "
        "gives neither its robot's speed and acceleration limits nor its skills' gains; ours "
        "drive at SPEC §2's limits (2.5 m/s, 3 m/s², 10 rad/s) and kick at the full 6.5 m/s, "
        "and a shot's time includes its flight."
    )


def table3(root: Path = RESULTS_DIR, profile: str = PROFILE) -> tuple[str, str]:
    """Time to success, mean and sample std over successful episodes: (csv, markdown)."""
    rows, md_cells = [], {}
    for row in ROWS:
        for family, fam_ctrl in FAMILIES:
            if family not in TIME_FAMILIES:
                continue
            ctrl = _controller_of(row, fam_ctrl)
            ref = paper_time(row, family)
            pm, ps = ref if ref else ("", "")
            paper_txt = f"paper {pm} ± {ps}" if ref else "not in the paper"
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
                problem = protocol_problem(df)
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
                        "status": _status(problem),
                    }
                )
                shown = "no success" if not len(times) else f"{mean:.2f} ± {std:.2f}"
                md_cells[row.label, family] = f"{shown}{_mark(problem)} ({paper_txt})"
            if files[0][0] is not None:
                pooled = float(np.nanmean(means)) if not np.isnan(means).all() else math.nan
                rows.append(
                    {
                        **base,
                        "training_seed": "all seeds",
                        "time_mean_s": _fmt(pooled, 3),
                        "status": f"mean over {len(means)} training seeds",
                    }
                )
                with_success = int(np.sum(~np.isnan(means)))
                if math.isnan(pooled):
                    shown = f"no success over {len(means)} seeds"
                elif with_success < len(means):
                    shown = f"{pooled:.2f} ({with_success} of {len(means)} seeds succeeded)"
                else:
                    shown = f"{pooled:.2f} over {len(means)} seeds"
                md_cells[row.label, family] = f"{shown} ({paper_txt})"
    md = [
        "# Table III: time to success in s (default profile)",
        "",
        "| skill | " + " | ".join(TIME_FAMILIES) + " |",
        "|---|" + "---|" * len(TIME_FAMILIES),
    ]
    for row in ROWS:
        cells = " | ".join(md_cells[row.label, f] for f in TIME_FAMILIES)
        md.append(f"| {row.label} | {cells} |")
    notes = [
        "Mean ± sample standard deviation over the successful episodes of the 500, the "
        "paper's beside. The fine-tuned row's learned columns repeat the turn-and-shoot runs.",
        times_note(root, profile),
    ]
    md += ["", *(f"{n}\n" for n in notes if n)]
    return _csv(TIME_HEADER, rows), "\n".join(md).rstrip() + "\n"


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


def non_protocol_files(root: Path = RESULTS_DIR) -> list[tuple[Path, str]]:
    """Per-episode files under ``root`` that are not a run of the evaluation protocol."""
    out = []
    for path in sorted((root / "episodes").glob("*/*/*.csv")):
        problem = protocol_problem(read_episodes(path))
        if problem:
            out.append((path, problem))
    return out


# -- Table I ---------------------------------------------------------------------------------

PAPER_TABLE1 = {
    "critic_lr": "1e-3",
    "actor_lr": "1e-4",
    "buffer_size": {
        "go-to-ball": "1,000,000",
        "turn-and-shoot": "450,000",
        "shoot-goalie": "100,000",
    },
    "ou_theta": "0.15",
    "ou_mu": "0",
    "ou_sigma": {"go-to-ball": "0.3", "turn-and-shoot": "0.1", "shoot-goalie": "0.1"},
    "demonstrations": {"go-to-ball": "10,000", "turn-and-shoot": "10,000", "shoot-goalie": "0"},
}


def _table1_value(value: Any) -> str:
    if value is None:
        return "uniform"  # demo_fraction: no fixed share
    if isinstance(value, str):
        return value
    return f"{value:,}" if isinstance(value, int) else f"{value:g}"


TABLE1 = {
    "table1_hyperparameters": (
        DdpgConfig,
        "Table I: DDPG hyperparameters",
        "Our per-skill DDPG training configs (`baselines/ddpg/config.py`); the paper's Table I "
        "value where it gives one, else the value is ours (its reason in the last column).",
    ),
    "table1_td3_hyperparameters": (
        Td3Config,
        "Table I for TD3 (ours, not in the paper)",
        "Our per-skill TD3 training configs (`baselines/td3/config.py`): DDPG's trainer and "
        "Table I values, with TD3's options on (the reason for each in the last column).",
    ),
}


def table1(config_cls: type = DdpgConfig, title: str = "", about: str = "") -> tuple[str, str]:
    """A family's configs per skill beside the paper's Table I: (csv, markdown)."""
    configs = {skill: config_cls(skill=skill).resolved() for skill in SKILLS}
    docs = field_docs(config_cls)
    rows, md = (
        [],
        [
            f"# {title or TABLE1['table1_hyperparameters'][1]}",
            "",
            about or TABLE1["table1_hyperparameters"][2],
            "",
            "| hyperparameter | " + " | ".join(SKILLS) + " | paper | meaning |",
            "|---|" + "---|" * (len(SKILLS) + 2),
        ],
    )
    for f in dataclasses.fields(config_cls):
        if f.name in ("skill", "seed", "profile"):
            continue
        values = [getattr(configs[s], f.name) for s in SKILLS]
        paper = PAPER_TABLE1.get(f.name, "")
        if isinstance(paper, dict):
            paper = " / ".join(paper[s] for s in SKILLS)
        rows.append(
            {
                "hyperparameter": f.name,
                **dict(zip(SKILLS, values, strict=True)),
                "paper": paper,
                "meaning": docs.get(f.name, ""),
            }
        )
        shown = " | ".join(_table1_value(v) for v in values)
        md.append(f"| {f.name} | {shown} | {paper or 'not given'} | {docs.get(f.name, '')} |")
    header = ["hyperparameter", *SKILLS, "paper", "meaning"]
    return _csv(header, rows), "\n".join(md) + "\n"


def write_table1(root: Path = RESULTS_DIR) -> list[Path]:
    paths = []
    for stem, (config_cls, title, about) in TABLE1.items():
        csv_out, md = table1(config_cls, title, about)
        for path, text in ((root / f"{stem}.csv", csv_out), (root / f"{stem}.md", md)):
            write_text_atomic(path, text)
            paths.append(path)
    return paths
