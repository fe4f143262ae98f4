"""Hand-coded STP skills, as a strong SSL team would write them. They read observations only."""

from pathlib import Path

from baselines.family import Family
from baselines.handcoded.go_to_ball import GoToBallHandcoded, GoToBallParams
from baselines.handcoded.shoot_goalie import (
    ShootGoalieHandcoded,
    ShootGoalieParams,
    ShootMovingGoalieHandcoded,
)
from baselines.handcoded.turn_and_shoot import (
    FIRST_GUESS,
    TurnAndShootHandcoded,
    TurnAndShootParams,
    load_params,
)
from benchmark.core.errors import BadInput
from benchmark.core.paths import ROBUST_PARAMS, TUNED_PARAMS

_FIRST_GUESSES = {
    "go-to-ball": GoToBallHandcoded,
    "turn-and-shoot": lambda: TurnAndShootHandcoded(FIRST_GUESS),
    "shoot-goalie": ShootGoalieHandcoded,
    "shoot-moving-goalie": ShootMovingGoalieHandcoded,
}


def make_handcoded(skill: str, **_):
    if skill not in _FIRST_GUESSES:
        raise BadInput(f"no hand-coded skill for {skill}; it has {', '.join(_FIRST_GUESSES)}")
    return _FIRST_GUESSES[skill]()


def make_handcoded_robust(skill: str, policy: str | None = None, *, root: Path, **_):
    """The thresholds tuned over randomised worlds (turn-and-shoot, like the fine-tuned one),
    shipped under the record ``root``."""
    if skill != "turn-and-shoot":
        raise BadInput(f"handcoded-robust exists for turn-and-shoot only, not {skill}")
    return TurnAndShootHandcoded(load_params(policy or root / ROBUST_PARAMS))


def make_handcoded_tuned(skill: str, policy: str | None = None, *, root: Path, **_):
    """The fine-tuned variant exists for turn-and-shoot only (paper Table II), shipped under
    the record ``root``."""
    if skill != "turn-and-shoot":
        raise BadInput(f"handcoded-tuned exists for turn-and-shoot only, not {skill}")
    return TurnAndShootHandcoded(load_params(policy or root / TUNED_PARAMS))


FAMILIES = (
    Family(
        name="handcoded",
        make=make_handcoded,
        about="hand-coded STP skills (first guess)",
        skills=tuple(_FIRST_GUESSES),
        protocol=True,
    ),
    Family(
        name="handcoded-tuned",
        make=make_handcoded_tuned,
        about="the fine-tuned hand-coded turn-and-shoot (paper Table II)",
        takes_policy=True,
        skills=("turn-and-shoot",),
    ),
    Family(
        name="handcoded-robust",
        make=make_handcoded_robust,
        about="the hand-coded turn-and-shoot tuned over randomised worlds (ours)",
        takes_policy=True,
        skills=("turn-and-shoot",),
        protocol=True,
    ),
)

__all__ = [
    "FAMILIES",
    "GoToBallHandcoded",
    "GoToBallParams",
    "ShootGoalieHandcoded",
    "ShootGoalieParams",
    "TurnAndShootHandcoded",
    "TurnAndShootParams",
    "make_handcoded",
    "make_handcoded_robust",
    "make_handcoded_tuned",
]
