"""Transfer to an unseen world: every controller on ``default`` beside ``reality-gap`` (the drop
with a paired interval: the same 500 seeds on both), and what breaks each one: the same
controllers with one reality-gap perturbation switched on at a time (``gap-vision``,
``gap-latency``, ``gap-ball``, ``gap-accel``, ``gap-dribbler``, ``gap-kick``, ``gap-loss``).

A controller here is a non-learned cell or a learned family's runs pooled, each run paired with
itself on the other profile. Computed from the per-episode files only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines.registry import families
from benchmark.core.atomic import csv_text, write_atomic
from benchmark.core.paths import split_run_name
from benchmark.core.stats import wilson_interval
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import Side, compare, sides
from benchmark.reports.markdown import interval_text, md_header, sections
from benchmark.reports.plotting import subplots
from benchmark.reports.presentation import shown
from benchmark.reports.tables import fmt, fmt_significant
from benchmark.sim.params import PERTURBATION_PROFILES
from benchmark.skills import SKILLS

# The transfer issue's targets (its text): a robust learned family no worse than its original
# by more than 0.02 on `default` (one-sided, ``_robust_verdict``) and with at most half the
# original's reality-gap drop, on every skill; the
# hand-coded turn-and-shoot tuned over randomised worlds >= 0.95 on `reality-gap`.
DEFAULT_TOLERANCE = 0.02
DROP_FRACTION = 0.5
REALITY_GAP_FLOORS = {("handcoded-robust", "turn-and-shoot"): 0.95}

HEADER = [
    "skill",
    "controller",
    "profile",
    "default_rate",
    "rate",
    "drop",
    "ci95_low",
    "ci95_high",
    "mcnemar_p",
    "default_time_s",
    "time_s",
]


def controllers(record: Record, skill: str, profile: str) -> dict[str, Side]:
    """Non-learned cells and learned families pooled (a family with one run: that run)."""
    found = sides(record, skill, profile)
    pooled = {s.name.removesuffix(" (pooled)") for s in found if s.pooled}
    out = {}
    for s in found:
        family, seed = split_run_name(s.name)
        if s.pooled:
            out[family] = s
        elif seed is None or family not in pooled:
            out[s.name if seed is None else family] = s
    return out


def _mean_time(side: Side) -> float:
    times = np.concatenate([r.loc[r["success"], "time_s"].to_numpy() for r in side.runs])
    return float(times.mean()) if times.size else float("nan")


def drops(record: Record, profiles: tuple[str, ...]) -> list[dict]:
    """Each controller's drop from ``default`` to each profile it has files for."""
    rows = []
    for skill in SKILLS:
        base = controllers(record, skill, "default")
        for profile in profiles:
            other = controllers(record, skill, profile)
            for name, side in base.items():
                if name not in other or len(other[name].runs) != len(side.runs):
                    continue
                c = compare(side, other[name], matched=True)
                rows.append(
                    {
                        "skill": skill,
                        "controller": name,
                        "profile": profile,
                        "default_rate": c["a_rate"],
                        "rate": c["b_rate"],
                        "drop": c["difference"],
                        "ci95_low": c["ci95_low"],
                        "ci95_high": c["ci95_high"],
                        "mcnemar_p": c["mcnemar_p"],
                        "default_time_s": _mean_time(side),
                        "time_s": _mean_time(other[name]),
                    }
                )
    return rows


def _time(t: float) -> str:
    return "—" if np.isnan(t) else f"{t:.2f}"


def _csv(rows: list[dict]) -> str:
    def cell(r: dict, h: str) -> str:
        v = r[h]
        if isinstance(v, str):
            return v
        return fmt_significant(v) if h == "mcnemar_p" else fmt(v)

    return csv_text(HEADER, ([cell(r, h) for h in HEADER] for r in rows))


def transfer_tables(record: Record) -> tuple[str, str]:
    """(csv, markdown): default beside reality-gap for every controller, and the paper's
    real-robot counts with their Wilson intervals."""
    rows = drops(record, ("reality-gap",))
    md = [
        "# Transfer: default beside reality-gap",
        "",
        "Each controller on the same 500 evaluation seeds on both profiles; drop = default "
        "minus reality-gap success, 95 % bootstrap interval over the paired episodes (a "
        "learned family: its runs pooled, each paired with itself), exact McNemar p; mean time "
        "to success on each profile. Nothing is trained or tuned on `reality-gap`.",
        "",
        *md_header(
            [
                "skill",
                "controller",
                "default",
                "reality-gap",
                "drop [95 %]",
                "McNemar p",
                "time s default → reality-gap",
            ]
        ),
    ]
    for r in rows:
        md.append(
            f"| {r['skill']} | {r['controller']} | {r['default_rate']:.3f} | {r['rate']:.3f} | "
            f"{r['drop']:+.3f} [{r['ci95_low']:+.3f}, {r['ci95_high']:+.3f}] | "
            f"{r['mcnemar_p']:.2g} | {_time(r['default_time_s'])} → {_time(r['time_s'])} |"
        )
    md += _robust_section(record, rows)
    md += [
        "",
        "The paper's trained policies on real robots (§IV-C), with 95 % Wilson intervals:",
        "",
        *md_header(["skill", "real robots", "95 %"]),
    ]
    for spec in SKILLS.values():
        if spec.real_robot:
            k, n = spec.real_robot
            lo, hi = wilson_interval(k, n)
            md.append(f"| {spec.name} | {k}/{n} = {k / n:.3f} | {interval_text(None, lo, hi, 2)} |")
    return _csv(rows), "\n".join(md) + "\n"


def _rate(run) -> float:
    return float(run["success"].mean())


def _robust_verdict(mine: dict, theirs: dict) -> str:
    """The two targets of a robust family against its original. "No worse" is one-sided: on
    `default` it may be better by any margin, and lose at most ``DEFAULT_TOLERANCE``. Two
    families that both never succeed on `default` have no rate to compare and none to drop
    from: "cannot separate", never "met"; nor has one that never succeeds a drop to judge."""
    difference = mine["default_rate"] - theirs["default_rate"]
    if mine["default_rate"] == 0 and theirs["default_rate"] == 0:
        default = drop = "cannot separate (both 0 on default)"
    else:
        # the bounds included (rates are counts / 500: no rounding may decide)
        default = "met" if difference >= -DEFAULT_TOLERANCE - 1e-9 else "NOT met"
        drop = "met" if mine["drop"] <= DROP_FRACTION * theirs["drop"] + 1e-9 else "NOT met"
        if mine["default_rate"] == 0:  # a family that never succeeds has nothing to lose
            drop = "cannot separate (0 on default: no rate to drop from)"
    return (
        f"default {difference:+.3f} (target ≥ −{DEFAULT_TOLERANCE}): {default}; "
        f"drop {mine['drop']:+.3f} vs {theirs['drop']:+.3f} (target ≤ {DROP_FRACTION:g}×): "
        f"{drop}"
    )


def _robust_section(record: Record, rows: list[dict]) -> list[str]:
    """Each robust family against its original and the issue's targets, skill by skill, with
    the per-seed figures of the learned ones."""
    by = {(r["skill"], r["controller"].removesuffix(" (pooled)")): r for r in rows}
    lines = []
    for fam in families():
        if shown(fam).robust_of is None:
            continue
        for skill in SKILLS:
            mine, theirs = by.get((skill, fam.name)), by.get((skill, shown(fam).robust_of))
            if mine is None or theirs is None:
                continue
            floor = REALITY_GAP_FLOORS.get((fam.name, skill))
            if floor is not None:
                met = mine["rate"] >= floor
                verdict = f"reality-gap {mine['rate']:.3f} (target ≥ {floor:.2f}): " + (
                    "met" if met else "NOT met"
                )
            else:
                verdict = _robust_verdict(mine, theirs)
            lines.append(
                f"| {skill} | {fam.name} vs {shown(fam).robust_of} | {mine['default_rate']:.3f} / "
                f"{theirs['default_rate']:.3f} | {mine['rate']:.3f} / {theirs['rate']:.3f} | "
                f"{verdict} |"
            )
            seeds = _per_seed(record, skill, fam.name)
            if seeds:
                lines[-1] = lines[-1][:-2] + f"; per seed (default → reality-gap): {seeds} |"
    if not lines:
        return []
    return [
        "",
        "## The robust families against the transfer issue's targets",
        "",
        "Each randomised-worlds family beside the one it is the twin of (pooled runs). Targets: "
        f"no worse than the original by more than {DEFAULT_TOLERANCE} on `default` (better by "
        "any margin is met) and at most "
        f"{DROP_FRACTION:g}× its reality-gap drop; the hand-coded turn-and-shoot ≥ 0.95 on "
        "`reality-gap`.",
        "",
        *md_header(
            ["skill", "family vs original", "default", "reality-gap", "against the targets"]
        ),
        *lines,
    ]


def _per_seed(record: Record, skill: str, family: str) -> str:
    base = {s.name: s for s in sides(record, skill, "default")}
    gap = {s.name: s for s in sides(record, skill, "reality-gap")}
    out = []
    for name in sorted(base):
        fam, seed = split_run_name(name)
        if fam == family and seed is not None and name in gap:
            out.append(f"{seed}: {_rate(base[name].runs[0]):.3f} → {_rate(gap[name].runs[0]):.3f}")
    return ", ".join(out)


def perturbation_tables(record: Record) -> tuple[str, str] | None:
    """(csv, markdown) of the drop per perturbation per controller; None before any file."""
    rows = drops(record, PERTURBATION_PROFILES)
    if not rows:
        return None
    md = [
        "# What breaks each controller: one reality-gap perturbation at a time",
        "",
        "Success drop from `default` (positive: worse) with each perturbation alone, 95 % "
        "paired bootstrap interval; the largest drop of each row in bold.",
    ]
    for skill, part in sections(rows, "skill", SKILLS):
        names = list(dict.fromkeys(r["controller"] for r in part))
        md += [
            "",
            f"## {skill}",
            "",
            *md_header(["controller", "default", *PERTURBATION_PROFILES]),
        ]
        for name in names:
            by = {r["profile"]: r for r in part if r["controller"] == name}
            worst = max(by.values(), key=lambda r: r["drop"])["profile"]
            cells = []
            for profile in PERTURBATION_PROFILES:
                r = by.get(profile)
                text = (
                    "—"
                    if r is None
                    else f"{r['drop']:+.3f} [{r['ci95_low']:+.2f}, {r['ci95_high']:+.2f}]"
                )
                cells.append(f"**{text}**" if profile == worst and r and r["drop"] > 0 else text)
            default = next(iter(by.values()))["default_rate"]
            md.append(f"| {name} | {default:.3f} | " + " | ".join(cells) + " |")
    return _csv(rows), "\n".join(md) + "\n"


def perturbation_figure(record: Record, path: Path) -> Path | None:
    rows = drops(record, PERTURBATION_PROFILES)
    if not rows:
        return None
    skills = [s for s in SKILLS if any(r["skill"] == s for r in rows)]
    most = max(len({r["controller"] for r in rows if r["skill"] == s}) for s in skills)
    cols = min(len(skills), 2 if len(skills) <= 4 else 3)  # a screen's 1920 x 1200 holds it
    lines = -(-len(skills) // cols)
    fig, axes = subplots(
        lines, cols, figsize=(7.2 * cols, (0.42 * most + 1.9) * lines), squeeze=False
    )
    fig.subplots_adjust(wspace=0.45, hspace=0.4)
    for ax in axes.flat[len(skills) :]:
        ax.set_visible(False)
    for ax, skill in zip(axes.flat, skills, strict=False):
        part = [r for r in rows if r["skill"] == skill]
        names = list(dict.fromkeys(r["controller"] for r in part))
        grid = np.full((len(names), len(PERTURBATION_PROFILES)), np.nan)
        for r in part:
            grid[names.index(r["controller"]), PERTURBATION_PROFILES.index(r["profile"])] = r[
                "drop"
            ]
        # diverging and centred on zero: a drop is red, a gain blue, no change white
        image = ax.imshow(grid, cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
        short = [name.removeprefix("gap-") for name in PERTURBATION_PROFILES]
        ax.set_xticks(range(len(PERTURBATION_PROFILES)), short, fontsize=9)
        ax.set_xlabel("profile gap-… (default with one reality-gap change)", fontsize=8)
        ax.set_yticks(range(len(names)), names, fontsize=9)
        for (i, j), v in np.ndenumerate(grid):
            if not np.isnan(v):
                text = "0" if abs(v) < 0.005 else f"{v:+.2f}"
                colour = "white" if abs(v) > 0.6 else "black"
                ax.text(j, i, text, ha="center", va="center", fontsize=9, color=colour)
        ax.set_title(skill, fontsize=10)
    fig.colorbar(
        image, ax=axes.ravel().tolist(), shrink=0.7, label="success drop from default (< 0: gain)"
    )
    fig.suptitle("What breaks each controller: one reality-gap perturbation at a time")
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=100, bbox_inches="tight"))
    return path
