"""Critic diagnostics on fixed probe states (``diagnostics.csv``): they read the learner and
never touch training."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from baselines.actor_critic.learner import Learner
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import train_validation_seeds
from benchmark.skills import skill_class, skill_spec
from benchmark.training.runs import DIAGNOSTICS

PROBE_STATES = 256  # fixed states the critic diagnostics are read on


DIAGNOSTICS_HEADER = [
    "step",
    "probe",
    "critic_loss",
    "q_actor",
    "q_kick_off",
    "q_full_kick",
    "full_kick_preferred",
    "actor_kick",
]


def probe_states(skill: str, profile: str) -> dict[str, np.ndarray]:
    """The diagnostics' fixed states: the starts of the first validation episodes (``start``)
    and, where the skill has demonstrations, the demonstrations' start on the same seeds
    (``aimed``: turn-and-shoot facing the goal, go-to-ball with the ball straight ahead)."""
    env = skill_class(skill)(profile=profile)
    seeds = train_validation_seeds(PROBE_STATES)
    probes = {"start": np.array([env.reset(seed=s)[0] for s in seeds])}
    if skill_spec(skill).demo_action is not None:
        probes["aimed"] = np.array([env.reset(seed=s, options={"demo": True})[0] for s in seeds])
    return probes


def critic_diagnostics(
    learner: Learner, probes: dict[str, np.ndarray], kick_index: int | None, step: int
) -> list[dict[str, Any]]:
    """One row per probe set: the mean critic loss since the last row, the mean Q at the actor's
    action, and for a skill that kicks the mean Q with the actor's kick replaced by "off" (-1)
    and by a full kick (+1), the share of states where the full kick scores higher, and the
    actor's mean kick output (weak kicks, 0 < a << 1, stop short of the goal)."""
    loss = learner.take_critic_loss()
    rows = []
    for name, obs in probes.items():
        with torch.no_grad():
            action = learner.actor(torch.from_numpy(obs)).numpy()
        row = {"step": step, "probe": name, "critic_loss": f"{loss:.6g}"}
        row["q_actor"] = f"{learner.q(obs, action).mean():.6g}"
        row.update(q_kick_off="", q_full_kick="", full_kick_preferred="", actor_kick="")
        if kick_index is not None:
            off, full = action.copy(), action.copy()
            off[:, kick_index], full[:, kick_index] = -1.0, 1.0
            q_off, q_full = learner.q(obs, off), learner.q(obs, full)
            row["q_kick_off"] = f"{q_off.mean():.6g}"
            row["q_full_kick"] = f"{q_full.mean():.6g}"
            row["full_kick_preferred"] = f"{np.mean(q_full > q_off):.4f}"
            row["actor_kick"] = f"{action[:, kick_index].mean():.4f}"
        rows.append(row)
    return rows


def write_diagnostics(run: Path, rows: list[dict[str, Any]]) -> None:
    text = csv_text(DIAGNOSTICS_HEADER, ([r[h] for h in DIAGNOSTICS_HEADER] for r in rows))
    write_text_atomic(run / DIAGNOSTICS, text)
