"""The paper's three skills as Gymnasium environments, their demonstrations and batched stepping."""

from benchmark.errors import BadInput
from benchmark.skills.base import SkillParams, SSLSkillEnv
from benchmark.skills.go_to_ball import GoToBallEnv, go_to_ball_distance_reward
from benchmark.skills.shoot_goalie import ShootGoalieEnv
from benchmark.skills.turn_and_shoot import TurnAndShootEnv

SKILLS = {
    "go-to-ball": ("SSL/GoToBall-v0", GoToBallEnv),
    "turn-and-shoot": ("SSL/TurnAndShoot-v0", TurnAndShootEnv),
    "shoot-goalie": ("SSL/ShootGoalie-v0", ShootGoalieEnv),
}


def skill_class(skill: str) -> type[SSLSkillEnv]:
    """The environment class of a skill name (``go-to-ball``) or id (``SSL/GoToBall-v0``)."""
    for name, (env_id, cls) in SKILLS.items():
        if skill in (name, env_id):
            return cls
    raise BadInput(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")


__all__ = [
    "SKILLS",
    "GoToBallEnv",
    "SSLSkillEnv",
    "ShootGoalieEnv",
    "SkillParams",
    "TurnAndShootEnv",
    "go_to_ball_distance_reward",
    "skill_class",
]
