"""Hand-coded turn-and-shoot: turn with the dribbler on, kick when aimed inside the posts.

``FIRST_GUESS`` are the thresholds one writes down before any testing; ``handcoded-tuned``
loads the values chosen by the sweep (``python -m benchmark tune-handcoded``).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from baselines.handcoded.common import (
    ROBOT,
    HandcodedController,
    angle_of,
    as_batch,
    finish,
    turn_command,
    wrap,
)


@dataclass(frozen=True)
class TurnAndShootParams:
    turn_gain: float = 5.0
    """rad/s of turn per rad of aim error"""
    max_turn_radps: float = 5.0
    """turn-rate cap while holding the ball (full dribbler holds up to about 7 rad/s)"""
    kick_window: float = 1.0
    """kick when the aim error is below this fraction of the half-angle between the posts"""
    max_kick_omega_radps: float = math.inf
    """and the measured turn rate is below this"""
    lead_s: float = 0.0
    """aim at the heading predicted this far ahead (latency compensation)"""


FIRST_GUESS = TurnAndShootParams()


class TurnAndShootHandcoded(HandcodedController):
    skill = "turn-and-shoot"

    def __init__(self, params: TurnAndShootParams = FIRST_GUESS):
        self.params = params

    def act(self, obs: np.ndarray) -> np.ndarray:
        o, single = as_batch(obs)
        p = self.params
        omega = o[:, 4]
        left, right = angle_of(o[:, 6], o[:, 7]), angle_of(o[:, 8], o[:, 9])
        aim = np.arctan2(o[:, 6] + o[:, 8], o[:, 7] + o[:, 9])  # bisector of the two posts
        half_window = 0.5 * np.abs(wrap(left - right))
        error = aim - omega * p.lead_s
        omega_cmd = turn_command(error, p.turn_gain, p.max_turn_radps)
        kick = (np.abs(error) < p.kick_window * half_window) & (
            np.abs(omega) < p.max_kick_omega_radps
        )
        actions = np.column_stack(
            [omega_cmd / ROBOT.max_omega_radps, np.ones_like(omega), np.where(kick, 1.0, -1.0)]
        )
        return finish(actions, single)


def save_params(params: TurnAndShootParams, path: str | Path, provenance: dict) -> None:
    from benchmark.io import write_text_atomic

    write_text_atomic(path, json.dumps({"params": asdict(params), **provenance}, indent=2) + "\n")


def load_params(path: str | Path) -> TurnAndShootParams:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"no tuned thresholds at {path}; run: python -m benchmark tune-handcoded"
        )
    try:
        values = json.loads(path.read_text())["params"]
        known = {f.name for f in fields(TurnAndShootParams)}
        return TurnAndShootParams(**{k: float(v) for k, v in values.items() if k in known})
    except (ValueError, KeyError, TypeError) as err:
        raise ValueError(f"{path}: not a tuned-thresholds file ({err})") from None
