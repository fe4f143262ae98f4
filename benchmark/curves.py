"""Fig. 4: every committed actor snapshot of every shipped DDPG run, tested on 100 evaluation
episodes as the paper does, and plotted as success against training steps (3 runs per skill,
their mean and range). The curve only shows the training; no policy is chosen from it."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from benchmark.evaluate import Cell, evaluate  # noqa: E402
from benchmark.io import csv_text, write_atomic, write_text_atomic  # noqa: E402
from benchmark.paths import RESULTS_DIR, policy_dir, shipped_seeds  # noqa: E402
from benchmark.skills import SKILLS  # noqa: E402

CURVE_EPISODES = 100  # paper §IV-A: each saved policy is tested on 100 episodes
HEADER = ["skill", "training_seed", "step", "episodes", "successes", "success_rate"]


def snapshot_rates(root: Path = RESULTS_DIR, workers: int = 2) -> list[dict]:
    rows = []
    for skill in SKILLS:
        for seed in shipped_seeds("ddpg", skill, root):
            for snap in sorted((policy_dir("ddpg", skill, seed, root) / "snapshots").glob("*.npz")):
                cell = Cell(skill, "ddpg", policy=str(snap))
                records = evaluate(cell, CURVE_EPISODES, workers, label=f"{skill} {snap.stem}")
                k = sum(r["success"] for r in records)
                rows.append(
                    {
                        "skill": skill,
                        "training_seed": seed,
                        "step": int(snap.stem.removeprefix("step")),
                        "episodes": len(records),
                        "successes": k,
                        "success_rate": f"{k / len(records):.4f}",
                    }
                )
    return rows


def plot_curves(rows: list[dict], path: Path) -> None:
    df = pd.DataFrame(rows, columns=HEADER)
    fig, axes = plt.subplots(1, len(SKILLS), figsize=(12, 3.4), squeeze=False)
    for ax, skill in zip(axes[0], SKILLS, strict=True):
        part = df[df["skill"] == skill].astype({"success_rate": float})
        if part.empty:
            ax.text(0.5, 0.5, "no shipped run", ha="center", transform=ax.transAxes)
        for seed, run in part.groupby("training_seed"):
            ax.plot(run["step"], run["success_rate"], lw=0.8, alpha=0.6, label=f"seed {seed}")
        if not part.empty:
            by_step = part.groupby("step")["success_rate"]
            steps = np.asarray(by_step.mean().index)
            ax.fill_between(steps, by_step.min(), by_step.max(), alpha=0.2, label="range")
            ax.plot(steps, by_step.mean(), color="k", lw=1.6, label="mean")
            ax.legend(fontsize=7)
        ax.set_title(skill)
        ax.set_xlabel("training steps")
        ax.set_ylabel(f"success over {CURVE_EPISODES} episodes")
        ax.set_ylim(-0.02, 1.02)
    fig.suptitle("Fig. 4: DDPG training curves (every snapshot on 100 evaluation episodes)")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))
    plt.close(fig)


def write_curves(root: Path = RESULTS_DIR, workers: int = 2) -> list[Path]:
    rows = snapshot_rates(root, workers)
    csv_path, png_path = root / "fig4_training_curves.csv", root / "fig4_training_curves.png"
    write_text_atomic(csv_path, csv_text(HEADER, ([r[h] for h in HEADER] for r in rows)))
    plot_curves(rows, png_path)
    return [csv_path, png_path]
