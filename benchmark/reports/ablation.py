"""The turn-and-shoot ablation's table and figure: {ddpg, td3} x {continuous, full} kicks x
training seeds 1-3, at one declared budget (``benchmark.protocol.ablation`` says which runs,
from its sweep plan, and plays them).

The table (``ablation_tables``) is computed from each run's per-episode file, its
``validation.json`` (its validation curve), ``config.json`` (its budget) and
``diagnostics.csv`` (the critic).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from benchmark.core.atomic import csv_text, write_atomic
from benchmark.core.seeds import PROTOCOL_EPISODES
from benchmark.core.stats import wilson_interval
from benchmark.protocol.ablation import (
    ablation_design,
    episodes_path,
    shipped_runs,
    variant_name,
)
from benchmark.protocol.store import protocol_problem, read_episodes
from benchmark.reports.markdown import interval_text, md_header
from benchmark.reports.plotting import subplots
from benchmark.training.runs import CONFIG, DIAGNOSTICS, VALIDATION, RunError
from benchmark.training.snapshots import actor_snapshot, snapshot_step

HEADER = [
    "family",
    "kick",
    "training_seed",
    "run",
    "total_steps",
    "chosen_snapshot",
    "validation_successes",
    "validation_episodes",
    "episodes",
    "successes",
    "success_rate",
    "ci95_low",
    "ci95_high",
    "time_mean_s",
    "failures_mostly",
    "final_actor_kick_aimed",
    "final_full_kick_preferred_aimed",
    "status",
]


def _final_aimed(run: Path) -> tuple[str, str]:
    """The actor's mean kick output and the share of states where the critic prefers a full
    kick to none, on the aimed probe states at the run's last diagnostics row."""
    path = run / DIAGNOSTICS
    if not path.is_file():
        return "", ""
    df = pd.read_csv(path)
    aimed = df[df["probe"] == "aimed"]
    if aimed.empty:
        return "", ""
    last = aimed.iloc[-1]
    return f"{last['actor_kick']:.3f}", f"{last['full_kick_preferred']:.3f}"


def _run_row(family: str, kick: str, seed: int, run: Path, root: Path) -> dict:
    config = json.loads((run / CONFIG).read_text())
    validation = json.loads((run / VALIDATION).read_text())
    if config.get("kick") != kick or config.get("skill") != ablation_design().skill:
        raise RunError(f"{run}: a {config.get('kick')}-kick {config.get('skill')} run, not {kick}")
    chosen = actor_snapshot(validation)  # the snapshot its actor.npz holds
    row = {
        "family": family,
        "kick": kick,
        "training_seed": seed,
        "run": run.relative_to(root.parent) if run.is_relative_to(root.parent) else run,
        "total_steps": config["total_steps"],
        "chosen_snapshot": chosen,
        "validation_successes": validation["successes"][chosen],
        "validation_episodes": validation["episodes"],
    }
    row["final_actor_kick_aimed"], row["final_full_kick_preferred_aimed"] = _final_aimed(run)
    problems = []
    if config["total_steps"] != ablation_design().budget_steps:
        problems.append(
            f"{config['total_steps']} steps, not the ablation's {ablation_design().budget_steps}"
        )
    path = episodes_path(family, kick, seed, root)
    if not path.is_file():
        problems.append("not evaluated: run make ablation")
    else:
        df = read_episodes(path)
        if problem := protocol_problem(df):
            problems.append(problem)
        n, k = len(df), int(df["success"].sum())
        lo, hi = wilson_interval(k, n)
        times = df.loc[df["success"], "time_s"]
        failures = df.loc[~df["success"], "end_reason"]
        row.update(
            episodes=n,
            successes=k,
            success_rate=f"{k / n:.4f}",
            ci95_low=f"{lo:.4f}",
            ci95_high=f"{hi:.4f}",
            time_mean_s=f"{times.mean():.3f}" if len(times) else "",
            failures_mostly=failures.mode().iloc[0] if len(failures) else "",
        )
    row["status"] = "; ".join(problems) if problems else "measured"
    return row


def chosen_kick(rows: list[dict], family: str = "td3") -> tuple[str | None, dict[str, int]]:
    """The kick a family ships, from validation counts only: the kick whose runs' chosen
    snapshots succeed most often on the validation episodes, summed over seeds (on a tie the
    paper's continuous kick); None while a kick has fewer seeds than the other."""
    totals, seeds = {}, {}
    for r in rows:
        if r["family"] == family:
            totals[r["kick"]] = totals.get(r["kick"], 0) + int(r["validation_successes"])
            seeds[r["kick"]] = seeds.get(r["kick"], 0) + 1
    if len(totals) < 2 or len(set(seeds.values())) != 1:
        return None, totals
    return max(totals, key=lambda kick: (totals[kick], kick == "continuous")), totals


def _curves_md(runs: list[tuple[str, str, int, Path]]) -> list[str]:
    steps = sorted(
        {
            name
            for *_, run in runs
            for name in json.loads((run / VALIDATION).read_text())["successes"]
        }
    )
    heads = [str(int(s.removeprefix("step").removesuffix(".npz"))) for s in steps]
    md = [
        *md_header(["variant", "seed", *(f"{int(h):,}" for h in heads), "chosen"]),
    ]
    for family, kick, seed, run in runs:
        validation = json.loads((run / VALIDATION).read_text())
        cells = [str(validation["successes"].get(s, "")) for s in steps]
        chosen = snapshot_step(actor_snapshot(validation))
        md.append(
            f"| {variant_name(family, kick)} | {seed} | " + " | ".join(cells) + f" | {chosen:,} |"
        )
    return md


def ablation_tables(root: Path) -> tuple[str, str]:
    """(csv, markdown) of the ablation, from the shipped runs and their per-episode files."""
    runs = shipped_runs(root)
    rows = [_run_row(family, kick, seed, run, root) for family, kick, seed, run in runs]
    md = [
        "# Ablation: turn-and-shoot, {DDPG, TD3} x {continuous, full} kicks",
        "",
        f"Every run trains {ablation_design().budget_steps:,} steps (`default` profile) and "
        "ships the snapshot that succeeded most on the 200 training-side validation episodes "
        f"(never evaluation seeds); that actor then plays the {PROTOCOL_EPISODES} evaluation "
        "episodes. `continuous` sends the actor's kick output as it is (a kick of a x 6.5 m/s when "
        "a > 0), `full` any a > 0 as a full-speed kick. DDPG is the paper's algorithm (one "
        "critic); TD3 adds clipped double-Q and target policy smoothing "
        "(`results/table1_td3_hyperparameters.md`). 95 % Wilson intervals.",
        "",
        *md_header(
            [
                "variant",
                "seed",
                "success [95 % CI]",
                "validation (chosen)",
                "time to success s",
                "failures mostly",
                "actor kick (aimed)",
                "full kick preferred (aimed)",
            ]
        ),
    ]
    for r in rows:
        success = (
            interval_text(
                r["successes"] / r["episodes"], *wilson_interval(r["successes"], r["episodes"])
            )
            if "success_rate" in r
            else "—"
        )
        mark = "" if r["status"] == "measured" else f" **{r['status']}**"
        md.append(
            f"| {variant_name(r['family'], r['kick'])} | {r['training_seed']} | {success}{mark} | "
            f"{r['validation_successes']}/{r['validation_episodes']} | "
            f"{r.get('time_mean_s', '')} | {r.get('failures_mostly', '')} | "
            f"{r['final_actor_kick_aimed']} | {r['final_full_kick_preferred_aimed']} |"
        )
    md += ["", "Per variant, over its seeds:", ""]
    md += md_header(["variant", "seeds", "mean success", "range", "validation successes (sum)"])
    for family, kick in ablation_design().variants:
        part = [r for r in rows if (r["family"], r["kick"]) == (family, kick)]
        rates = [float(r["success_rate"]) for r in part if "success_rate" in r]
        if not part:
            md.append(f"| {variant_name(family, kick)} | 0 | not trained | | |")
            continue
        mean = f"{np.mean(rates):.3f}" if rates else ""
        span = f"{min(rates):.3f}–{max(rates):.3f}" if rates else ""
        val = sum(int(r["validation_successes"]) for r in part)
        md.append(
            f"| {variant_name(family, kick)} | {len(part)} | {mean} | {span} | "
            f"{val}/{len(part) * int(part[0]['validation_episodes'])} |"
        )
    kick, totals = chosen_kick(rows)
    if kick is not None:
        shown = ", ".join(f"{k} {v}" for k, v in sorted(totals.items()))
        md += [
            "",
            f"TD3's shipped kick, chosen on validation counts only (chosen snapshots' "
            f"successes summed over seeds: {shown}): **{kick}**.",
        ]
    md += [
        "",
        "The last two columns are the critic diagnostics (`diagnostics.csv` of each run) at "
        "the end of training, on 256 fixed aimed states (robot facing the goal, as the "
        "demonstrations start): the actor's mean kick output, and the share of those states "
        "where the first critic scores a full kick above no kick.",
        "",
        "Validation curves (successes of 200 training-side validation episodes per snapshot):",
        "",
        *_curves_md(runs),
    ]
    csv_rows = ([r.get(h, "") for h in HEADER] for r in rows)
    return csv_text(HEADER, csv_rows), "\n".join(md) + "\n"


def ablation_files(root: Path) -> dict[Path, str]:
    csv_out, md = ablation_tables(root)
    stem = root / f"ablation_{ablation_design().skill.replace('-', '_')}"
    return {stem.with_suffix(".csv"): csv_out, stem.with_suffix(".md"): md}


def plot_validation_curves(root: Path, path: Path) -> None:
    """Each ablation run's validation curve, one panel per variant (the chosen snapshot
    ringed)."""
    runs = shipped_runs(root)
    fig, axes = subplots(1, len(ablation_design().variants), figsize=(13, 3.2), sharey=True)
    for ax, (family, kick) in zip(axes, ablation_design().variants, strict=True):
        for fam, kk, seed, run in runs:
            if (fam, kk) != (family, kick):
                continue
            validation = json.loads((run / VALIDATION).read_text())
            steps = [
                int(n.removeprefix("step").removesuffix(".npz")) for n in validation["successes"]
            ]
            counts = np.array(list(validation["successes"].values())) / validation["episodes"]
            (line,) = ax.plot(steps, counts, marker=".", lw=1, label=f"seed {seed}")
            chosen = list(validation["successes"]).index(actor_snapshot(validation))
            ax.plot(steps[chosen], counts[chosen], "o", mfc="none", ms=9, color=line.get_color())
        ax.set_title(variant_name(family, kick), fontsize=9)
        ax.set_xlabel("training steps")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(3, 3))
        ax.set_ylim(-0.02, 1.02)
        if ax.lines:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "not shipped", ha="center", transform=ax.transAxes)
    axes[0].set_ylabel("validation success (200 episodes)")
    fig.suptitle("Turn-and-shoot ablation: validation curves (ringed: the shipped snapshot)")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))


def write_ablation_figure(root: Path) -> Path:
    """The validation curves' figure beside the ablation's tables."""
    png = root / f"ablation_{ablation_design().skill.replace('-', '_')}.png"
    plot_validation_curves(root, png)
    return png
