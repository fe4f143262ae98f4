"""``SSL/ShootGoalie-v0``: turn and score past a static goalie."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from benchmark.core import paper
from benchmark.core.errors import BadInput
from benchmark.sim.messages import CommandCol as C
from benchmark.sim.messages import Measurement
from benchmark.sim.messages import MeasurementCol as M
from benchmark.skills.base import wrap_angle, wrap_angles
from benchmark.skills.observations import (
    SHOOT_GOALIE_BOUNDS,
    SHOOT_GOALIE_FIELDS,
    SHOOT_GOALIE_SCALES,
    ShootGoalieObs,
    float32_columns,
    with_observation_table,
)
from benchmark.skills.shooting import ShootingEnv
from benchmark.skills.spec import SkillSpec


def goalie_features(
    m: Measurement, goalie_x_m: float, goalie_y_m: float, goalie_radius_m: float
) -> list[float]:
    """Shoot-goalie's six goalie observations (``ShootGoalieObs`` 10-15) of a measurement: the
    (sin, cos) of the goalie centre's angle from the heading and of its silhouette's two edges,
    for a goalie seen at (``goalie_x_m``, ``goalie_y_m``); shared with any composed task."""
    dx, dy = goalie_x_m - m.robot_x, goalie_y_m - m.robot_y
    centre = math.atan2(dy, dx) - m.heading
    half = math.asin(min(1.0, goalie_radius_m / math.hypot(dx, dy)))
    features = []
    for angle in (centre, centre + half, centre - half):
        angle = wrap_angle(angle)
        features += [math.sin(angle), math.cos(angle)]
    return features


@with_observation_table(SHOOT_GOALIE_FIELDS)
class ShootGoalieEnv(ShootingEnv):
    """Shoot past a static goalie (paper §III-C-3).

    ## Description
    A static goalie of the robot's shape stands in the middle of the +x goal, centred on the goal
    line, facing the field. The attacker holds the ball with its dribbler always on at full
    strength; it must rotate to an open angle and kick.

    ## Action Space
    ``Box(-1, 1, (2,))``: (omega, kick). omega is scaled by 10 rad/s; a kick fires when a > 0,
    at a x 6.5 m/s.

    ## Observation Space
    ``Box(low, high, (16,))``, robot frame, from the profile's noisy vision; indices are named
    in ``benchmark.skills.observations.ShootGoalieObs``. The edges are the tangent points of
    the goalie's silhouette seen from the robot.

    {observation table}

    ## Rewards
    +1 on success, -1 on failure (lost ball, blocked, missed, stopped, out of time), 0 otherwise.

    ## Starting State
    Attacker at rest at x in [0, 4.5] m, y in [-3, 3] m, heading straight at the goalie, ball
    resting on the dribbler.

    ## Episode End
    As turn-and-shoot: a kick decision is terminal and the shot is played out. Success: the ball
    crosses the goal line inside the goal, without touching the goalie, with at least 0.10 m
    between the ball's surface and each side of the goalie. Truncated at 10 s (reward -1),
    also when a kicked ball is still rolling then. ``end_reason`` adds ``blocked`` and
    ``too_close_to_goalie`` to turn-and-shoot's; ``is_success`` mirrors ``success`` at the last
    step. Stepping after the end raises ``gymnasium.error.ResetNeeded``.

    ## Arguments
    ``gymnasium.make("SSL/ShootGoalie-v0", profile="default", render_mode=None,
    goalie_y_m=0.0)``: as ``SSL/GoToBall-v0``; ``goalie_y_m`` moves the static goalie along
    its line (ours: the best-response goalie of ``results/open_angle.md``), within the
    moving goalie's range (``MovingGoalieParams.range_m``). The paper's skill has it at 0.

    ## Version History
    * v0: the paper's shoot-goalie (§III-C-3); the initial version.
    """

    has_goalie = True
    kick_index = 1
    goalie_y_m = 0.0

    def __init__(
        self,
        profile: str = "default",
        render_mode: str | None = None,
        goalie_y_m: float = 0.0,
        **kwargs,
    ):
        super().__init__(profile, render_mode, **kwargs)
        self._goalie_x = self.field.half_length_m
        self._goalie_r = self.sim_params.robot.radius_m
        reach = self.field.goal_half_width_m - self._goalie_r
        if not (isinstance(goalie_y_m, int | float) and abs(goalie_y_m) <= reach):
            raise BadInput(f"goalie_y_m must be a number within ±{reach:.2f} m, got {goalie_y_m!r}")
        self.goalie_y_m = float(goalie_y_m)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = spaces.Box(*SHOOT_GOALIE_BOUNDS, dtype=np.float32)

    def _goalie_y_now(self) -> float:
        """Where the goalie's centre is on its line (m): the rules' view."""
        return self.goalie_y_m

    def _goalie_y_seen(self) -> float:
        """Where the attacker sees the goalie's centre (m)."""
        return self.goalie_y_m

    def _start_heading(self, x: float, y: float, options: dict[str, Any]) -> float:
        return math.atan2(self._goalie_y_now() - y, self._goalie_x - x)

    def _observe(self) -> np.ndarray:
        m = self.world.observe()
        goalie = goalie_features(m, self._goalie_x, self._goalie_y_seen(), self._goalie_r)
        return np.array(self._goal_features(m) + goalie, dtype=np.float32)

    def _act(self, a: list[float]):
        kick = a[1] * self._max_kick if a[1] > 0.0 else 0.0
        return self._decide(a[0] * self._max_omega, 1.0, kick)

    def batch_commands(self, a: np.ndarray) -> np.ndarray:
        """``_act``'s world commands (vx, vy, omega, dribble, kick) for clipped actions."""
        out = np.zeros((len(a), 5))
        out[:, C.OMEGA_RADPS] = a[:, 0] * self._max_omega
        out[:, C.DRIBBLE] = 1.0
        out[:, C.KICK_SPEED_MPS] = np.where(a[:, 1] > 0.0, a[:, 1] * self._max_kick, 0.0)
        return out

    def batch_observe(self, m: np.ndarray) -> np.ndarray:
        """``_observe`` for measurement rows: math's atan2, hypot and asin, as there."""
        return float32_columns(self.batch_goal_features(m) + self.batch_goalie_features(m))

    def batch_goalie_features(self, m: np.ndarray, goalie_y_m: np.ndarray | None = None) -> list:
        """``goalie_features``' six columns for measurement rows, the goalie where it is seen:
        at ``goalie_y_m`` (m, one per row; default this environment's ``goalie_y_m``)."""
        heading = m[:, M.HEADING]
        gy = self.goalie_y_m if goalie_y_m is None else np.asarray(goalie_y_m, dtype=float)
        gx, r = self._goalie_x, self._goalie_r
        # math's atan2, hypot and asin element by element (map: no Python frame per element),
        # on differences and quotients NumPy rounds as Python does
        ahead, across = (gx - m[:, M.ROBOT_X]).tolist(), (gy - m[:, M.ROBOT_Y]).tolist()
        centre = np.array(list(map(math.atan2, across, ahead))) - heading
        sine = np.minimum(1.0, r / np.array(list(map(math.hypot, ahead, across))))
        half = np.array(list(map(math.asin, sine.tolist())))
        features = []
        for angle in (centre, centre + half, centre - half):
            angle = wrap_angles(angle)
            features += [np.sin(angle), np.cos(angle)]
        return features

    def clears_goalie(self, crossing_y: float) -> bool:
        """The paper's rule: at least 0.10 m between the ball and each side of the goalie."""
        gap = (
            abs(crossing_y - self._goalie_y_now()) - self._goalie_r - self.sim_params.ball.radius_m
        )
        return gap >= self.skill.goalie_clearance_m

    def _goal_reason(self, crossing_y: float) -> str:
        return "success" if self.clears_goalie(crossing_y) else "too_close_to_goalie"

    def _outcome(self, kick_reward, reason, crossing_y):
        success = reason == "success"
        return (1.0 if success else -1.0), True, reason, crossing_y, success

    def _timeout_reward(self) -> float:
        return -1.0


SPEC = SkillSpec(
    name="shoot-goalie",
    env_id="SSL/ShootGoalie-v0",
    env=ShootGoalieEnv,
    observation=ShootGoalieObs,
    actions=("omega", "kick"),
    obs_scales=SHOOT_GOALIE_SCALES,
    demo_action=None,  # paper §III-C: none
    paper_rows=paper.PAPER_SKILLS["shoot-goalie"].rows,
    real_robot=paper.PAPER_SKILLS["shoot-goalie"].real_robot,
)
