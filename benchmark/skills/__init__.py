"""The paper's three skills and ours (shoot-moving-goalie, attack) as Gymnasium environments,
their specs, demonstrations and batched stepping. ``register_skill`` is the one line a new
skill needs; an installed package can also offer skills through the entry-point group
``ssl_benchmark.skills`` (each a ``SkillSpec``), loaded when ``SKILLS`` is first read (its
Gymnasium id is registered then too), not when ``benchmark`` is imported. ``rollout`` plays a
controller's episodes on them, single or batched. The skills know no controller: they see
actions in and give observations out.

May import: ``benchmark.core`` and ``benchmark.sim``.
"""

from importlib.metadata import entry_points

import gymnasium

from benchmark.skills import attack, go_to_ball, shoot_goalie, shoot_moving_goalie, turn_and_shoot
from benchmark.skills.attack import AttackEnv, AttackParams
from benchmark.skills.base import SkillParams, SSLSkillEnv
from benchmark.skills.go_to_ball import GoToBallEnv, go_to_ball_distance_reward
from benchmark.skills.registry import SKILLS, skill_class, skill_spec
from benchmark.skills.shoot_goalie import ShootGoalieEnv
from benchmark.skills.shoot_moving_goalie import MovingGoalieParams, ShootMovingGoalieEnv
from benchmark.skills.spec import SkillSpec
from benchmark.skills.turn_and_shoot import TurnAndShootEnv
from benchmark.skills.vector import vector_entry_point


def register_skill(spec: SkillSpec) -> None:
    """Make a skill known to the harness, the trainers and the tables, and to Gymnasium."""
    if spec.name in SKILLS and SKILLS[spec.name] != spec:
        raise ValueError(f"skill {spec.name!r} is already registered")
    SKILLS[spec.name] = spec
    if spec.env_id not in gymnasium.registry:
        gymnasium.register(
            id=spec.env_id,
            entry_point=f"{spec.env.__module__}:{spec.env.__name__}",
            vector_entry_point=vector_entry_point(spec.name),
        )


def unregister_skill(name: str) -> None:
    """Forget a registered skill (a test's toy skill)."""
    spec = SKILLS.pop(name)
    gymnasium.registry.pop(spec.env_id, None)


SKILL_ENTRY_POINTS = "ssl_benchmark.skills"


def _register_installed() -> None:
    for entry in entry_points(group=SKILL_ENTRY_POINTS):
        register_skill(entry.load())


for _module in (go_to_ball, turn_and_shoot, shoot_goalie, shoot_moving_goalie, attack):
    register_skill(_module.SPEC)
SKILLS.load_later(_register_installed)  # an installed package's skills: on first read

__all__ = [
    "SKILLS",
    "AttackEnv",
    "AttackParams",
    "GoToBallEnv",
    "SSLSkillEnv",
    "MovingGoalieParams",
    "ShootGoalieEnv",
    "ShootMovingGoalieEnv",
    "SkillParams",
    "SkillSpec",
    "TurnAndShootEnv",
    "go_to_ball_distance_reward",
    "register_skill",
    "skill_class",
    "skill_spec",
    "unregister_skill",
]
