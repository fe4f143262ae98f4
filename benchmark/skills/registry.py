"""The registered skills by name: ``SKILLS`` maps each name to its ``SkillSpec``.

``benchmark.skills.register_skill`` adds one (and its Gymnasium id); everything that iterates
over skills reads this mapping, so a registered skill reaches the harness and the tables.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from benchmark.core.errors import BadInput
from benchmark.skills.spec import SkillSpec


class _Skills(dict):
    """The registered skills. An installed package's (``load_later``) join when the mapping
    is first read, not when ``benchmark`` is imported: a broken or slow plug-in costs nothing
    to a command that never asks for a skill."""

    def __init__(self) -> None:
        super().__init__()
        self._later: Callable[[], None] | None = None

    def load_later(self, load: Callable[[], None]) -> None:
        self._later = load

    def _load(self) -> None:
        load, self._later = self._later, None  # first: a plug-in that reads SKILLS loads once
        if load is not None:
            load()

    def __getitem__(self, name: str) -> SkillSpec:
        self._load()
        return super().__getitem__(name)

    def __contains__(self, name: object) -> bool:
        self._load()
        return super().__contains__(name)

    def __iter__(self) -> Iterator[str]:
        self._load()
        return super().__iter__()

    def __len__(self) -> int:
        self._load()
        return super().__len__()

    def get(self, name: str, default=None):
        self._load()
        return super().get(name, default)

    def keys(self):
        self._load()
        return super().keys()

    def values(self):
        self._load()
        return super().values()

    def items(self):
        self._load()
        return super().items()


SKILLS: _Skills = _Skills()


def skill_spec(skill: str) -> SkillSpec:
    """The spec of a skill name (``go-to-ball``) or id (``SSL/GoToBall-v0``)."""
    for spec in SKILLS.values():
        if skill in (spec.name, spec.env_id):
            return spec
    raise BadInput(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")


def skill_class(skill: str) -> type:
    """The environment class of a skill name or id."""
    return skill_spec(skill).env
