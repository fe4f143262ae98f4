"""Controller names as the command line knows them, resolved to controller objects."""

from __future__ import annotations

from collections.abc import Callable

from baselines.base import Controller, RandomController, ScriptedController
from baselines.cmaes import make_cmaes
from baselines.handcoded import make_handcoded, make_handcoded_tuned
from benchmark.skills import SKILLS

_FACTORIES: dict[str, Callable[..., Controller]] = {
    "random": lambda skill, **_: RandomController(skill),
    "scripted": lambda skill, **_: ScriptedController(skill),
    "handcoded": make_handcoded,
    "handcoded-tuned": make_handcoded_tuned,
    "cmaes": make_cmaes,
}


def controller_names() -> list[str]:
    return list(_FACTORIES)


def register(name: str, factory: Callable[..., Controller]) -> None:
    _FACTORIES[name] = factory


def make_controller(
    name: str, skill: str, policy: str | None = None, training_seed: int | None = None
) -> Controller:
    """A controller by name for a skill; learned families take a policy file or training seed."""
    if skill not in SKILLS:
        raise ValueError(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")
    if name not in _FACTORIES:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(_FACTORIES)}")
    return _FACTORIES[name](skill, policy=policy, training_seed=training_seed)
