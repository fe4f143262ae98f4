"""The CMA-ES family's controller: a linear policy ``a = tanh(W s_hat + b)``, NumPy only.

``s_hat = obs / obs_scales`` (the skill's ``SkillSpec.obs_scales``) is a fixed
normalisation: each observation dimension is divided by the physical range it spans, so that
every input is of order one and an initial
step size means the same thing for every weight. No hidden layers and no extra features: this
is the paper's linear baseline.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from benchmark.core.errors import BadInput
from benchmark.skills import SKILLS, skill_spec

POLICY_FORMAT = "ssl-bench linear policy v1"


def n_params(skill: str) -> int:
    """Length of the flat parameter vector (W row-major, then b)."""
    spec = skill_spec(skill)
    return spec.action_dim * (spec.obs_dim + 1)


def unflatten(skill: str, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(W, b) of flat parameters ``(..., n_params)``: W ``(..., act, obs)``, b ``(..., act)``."""
    act, obs = skill_spec(skill).action_dim, skill_spec(skill).obs_dim
    theta = np.asarray(theta, dtype=np.float64)
    w = theta[..., : act * obs].reshape(*theta.shape[:-1], act, obs)
    return w, theta[..., act * obs :]


def linear_actions(w: np.ndarray, b: np.ndarray, scales: np.ndarray, obs: np.ndarray) -> np.ndarray:
    """tanh(W s_hat + b) for a batch; ``w`` is one matrix or one per observation."""
    s = np.asarray(obs, dtype=np.float64) / scales
    z = np.einsum("...ij,...j->...i", w, s) + b
    return np.tanh(z).astype(np.float32)


class LinearPolicy:
    """A shipped CMA-ES policy as a controller: memoryless, deterministic, batched."""

    batchable = True

    def __init__(self, skill: str, theta: np.ndarray, metadata: dict[str, Any] | None = None):
        if skill not in SKILLS:
            raise ValueError(f"unknown skill {skill!r}")
        theta = np.asarray(theta, dtype=np.float64)
        if theta.shape != (n_params(skill),):
            raise ValueError(f"{skill} needs {n_params(skill)} parameters, got {theta.shape}")
        self.skill = skill
        self.theta = theta
        self.w, self.b = unflatten(skill, theta)
        self.scales = np.asarray(skill_spec(skill).obs_scales)
        self.metadata = dict(metadata or {})

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        return linear_actions(self.w, self.b, self.scales, obs)

    def to_json(self) -> str:
        return json.dumps(
            {
                "format": POLICY_FORMAT,
                "skill": self.skill,
                "obs_scales": list(self.scales),
                "W": self.w.tolist(),
                "b": self.b.tolist(),
                "metadata": self.metadata,
            },
            indent=1,
            allow_nan=False,
        )


def load_policy(path: str | Path, skill: str | None = None) -> LinearPolicy:
    """A policy file written by ``LinearPolicy.to_json``; ValueError for anything else."""
    path = Path(path)
    if not path.is_file():
        raise BadInput(f"no CMA-ES policy at {path}")
    try:
        data = json.loads(path.read_text())
        if data.get("format") != POLICY_FORMAT:
            raise ValueError("not a linear policy file")
        file_skill = data["skill"]
        if file_skill not in SKILLS:
            raise ValueError(f"unknown skill {file_skill!r}")
        spec = SKILLS[file_skill]
        if not np.allclose(data["obs_scales"], spec.obs_scales, rtol=0, atol=0):
            raise ValueError("its normalisation differs from this version's")
        w = np.asarray(data["W"], dtype=np.float64)
        b = np.asarray(data["b"], dtype=np.float64)
        theta = np.concatenate([w.ravel(), b.ravel()])
        if w.shape != (spec.action_dim, spec.obs_dim):
            raise ValueError(f"W has shape {w.shape}")
        if not all(math.isfinite(v) for v in theta):
            raise ValueError("non-finite parameters")
        policy = LinearPolicy(file_skill, theta, data.get("metadata", {}))
    except (ValueError, KeyError, TypeError, AttributeError) as err:
        raise BadInput(f"{path}: corrupt CMA-ES policy ({err})") from None
    if skill is not None and file_skill != skill:
        raise BadInput(f"{path}: a {file_skill} policy, not {skill}")
    return policy
