"""Fig. 5 (where shoot-goalie shots cross the goal line) from the per-episode files, and the
Fig. 2-style renderings of one episode per skill."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from benchmark.io import write_atomic  # noqa: E402
from benchmark.paths import RESULTS_DIR, policy_dir, shipped_seeds  # noqa: E402
from benchmark.render_episode import render_episode  # noqa: E402
from benchmark.report import PROFILE, cell_files, read_episodes  # noqa: E402
from benchmark.runs import LOG  # noqa: E402
from benchmark.sim.params import BallParams, FieldParams, RobotParams  # noqa: E402
from benchmark.skills import SKILLS  # noqa: E402
from benchmark.skills.base import SkillParams  # noqa: E402

FIG5_CONTROLLERS = ("handcoded", "ddpg", "cmaes")
BIN_MM = 20  # ours: histogram bin width


def fig5_bins(half_mm: float, edge_mm: float, width_mm: float = BIN_MM) -> np.ndarray:
    """Bin edges across the goal (-half..half) with ±edge_mm (the success edge) among them."""
    k = np.ceil((half_mm + edge_mm) / width_mm)
    inner = np.arange(edge_mm - k * width_mm, half_mm + width_mm, width_mm)
    inner = inner[(inner > -half_mm) & (inner < half_mm)]
    return np.concatenate([[-half_mm], inner, [half_mm]])


def fig5_goal_line(root: Path = RESULTS_DIR, path: Path | None = None) -> Path:
    """Histogram of crossing positions (mm, -600..600) of every available shoot-goalie cell."""
    path = path or root / "fig5_goal_line.png"
    field, robot, skill = FieldParams(), RobotParams(), SkillParams()
    half_mm = field.goal_half_width_m * 1000
    series = []
    for ctrl in FIG5_CONTROLLERS:
        for seed, file in cell_files(root, "shoot-goalie", ctrl, PROFILE):
            df = read_episodes(file)
            ys = df.loc[df["success"], "crossing_y"].to_numpy(dtype=float) * 1000
            name = ctrl if seed is None else f"{ctrl} seed {seed}"
            series.append((f"{name}: {len(ys)}/{len(df)} scored", ys))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    goalie_mm = robot.radius_m * 1000
    clear_mm = goalie_mm + (skill.goalie_clearance_m + BallParams().radius_m) * 1000
    ax.axvspan(-goalie_mm, goalie_mm, color="gold", alpha=0.6, label="goalie")
    ax.axvspan(
        -clear_mm,
        clear_mm,
        color="gold",
        alpha=0.2,
        label="too close: < 100 mm between ball and goalie",
    )
    post_mm = field.goal_wall_m * 1000
    for side in (-1, 1):
        ax.axvspan(side * half_mm, side * (half_mm + post_mm), color="0.2", lw=0)
    ax.plot([], [], color="0.2", lw=6, label="goal posts")
    bins = fig5_bins(half_mm, clear_mm)
    for label, ys in series:
        ax.hist(ys, bins=bins, alpha=0.7, label=label)
    if not series:
        ax.text(0, 0.5, "no shoot-goalie episodes yet", ha="center", transform=ax.transData)
    ax.set_xlim(-half_mm - 2 * post_mm, half_mm + 2 * post_mm)
    ax.set_xlabel("goal line y (mm); bins of 20 mm, edges on the 100 mm clearance line")
    ax.set_ylabel("successful shots per bin")
    ax.set_title("Fig. 5: where the ball crosses the goal line (shoot-goalie, successful shots)")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=120))
    plt.close(fig)
    return path


def fig_cmaes_training(root: Path = RESULTS_DIR, path: Path | None = None) -> Path:
    """CMA-ES training curves from the shipped runs' logs: the generation's mean fitness and
    the share of its candidates' episodes that succeeded, against episodes played."""
    path = path or root / "fig_cmaes_training.png"
    fig, axes = plt.subplots(2, len(SKILLS), figsize=(11, 5), sharex="col", squeeze=False)
    for col, skill in enumerate(SKILLS):
        top, bottom = axes[0, col], axes[1, col]
        seeds = shipped_seeds("cmaes", skill, root)
        for seed in seeds:
            log = pd.read_csv(policy_dir("cmaes", skill, seed, root) / LOG)
            top.plot(log["evaluations"], log["fitness_mean"], lw=0.8, label=f"seed {seed}")
            bottom.plot(log["evaluations"], log["success_rate"], lw=0.8, label=f"seed {seed}")
        if not seeds:
            top.text(0.5, 0.5, "no shipped run", ha="center", transform=top.transAxes)
        top.set_title(skill)
        top.set_ylabel("mean fitness (return)")
        bottom.set_ylabel("candidates' success rate")
        bottom.set_xlabel("training episodes")
        bottom.set_ylim(-0.02, 1.02)
        if seeds:
            top.legend(fontsize=7)
    fig.suptitle("CMA-ES training (16 candidates per generation, per-generation log)")
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))
    plt.close(fig)
    return path


def renderings(
    root: Path = RESULTS_DIR, controller: str = "handcoded", seed: int = 0
) -> list[Path]:
    """A PNG of the start and a GIF of one episode per skill, under ``controller``."""
    written = []
    for skill in SKILLS:
        png = root / "renders" / f"{skill}_{controller}.png"
        gif = root / "renders" / f"{skill}_{controller}.gif"
        render_episode(skill, controller, PROFILE, seed, png=png, gif=gif, frame_every=2)
        written += [png, gif]
    return written
