"""Hand-coded STP skills, as a strong SSL team would write them. They read observations only."""

from baselines.handcoded.go_to_ball import GoToBallHandcoded, GoToBallParams
from baselines.handcoded.shoot_goalie import ShootGoalieHandcoded, ShootGoalieParams
from baselines.handcoded.turn_and_shoot import (
    FIRST_GUESS,
    TurnAndShootHandcoded,
    TurnAndShootParams,
    load_params,
)
from benchmark.errors import BadInput
from benchmark.paths import TUNED_PARAMS_PATH


def make_handcoded(skill: str, **_):
    if skill == "go-to-ball":
        return GoToBallHandcoded()
    if skill == "turn-and-shoot":
        return TurnAndShootHandcoded(FIRST_GUESS)
    return ShootGoalieHandcoded()


def make_handcoded_tuned(skill: str, policy: str | None = None, **_):
    """The fine-tuned variant exists for turn-and-shoot only (paper Table II)."""
    if skill != "turn-and-shoot":
        raise BadInput(f"handcoded-tuned exists for turn-and-shoot only, not {skill}")
    return TurnAndShootHandcoded(load_params(policy or TUNED_PARAMS_PATH))


__all__ = [
    "GoToBallHandcoded",
    "GoToBallParams",
    "ShootGoalieHandcoded",
    "ShootGoalieParams",
    "TurnAndShootHandcoded",
    "TurnAndShootParams",
    "make_handcoded",
    "make_handcoded_tuned",
]
