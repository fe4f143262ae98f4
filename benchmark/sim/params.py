"""Physical parameters of the simulator and the three fidelity profiles (design §2–§3).

Every number the simulator uses lives here, with its source. ``make_params(profile)`` builds the
complete parameter set of a named profile; the simulator never reads a literal of its own.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from dataclasses import field as dc_field

PROFILES = (
    "ideal",
    "default",
    "reality-gap",
    "gap-vision",
    "gap-latency",
    "gap-ball",
    "gap-accel",
    "gap-dribbler",
    "gap-kick",
    "gap-loss",
)
TABLE_PROFILES = (
    "default",
    "reality-gap",
)  # the profiles Tables II, III and the reality-gap table report


@dataclass(frozen=True)
class FieldParams:
    """SSL Division A geometry, 2018 rules; the attacked goal is at x = +length/2."""

    length_m: float = 12.0  # SSL rules 2018, Div A
    width_m: float = 9.0  # SSL rules 2018, Div A
    runoff_m: float = 0.3  # SSL rules 2018: lines to boundary wall
    goal_width_m: float = 1.2  # SSL rules 2018, Div A (inner)
    goal_depth_m: float = 0.18  # SSL rules 2018, Div A (inner)
    goal_wall_m: float = 0.02  # SSL rules 2018, Div A
    defense_length_m: float = 1.2  # SSL rules 2018, Div A (defense area 2.4 x 1.2 m)
    defense_width_m: float = 2.4
    boundary_wall_m: float = 0.02  # ours: same thickness as the goal walls

    @property
    def half_length_m(self) -> float:
        return self.length_m / 2

    @property
    def half_width_m(self) -> float:
        return self.width_m / 2

    @property
    def goal_half_width_m(self) -> float:
        return self.goal_width_m / 2


@dataclass(frozen=True)
class RobotParams:
    """One omnidirectional SSL robot and its low-level velocity controller."""

    radius_m: float = 0.09  # SSL rules: diameter 180 mm
    front_m: float = 0.073  # grSim: flat front face 73 mm from the centre
    mass_kg: float = 2.2  # rSim
    max_speed_mps: float = 2.5  # ER-Force 2020, TIGERs
    max_accel_mps2: float = 3.0  # ER-Force 2020, TIGERs
    max_brake_mps2: float = 6.0  # ER-Force 2020, TIGERs
    max_omega_radps: float = 10.0  # rSoccer, TIGERs, grSim
    max_alpha_radps2: float = 50.0  # rSoccer, TIGERs, grSim
    elasticity: float = 0.5  # grSim-like: ball-robot restitution (ball's own is 1)
    friction: float = 0.3  # ours: surface friction of the robot's shell
    arc_vertices: int = 16  # ours: polygon approximation of the round back


@dataclass(frozen=True)
class BallParams:
    """An orange golf ball on carpet: two-phase deceleration (slide, then roll)."""

    radius_m: float = 0.0215  # SSL rules
    mass_kg: float = 0.046  # SSL rules
    slide_decel_mps2: float = 2.5  # ER-Force, measured on real carpet
    roll_decel_mps2: float = 0.3  # ER-Force, measured on real carpet
    slide_to_roll_ratio: float = 0.6  # ER-Force: rolling starts at 0.6 x launch speed
    wall_elasticity: float = 0.6  # grSim-like: ball-wall restitution
    friction: float = 0.3  # ours: ball-surface friction in collisions


@dataclass(frozen=True)
class DribblerParams:
    """A force-limited dribbler: it can hold the ball, never glue it."""

    width_m: float = 0.08  # grSim, ER-Force: centred on the front face
    max_accel_mps2: float = 5.0  # TIGERs dribbler specs: at full strength
    contact_tolerance_m: float = 0.005  # ours: gap face-ball that still counts as touching
    pull_in_speed_mps: float = 0.2  # ours: how fast the spinning bar draws the ball to the face


@dataclass(frozen=True)
class KickerParams:
    max_speed_mps: float = 6.5  # SSL rules 2018
    speed_rel_sigma: float = 0.0  # reality-gap only: relative kick-speed noise
    direction_sigma_rad: float = 0.0  # reality-gap only: kick-direction noise


@dataclass(frozen=True)
class FidelityParams:
    """What a profile adds on top of the physics: vision noise, latency, lost commands."""

    robot_position_sigma_m: float = 0.0
    ball_position_sigma_m: float = 0.0
    heading_sigma_rad: float = 0.0
    latency_steps: int = 0
    command_loss_prob: float = 0.0


@dataclass(frozen=True)
class TimingParams:
    control_hz: int = 60  # SSL vision ~60 Hz
    substeps: int = 4  # 240 Hz physics
    solver_iterations: int = 10  # pymunk default, written down
    collision_slop_m: float = 0.0005  # ours: pymunk's default 0.1 assumes pixels, not metres
    # ours: near a goal a fast ball takes finer substeps, at most this far each, so that the
    # 0.02 m posts cannot be slipped past (discrete collisions need travel << post + ball radius)
    goal_zone_m: float = 0.25
    goal_zone_max_ball_travel_m: float = 0.005

    @property
    def control_dt_s(self) -> float:
        return 1.0 / self.control_hz


@dataclass(frozen=True)
class SimParams:
    profile: str = "ideal"
    field: FieldParams = dc_field(default_factory=FieldParams)
    robot: RobotParams = dc_field(default_factory=RobotParams)
    ball: BallParams = dc_field(default_factory=BallParams)
    dribbler: DribblerParams = dc_field(default_factory=DribblerParams)
    kicker: KickerParams = dc_field(default_factory=KickerParams)
    fidelity: FidelityParams = dc_field(default_factory=FidelityParams)
    timing: TimingParams = dc_field(default_factory=TimingParams)


# ER-Force simulator's "Realistic" preset (design §3).
_DEFAULT_FIDELITY = FidelityParams(
    robot_position_sigma_m=0.0013,
    ball_position_sigma_m=0.0014,
    heading_sigma_rad=0.01,
    latency_steps=2,
)

# design §3: the stand-in for the paper's real-robot runs; never trained on.
REALITY_GAP_NOISE_FACTOR = 2.0
REALITY_GAP_LATENCY_STEPS = 4
REALITY_GAP_BALL_DECEL_FACTOR = 1.3
REALITY_GAP_ROBOT_ACCEL_FACTOR = 0.8  # applied to linear accel, brake and angular accel
REALITY_GAP_DRIBBLER_MPS2 = 4.0
REALITY_GAP_KICK_SPEED_SIGMA = 0.05
REALITY_GAP_KICK_DIRECTION_SIGMA_RAD = 0.02
REALITY_GAP_COMMAND_LOSS = 0.03


def _scaled(params: SimParams, part: str, names: tuple[str, ...], factor: float) -> SimParams:
    group = getattr(params, part)
    changes = {n: getattr(group, n) * factor for n in names}
    return dataclasses.replace(params, **{part: dataclasses.replace(group, **changes)})


def _set(params: SimParams, part: str, **values) -> SimParams:
    return dataclasses.replace(
        params, **{part: dataclasses.replace(getattr(params, part), **values)}
    )


# The reality gap, one perturbation at a time (design §3): each changes `default` in the named
# fields only, and all of them together are `reality-gap`.
PERTURBATIONS = {
    "gap-vision": lambda p: _scaled(
        p,
        "fidelity",
        ("robot_position_sigma_m", "ball_position_sigma_m", "heading_sigma_rad"),
        REALITY_GAP_NOISE_FACTOR,
    ),
    "gap-latency": lambda p: _set(p, "fidelity", latency_steps=REALITY_GAP_LATENCY_STEPS),
    "gap-ball": lambda p: _scaled(
        p, "ball", ("slide_decel_mps2", "roll_decel_mps2"), REALITY_GAP_BALL_DECEL_FACTOR
    ),
    "gap-accel": lambda p: _scaled(
        p,
        "robot",
        ("max_accel_mps2", "max_brake_mps2", "max_alpha_radps2"),
        REALITY_GAP_ROBOT_ACCEL_FACTOR,
    ),
    "gap-dribbler": lambda p: _set(p, "dribbler", max_accel_mps2=REALITY_GAP_DRIBBLER_MPS2),
    "gap-kick": lambda p: _set(
        p,
        "kicker",
        speed_rel_sigma=REALITY_GAP_KICK_SPEED_SIGMA,
        direction_sigma_rad=REALITY_GAP_KICK_DIRECTION_SIGMA_RAD,
    ),
    "gap-loss": lambda p: _set(p, "fidelity", command_loss_prob=REALITY_GAP_COMMAND_LOSS),
}
PERTURBATION_PROFILES = tuple(PERTURBATIONS)


def make_params(profile: str = "default") -> SimParams:
    """The parameter set of a fidelity profile: ``ideal``, ``default``, ``reality-gap``, or one
    reality-gap perturbation on ``default`` (``gap-vision``, ``gap-latency``, ...)."""
    if profile == "ideal":
        return SimParams(profile="ideal")
    default = SimParams(profile="default", fidelity=_DEFAULT_FIDELITY)
    if profile == "default":
        return default
    if profile == "reality-gap":
        params = dataclasses.replace(default, profile="reality-gap")
        for perturb in PERTURBATIONS.values():
            params = perturb(params)
        return params
    if profile in PERTURBATIONS:
        return PERTURBATIONS[profile](dataclasses.replace(default, profile=profile))
    raise ValueError(f"unknown profile {profile!r}; choose one of {', '.join(PROFILES)}")
