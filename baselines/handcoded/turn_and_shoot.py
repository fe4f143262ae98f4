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
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.skills.observations import TurnAndShootObs as Obs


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
        omega = o[:, Obs.OMEGA]
        sin_l, cos_l = o[:, Obs.LEFT_POST_SIN], o[:, Obs.LEFT_POST_COS]
        sin_r, cos_r = o[:, Obs.RIGHT_POST_SIN], o[:, Obs.RIGHT_POST_COS]
        left, right = angle_of(sin_l, cos_l), angle_of(sin_r, cos_r)
        aim = np.arctan2(sin_l + sin_r, cos_l + cos_r)  # bisector of the two posts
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


def _json_number(v: float) -> float | str:
    """JSON has no infinity: "inf" (a string every JSON reader accepts) stands for it."""
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def save_params(params: TurnAndShootParams, path: str | Path, provenance: dict) -> None:
    values = {k: _json_number(v) for k, v in asdict(params).items()}
    text = json.dumps({"params": values, **provenance}, indent=2, allow_nan=False)
    write_text_atomic(path, text + "\n")


def load_params(path: str | Path) -> TurnAndShootParams:
    """Tuned thresholds; a missing, corrupt or unknown field is an error, not a default."""
    path = Path(path)
    if not path.is_file():
        raise BadInput(f"no tuned thresholds at {path}; run: python -m benchmark tune-handcoded")
    known = [f.name for f in fields(TurnAndShootParams)]
    try:
        values = json.loads(path.read_text())["params"]
        unknown = sorted(set(values) - set(known))
        missing = sorted(set(known) - set(values))
        if unknown or missing:
            raise ValueError(f"unknown {unknown}, missing {missing}")
        parsed = {k: float(values[k]) for k in known}  # float("inf") reads "inf"
        if any(math.isnan(v) for v in parsed.values()):
            raise ValueError("NaN threshold")
        return TurnAndShootParams(**parsed)
    except (ValueError, KeyError, TypeError) as err:
        raise BadInput(f"{path}: not a tuned-thresholds file ({err})") from None
