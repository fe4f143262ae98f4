"""Fig. 5 (where shoot-goalie shots cross the goal line) from the per-episode files, and the
Fig. 2-style renderings of one episode per skill."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from baselines.registry import controller_names, families, never_plays
from benchmark.core.atomic import write_atomic
from benchmark.core.paths import learned_render, policy_dir, shipped_seeds
from benchmark.protocol.open_angle import SHOOTING_SKILLS, best_response_y
from benchmark.protocol.record import Record
from benchmark.reports.notes import PROFILE
from benchmark.reports.plotting import subplots
from benchmark.reports.presentation import shown
from benchmark.reports.render_episode import render_episode
from benchmark.sim.params import BallParams, FieldParams, RobotParams
from benchmark.skills import SKILLS
from benchmark.skills.base import SkillParams
from benchmark.training.runs import log_path

BIN_MM = 20  # ours: histogram bin width


def fig5_bins(half_mm: float, edge_mm: float, width_mm: float = BIN_MM) -> np.ndarray:
    """Bin edges across the goal (-half..half) with ±edge_mm (the success edge) among them."""
    k = np.ceil((half_mm + edge_mm) / width_mm)
    inner = np.arange(edge_mm - k * width_mm, half_mm + width_mm, width_mm)
    inner = inner[(inner > -half_mm) & (inner < half_mm)]
    return np.concatenate([[-half_mm], inner, [half_mm]])


def fig5_goal_line(record: Record, path: Path | None = None) -> Path:
    """Histograms of crossing positions (mm, -600..600) of every controller with shoot-goalie
    or shoot-moving-goalie files: a panel per (skill, controller), its training seeds as
    outlines side by side, each run's best-response goalie y* (``results/open_angle.md``)
    dashed in its colour."""
    path = path or record.root / "fig5_goal_line.png"
    field, robot, skill = FieldParams(), RobotParams(), SkillParams()
    half_mm = field.goal_half_width_m * 1000
    panels = []
    known = controller_names()
    order = sorted(
        record.controllers(PROFILE),
        key=lambda c: (known.index(c) if c in known else len(known), c),
    )
    columns = []
    for shooting in SHOOTING_SKILLS:
        panels = []
        for ctrl in order:
            series = []
            for seed, file in record.cell_files(shooting, ctrl, PROFILE):
                df = record.episodes(file)
                ys = df.loc[df["success"], "crossing_y"].to_numpy(dtype=float)
                name = ctrl if seed is None else f"seed {seed}"
                best = best_response_y(ys) * 1000 if len(ys) else None
                series.append((f"{name}: {len(ys)}/{len(df)}", ys * 1000, best))
            if series:
                panels.append((f"{shooting}: {ctrl}", series))
        if panels:
            columns.append(panels)
    columns = columns or [[("", [])]]
    rows = max(len(c) for c in columns)
    # a column per skill, so that the figure fits a screen as controllers are added
    fig, axes = subplots(
        rows,
        len(columns),
        # panels shrink past 9 rows, so that the figure stays within a 1200 px screen
        figsize=(8.0 * len(columns), min(1.2, 10.8 / rows) * rows + 0.9),
        squeeze=False,
    )
    for col, panels in enumerate(columns):
        for row in range(rows):
            ax = axes[row, col]
            if row >= len(panels):
                ax.set_visible(False)
                continue
            title, series = panels[row]
            _goal_line_panel(ax, title, series, half_mm, robot, skill, field, key=row == 0)
            ax.sharex(axes[0, col])
        axes[len(panels) - 1, col].set_xlabel(
            "goal line y (mm); 20 mm bins, edges on the clearance line", fontsize=8
        )
    fig.suptitle(
        "Fig. 5: where the ball crosses the goal line (successful shots)\n"
        "dashed: each run's best-response goalie y* (results/open_angle.md)",
        fontsize=10,
    )
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=100))
    return path


def _goal_line_panel(ax, title, series, half_mm, robot, skill, field, key: bool) -> None:
    """One panel; ``key``: this one carries the goalie's and posts' legend for all."""
    goalie_mm = robot.radius_m * 1000
    clear_mm = goalie_mm + (skill.goalie_clearance_m + BallParams().radius_m) * 1000
    ax.axvspan(-goalie_mm, goalie_mm, color="gold", alpha=0.6, label="goalie" if key else None)
    ax.axvspan(
        -clear_mm,
        clear_mm,
        color="gold",
        alpha=0.2,
        label="too close: < 100 mm between ball and goalie" if key else None,
    )
    post_mm = field.goal_wall_m * 1000
    for side in (-1, 1):
        ax.axvspan(side * half_mm, side * (half_mm + post_mm), color="0.2", lw=0)
    if key:
        ax.plot([], [], color="0.2", lw=6, label="goal posts")
    bins = fig5_bins(half_mm, clear_mm)
    for i, (label, ys, best_mm) in enumerate(series):
        # Seeds as outlines: filled translucent bars would blend into colours of their own.
        colour = f"C{i}"
        ax.hist(
            ys,
            bins=bins,
            histtype="step" if len(series) > 1 else "bar",
            lw=1.2,
            label=label,
            color=colour,
        )
        if best_mm is not None:
            ax.axvline(best_mm, color=colour, ls="--", lw=1)
    if not series:
        ax.text(0, 0.5, "no shooting episodes yet", ha="center", transform=ax.transData)
    if all(len(ys) == 0 for _, ys, _ in series):
        ax.set_ylim(0, 1)  # no goal at all: an empty panel, not an axis around zero
    ax.set_xlim(-half_mm - 2 * post_mm, half_mm + 2 * post_mm)
    ax.set_ylabel("shots per bin", fontsize=8)
    ax.set_title(title, fontsize=9, loc="left")
    # beside the panel, never on its bars (a seed's shots can fill any part of the mouth)
    ax.legend(
        fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, frameon=False
    )


def training_figures(record: Record) -> list[Path]:
    """Each family's training figure (``Family.training_figure``) from its shipped runs' logs:
    the generation's mean fitness and the share of its candidates' episodes that succeeded,
    against episodes played."""
    return [
        _training_figure(record, fam.name, title, record.root / f"{stem}.png")
        for fam in families()
        if shown(fam).training_figure
        for stem, title in [shown(fam).training_figure]
    ]


def _training_figure(record: Record, family: str, title: str, path: Path) -> Path:
    skills = [s for s in SKILLS if never_plays(family, s) is None]  # the skills it can train
    fig, axes = subplots(2, len(skills), figsize=(11, 5), sharex="col", squeeze=False)
    for col, skill in enumerate(skills):
        top, bottom = axes[0, col], axes[1, col]
        seeds = shipped_seeds(family, skill, record.root)
        for seed in seeds:
            log = pd.read_csv(log_path(policy_dir(family, skill, seed, record.root)))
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
    fig.suptitle(title)
    fig.tight_layout()
    write_atomic(path, lambda p: fig.savefig(p, format="png", dpi=110))
    return path


def learned_renderings(root: Path, seed: int = 0) -> list[Path]:
    """A GIF of one episode (seed ``seed``) per trained family and skill, played by its
    training seed 1 run where that is shipped: what a policy's numbers look like on the
    field."""
    from baselines.registry import learned_families

    written = []
    for fam in learned_families():
        for skill in SKILLS:
            if fam.has_skill(skill) and 1 in fam.shipped_seeds(skill, root):
                written.append(learned_rendering(root, fam.name, skill, seed))
    return written


def learned_rendering(root: Path, family: str, skill: str, seed: int = 0) -> Path:
    """The GIF of one episode (seed ``seed``) of ``family``'s shipped training seed 1 run on
    ``skill``: drawn again whenever that run is shipped, so that it shows the policy shipped."""
    gif = root / learned_render(family, skill)
    # every 4th frame (15 per second): a learned episode may run its whole time limit
    render_episode(skill, family, PROFILE, seed, gif=gif, frame_every=4, training_seed=1)
    return gif


def renderings(root: Path, controller: str = "handcoded", seed: int = 0) -> list[Path]:
    """A PNG of the start and a GIF of one episode per skill, under ``controller`` (the
    hand-coded one: each skill's row's, the hand-coded play for attack)."""
    written = []
    for skill in SKILLS:
        name = SKILLS[skill].rows[0].handcoded if controller == "handcoded" else controller
        png = root / "renders" / f"{skill}_{name}.png"
        gif = root / "renders" / f"{skill}_{name}.gif"
        render_episode(skill, name, PROFILE, seed, png=png, gif=gif, frame_every=2)
        written += [png, gif]
    return written
