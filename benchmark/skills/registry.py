"""The registered skills by name: ``SKILLS`` maps each name to its ``SkillSpec``.

``benchmark.skills.register_skill`` adds one (and its Gymnasium id); everything that iterates
over skills reads this mapping, so a registered skill reaches the harness and the tables.
"""

from __future__ import annotations

from benchmark.core.errors import BadInput
from benchmark.skills.spec import SkillSpec

SKILLS: dict[str, SkillSpec] = {}


def skill_spec(skill: str) -> SkillSpec:
    """The spec of a skill name (``go-to-ball``) or id (``SSL/GoToBall-v0``)."""
    for spec in SKILLS.values():
        if skill in (spec.name, spec.env_id):
            return spec
    raise BadInput(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")


def skill_class(skill: str) -> type:
    """The environment class of a skill name or id."""
    return skill_spec(skill).env
