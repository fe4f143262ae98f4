"""Hand-coded shoot-goalie: aim into the larger open gap beside the goalie, then kick."""

from __future__ import annotations

from dataclasses import dataclass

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
from benchmark.skills.observations import ShootGoalieObs as Obs


@dataclass(frozen=True)
class ShootGoalieParams:
    turn_gain: float = 6.0
    """rad/s of turn per rad of aim error"""
    max_turn_radps: float = 4.0
    """turn-rate cap while holding the ball"""
    gap_fraction: float = 0.55
    """where to aim in the gap: 0 at the goalie's edge, 1 at the post"""
    kick_window: float = 0.25
    """kick when the aim error is below this fraction of the gap's half-angle"""
    max_kick_omega_radps: float = 0.5
    """and the measured turn rate is below this"""


class ShootGoalieHandcoded(HandcodedController):
    skill = "shoot-goalie"

    def __init__(self, params: ShootGoalieParams = ShootGoalieParams()):
        self.params = params

    def act(self, obs: np.ndarray) -> np.ndarray:
        o, single = as_batch(obs)
        p = self.params
        omega = o[:, Obs.OMEGA]
        post_l = angle_of(o[:, Obs.LEFT_POST_SIN], o[:, Obs.LEFT_POST_COS])
        post_r = angle_of(o[:, Obs.RIGHT_POST_SIN], o[:, Obs.RIGHT_POST_COS])
        edge_l = angle_of(o[:, Obs.GOALIE_LEFT_EDGE_SIN], o[:, Obs.GOALIE_LEFT_EDGE_COS])
        edge_r = angle_of(o[:, Obs.GOALIE_RIGHT_EDGE_SIN], o[:, Obs.GOALIE_RIGHT_EDGE_COS])
        gap_l, gap_r = wrap(post_l - edge_l), wrap(edge_r - post_r)
        use_left = gap_l >= gap_r
        target = np.where(
            use_left, edge_l + p.gap_fraction * gap_l, edge_r - p.gap_fraction * gap_r
        )
        gap = np.where(use_left, gap_l, gap_r)
        error = target - omega * ROBOT.latency_s
        omega_cmd = turn_command(error, p.turn_gain, p.max_turn_radps)
        kick = (np.abs(error) < p.kick_window * 0.5 * gap) & (
            np.abs(omega) < p.max_kick_omega_radps
        )
        actions = np.column_stack([omega_cmd / ROBOT.max_omega_radps, np.where(kick, 1.0, -1.0)])
        return finish(actions, single)


class ShootMovingGoalieHandcoded(ShootGoalieHandcoded):
    """The first guess for shoot-moving-goalie (ours, untuned): shoot-goalie's rule, which
    aims into the wider open side of the goalie as it sees it now, every step (so a goalie
    that moves moves the aim)."""

    skill = "shoot-moving-goalie"
