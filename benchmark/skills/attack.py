"""``SSL/Attack-v0``: fetch a resting ball and score past the static goalie (ours; the paper's
three primitives composed into one task, §I and §V)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from benchmark.core.config import bounded, check_ranges
from benchmark.core.paper import PaperRow
from benchmark.sim.messages import CommandCol as C
from benchmark.skills.base import SkillParams
from benchmark.skills.batch import Decided, OneStepDecisions, limit_time
from benchmark.skills.go_to_ball import (
    batch_go_to_ball_features,
    go_to_ball_features,
    place_robot_and_ball,
)
from benchmark.skills.observations import (
    ATTACK_BOUNDS,
    ATTACK_FIELDS,
    ATTACK_SCALES,
    ATTACK_SHOOTING_EXTRA,
    AttackObs,
    float32_columns,
    with_observation_table,
)
from benchmark.skills.shoot_goalie import ShootGoalieEnv, goalie_features
from benchmark.skills.shooting import goal_features, shot_landings
from benchmark.skills.spec import SkillSpec


@dataclass(frozen=True)
class AttackParams:
    """The attack's own settings (ours; the rest are its primitives')."""

    time_limit_s: float = bounded(30.0, gt=0.0)
    """the sum of its primitives' limits: go-to-ball's, turn-and-shoot's and shoot-goalie's
    10 s each (design §4), so that a play of the three has each one's whole time"""
    dribble: float = bounded(1.0, ge=0.0, le=1.0)
    """the dribbler's strength, always on: shoot-goalie's convention (its action has no
    dribbler component, and a dribbler that is on catches the ball go-to-ball reaches)"""
    ball_clear_of_goalie_m: float = bounded(0.05, ge=0.0)
    """a starting ball lies at least this far from the goalie's silhouette (ours: the spawn
    of go-to-ball can put the ball inside the goalie, near the goal line)"""


@with_observation_table(ATTACK_FIELDS)
class AttackEnv(ShootGoalieEnv):
    """Attack: go to a resting ball, take it, turn and score past a static goalie (ours).

    ## Description
    Go-to-ball's start (the robot anywhere on the field, the ball at rest near it) with
    shoot-goalie's static goalie in the middle of the +x goal. The robot may drive and turn
    (go-to-ball's command) with its dribbler always on, and kick. It must score as
    shoot-goalie scores: the three primitives in one episode. A kick fires only when it
    reaches the robot (through the profile's latency) with the ball on the dribbler; once it
    fires the robot has no further say and the shot is played out, as in the shooting skills.

    ## Action Space
    ``Box(-1, 1, (4,))``: (vx, vy, omega, kick). The velocity command as go-to-ball's
    (robot frame, scaled by 2.5 m/s, 2.5 m/s, 10 rad/s); a kick is sent when a > 0, at
    a x 6.5 m/s, as shoot-goalie's.

    ## Observation Space
    ``Box(low, high, (27,))``, robot frame, from the profile's noisy vision; indices are named in
    ``benchmark.skills.observations.AttackObs``. It is the union of the primitives' fields:
    go-to-ball's fourteen, then the shooting skills' that go-to-ball lacks.
    ``ATTACK_VIEWS[skill]`` picks each primitive's own observation out of it, computed by the
    same code as in that primitive's environment (``go_to_ball_features``,
    ``goal_features``, ``goalie_features``).

    {observation table}

    ## Rewards
    Shoot-goalie's: +1 on success, -1 on failure (out of the field, blocked, missed, stopped,
    out of time), 0 otherwise. The task is its success; a learner gets demonstrations (of
    ``play-handcoded``) rather than a shaped reward.

    ## Starting State
    Go-to-ball's: the robot uniform on the field at least 0.3 m inside the lines, heading
    uniform, at rest; the ball at rest at a uniform distance in [0.5, 2.5] m and uniform bearing,
    inside the field and at least 0.05 m from the goalie. The goalie stands at (6, 0).

    ## Episode End
    Success: a kicked ball crosses the goal line inside the goal with shoot-goalie's clearance
    from the goalie. Failure: the ball leaves the field before a kick (a goal needs a kick),
    or a kicked ball misses, is blocked, passes too close to the goalie, leaves the field or
    stops. Truncated at 30 s (reward -1), also when a kicked ball is still rolling then.
    ``end_reason`` is one of ``success``, ``out_of_field``, ``missed``, ``blocked``,
    ``too_close_to_goalie``, ``ball_stopped``, ``timeout``. ``info`` holds ``success``,
    ``time_s`` and ``crossing_y`` as shoot-goalie's, and ``end_reason`` and ``is_success`` at the
    last step. Stepping after the end raises ``gymnasium.error.ResetNeeded``.

    ## Arguments
    ``gymnasium.make("SSL/Attack-v0", profile="default", render_mode=None)``: as
    ``SSL/GoToBall-v0``; ``attack_params`` an ``AttackParams``.

    ## Version History
    * v0: the initial version (ours).
    """

    kick_index = 3
    one_step_decisions = False  # a kick that fires plays its shot out
    plays_on_batched_world = True
    # the faster (docs/performance.md): its episodes drive for seconds, as go-to-ball's do
    harness_world = "batched"

    def __init__(
        self,
        profile: str = "default",
        render_mode: str | None = None,
        attack_params: AttackParams | None = None,
        skill_params: SkillParams | None = None,
    ):
        params = attack_params or AttackParams()
        check_ranges(params, "attack_params")
        skill = dataclasses.replace(skill_params or SkillParams(), time_limit_s=params.time_limit_s)
        super().__init__(profile, render_mode, skill_params=skill)
        self.attack_params = params
        r = self.sim_params.robot
        self._scale = (r.max_speed_mps, r.max_speed_mps, r.max_omega_radps)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.observation_space = spaces.Box(*ATTACK_BOUNDS, dtype=np.float32)

    def _place(self, options: dict[str, Any]) -> None:
        clear = self.attack_params.ball_clear_of_goalie_m
        gap = self._goalie_r + self.sim_params.ball.radius_m + clear
        place_robot_and_ball(self, ball_clear_of=(self._goalie_x, self.goalie_y_m, gap))
        self.world.place_goalie(self.goalie_y_m)

    def _observe(self) -> np.ndarray:
        m = self.world.observe()
        shooting = goal_features(m, self.field)
        shooting += goalie_features(m, self._goalie_x, self.goalie_y_m, self._goalie_r)
        extra = [shooting[i] for i in ATTACK_SHOOTING_EXTRA]
        return np.array(go_to_ball_features(m, self.field) + extra, dtype=np.float32)

    def _act(self, a: list[float]):
        w = self.world
        sx, sy, sw = self._scale
        kick = a[3] * self._max_kick if a[3] > 0.0 else 0.0
        w.command(a[0] * sx, a[1] * sy, a[2] * sw, self.attack_params.dribble, kick)
        # a ball pushed against the goalie while the robot fetches it is not a blocked shot: only
        # a touch from the step the kick fires in (at the step's start) on counts
        w.ball_touched_goalie = False
        self._world_step()
        if w.kicked:
            return self._fly(0.0)
        bx, by = w.ball_position()
        if abs(bx) > self.field.half_length_m or abs(by) > self.field.half_width_m:
            return self._outcome(None, "out_of_field", None)
        return 0.0, False, None, None, False

    # -- the same decisions for many scenes of a BatchedWorld (benchmark.skills.batch) -------

    def batch_decisions(self, world, envs: list) -> AttackDecisions:
        return AttackDecisions(self, world)

    def batch_commands(self, a: np.ndarray) -> np.ndarray:
        """``_act``'s world commands (vx, vy, omega, dribble, kick) for clipped actions."""
        sx, sy, sw = self._scale
        out = np.empty((len(a), 5))
        out[:, C.VX_MPS] = a[:, 0] * sx
        out[:, C.VY_MPS] = a[:, 1] * sy
        out[:, C.OMEGA_RADPS] = a[:, 2] * sw
        out[:, C.DRIBBLE] = self.attack_params.dribble
        out[:, C.KICK_SPEED_MPS] = np.where(a[:, 3] > 0.0, a[:, 3] * self._max_kick, 0.0)
        return out

    def batch_observe(self, m: np.ndarray) -> np.ndarray:
        """``_observe`` for measurement rows, bit for bit (its primitives' batch columns)."""
        shooting = self.batch_goal_features(m) + self.batch_goalie_features(m)
        extra = [shooting[i] for i in ATTACK_SHOOTING_EXTRA]
        return float32_columns(batch_go_to_ball_features(m, self.field) + extra)


class AttackDecisions(OneStepDecisions):
    """``AttackEnv._act`` over many scenes: a decision is one world step until a kick fires
    (sent through the latency, it does not stop the robot deciding); its scene is then busy
    while the ball flies to its outcome, the robot commanded still (``_fly``'s checks, in its
    order: ``shot_landings``)."""

    def __init__(self, env: AttackEnv, world):
        super().__init__(env, world)
        self.flying = np.zeros(world.n, dtype=bool)

    @property
    def deciding(self) -> np.ndarray:
        return ~self.flying

    def start(self, scene: int) -> None:
        self.flying[scene] = False

    def decide(self, scenes: np.ndarray, actions: np.ndarray) -> None:
        self.world.command(self.env.batch_commands(actions), scenes)
        # as _act: only a touch from the step the kick fires in on counts as blocking
        self.world.ball_touched_goalie[scenes] = False

    def after_step(self, scenes: np.ndarray) -> Decided:
        env, w = self.env, self.world
        n = len(scenes)
        late = w.time_s[scenes] >= env.skill.time_limit_s - 1e-9
        deciding = ~self.flying[scenes]
        kicked = deciding & w.kicked[scenes]
        flying = self.flying[scenes] | kicked
        landed, why, crossing_y = shot_landings(env, w, scenes, flying, late)
        bx, by = w.state[scenes, 6], w.state[scenes, 7]
        hx, hy = env.field.half_length_m, env.field.half_width_m
        out = deciding & ~kicked & ((np.abs(bx) > hx) | (np.abs(by) > hy))
        why[out] = "out_of_field"

        reward = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        success = np.zeros(n, dtype=bool)
        reason = np.full(n, "", dtype=object)
        for j in (out | landed).nonzero()[0]:
            kick_reward = None if out[j] else 0.0
            y = None if np.isnan(crossing_y[j]) else float(crossing_y[j])
            reward[j], terminated[j], reason[j], _, success[j] = env._outcome(
                kick_reward, why[j], y
            )

        if kicked.any():  # _fly's command(0, 0, 0), in force while the ball flies
            w.command(np.zeros((int(kicked.sum()), 5)), scenes[kicked])
        self.flying[scenes] = flying & ~landed
        decided = (deciding & ~kicked) | landed
        d = decided.nonzero()[0]
        return limit_time(
            env, w, scenes[d], reward[d], terminated[d], success[d], reason[d], crossing_y[d]
        )


SPEC = SkillSpec(
    name="attack",
    env_id="SSL/Attack-v0",
    env=AttackEnv,
    observation=AttackObs,
    actions=("vx", "vy", "omega", "kick"),
    obs_scales=ATTACK_SCALES,
    demo_action=None,  # demonstrations are play-handcoded's episodes
    # ours: one row, whose hand-coded controller is the hand-coded play
    paper_rows=(PaperRow("attack", "play-handcoded"),),
)
