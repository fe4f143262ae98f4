"""Fig. 4: the training curve of every shipped run of each family with a ``curve_label`` (DDPG,
the paper's figure; TD3, ours): each actor snapshot's success on the 200 validation episodes
(seeds from 900,000; ``validation.json``, measured as the run trained), plotted against
training steps (each seed, their mean and range), one row of panels per family. The paper
tested its snapshots on 100 evaluation episodes; ours keeps the evaluation episodes for the
evaluation alone (issue 51), and the runs' ``curve.csv`` (evaluation-seed curves of the runs
shipped before) is not plotted."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from baselines.registry import families
from benchmark.core.atomic import csv_text, write_atomic, write_text_atomic
from benchmark.core.paths import policy_dir, shipped_seeds
from benchmark.protocol.record import Record
from benchmark.reports.plotting import subplots
from benchmark.reports.presentation import shown
from benchmark.skills import SKILLS
from benchmark.training.runs import VALIDATION
from benchmark.training.snapshots import snapshot_step

HEADER = ["family", "skill", "training_seed", "step", "episodes", "successes", "success_rate"]


def curve_families() -> dict[str, str]:
    """Family name -> its Fig. 4 label, for every registered family with one."""
    return {f.name: shown(f).curve_label for f in families() if shown(f).curve_label}


def shipped_curves(record: Record) -> list[dict]:
    """Every shipped run's validation curve rows, by family, skill and training seed."""
    rows = []
    for family in curve_families():
        for skill in SKILLS:
            for seed in shipped_seeds(family, skill, record.root):
                path = policy_dir(family, skill, seed, record.root) / VALIDATION
                if not path.is_file():
                    continue
                validation = json.loads(path.read_text())
                n = validation["episodes"]
                counts = sorted(
                    validation["successes"].items(), key=lambda kv: snapshot_step(kv[0])
                )
                rows += [
                    {"family": family, "skill": skill, "training_seed": seed,
                     "step": snapshot_step(name), "episodes": n, "successes": k,
                     "success_rate": f"{k / n:.4f}"}
                    for name, k in counts
                ]  # fmt: skip
    return rows


def plot_curves(rows: list[dict], path: Path) -> None:
    """One panel per (family, skill) that has shipped curves: a row per family, its skills
    left to right; the seeds, their range and their mean; steps in thousands."""
    df = pd.DataFrame(rows, columns=HEADER)
    labels = curve_families()
    shown = {f: [s for s in SKILLS if ((df["family"] == f) & (df["skill"] == s)).any()]
             for f in labels}  # fmt: skip
    shown = {f: skills for f, skills in shown.items() if skills}
    cols = max((len(s) for s in shown.values()), default=1)
    fig, axes = subplots(
        max(1, len(shown)), cols, figsize=(2.6 * cols + 1.2, 3.0 * max(1, len(shown))),
        squeeze=False,
    )  # fmt: skip
    for line, (family, skills) in zip(axes, shown.items(), strict=False):
        for ax, skill in zip(line, skills, strict=False):
            part = df[(df["family"] == family) & (df["skill"] == skill)]
            part = part.astype({"success_rate": float})
            for seed, run in part.groupby("training_seed"):
                ax.plot(run["step"] / 1000, run["success_rate"], lw=0.8, alpha=0.6,
                        label=f"seed {seed}")  # fmt: skip
            by_step = part.groupby("step")["success_rate"]
            steps = np.asarray(by_step.mean().index) / 1000
            ax.fill_between(steps, by_step.min(), by_step.max(), alpha=0.2, label="range")
            ax.plot(steps, by_step.mean(), color="k", lw=1.6, label="mean")
            ax.legend(fontsize=6, loc="best")
            ax.set_title(f"{labels[family]}\n{skill}", fontsize=8)
            ax.set_xlabel("training steps (thousands)", fontsize=8)
            ax.set_ylabel("success on the validation episodes", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_ylim(-0.02, 1.02)
        for ax in line[len(skills) :]:
            ax.axis("off")
    fig.suptitle("Fig. 4: training curves (every snapshot on the 200 validation episodes)")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))


def write_curves(record: Record) -> list[Path]:
    rows = shipped_curves(record)
    csv_path, png_path = (
        record.root / "fig4_training_curves.csv",
        record.root / "fig4_training_curves.png",
    )
    write_text_atomic(csv_path, csv_text(HEADER, ([r[h] for h in HEADER] for r in rows)))
    plot_curves(rows, png_path)
    return [csv_path, png_path]
