"""Controller names as the command line knows them, resolved to controller objects.

Each entry says which options it takes: a policy file, a training seed (a shipped run of a
learned family). An option a controller does not take is an error, never silently ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from baselines.base import Controller, RandomController, ScriptedController
from baselines.cmaes import make_cmaes
from baselines.ddpg import make_ddpg
from baselines.handcoded import make_handcoded, make_handcoded_tuned
from baselines.td3 import make_td3
from benchmark.errors import BadInput
from benchmark.skills import SKILLS


@dataclass(frozen=True)
class Entry:
    factory: Callable[..., Controller]
    takes_policy: bool = False
    """accepts ``policy=FILE``"""
    learned: bool = False
    """a learned family: its runs are named by training seed"""


_ENTRIES: dict[str, Entry] = {
    "random": Entry(lambda skill, **_: RandomController(skill)),
    "scripted": Entry(lambda skill, **_: ScriptedController(skill)),
    "handcoded": Entry(make_handcoded),
    "handcoded-tuned": Entry(make_handcoded_tuned, takes_policy=True),
    "cmaes": Entry(make_cmaes, takes_policy=True, learned=True),
    "ddpg": Entry(make_ddpg, takes_policy=True, learned=True),
    "td3": Entry(make_td3, takes_policy=True, learned=True),
}


def controller_names() -> list[str]:
    return list(_ENTRIES)


def is_learned(name: str) -> bool:
    return name in _ENTRIES and _ENTRIES[name].learned


def register(
    name: str, factory: Callable[..., Controller], takes_policy: bool = False, learned: bool = False
) -> None:
    _ENTRIES[name] = Entry(factory, takes_policy, learned)


def make_controller(
    name: str, skill: str, policy: str | None = None, training_seed: int | None = None
) -> Controller:
    """A controller by name for a skill; learned families take a policy file or training seed."""
    if skill not in SKILLS:
        raise BadInput(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")
    if name not in _ENTRIES:
        raise BadInput(f"unknown controller {name!r}; choose one of {', '.join(_ENTRIES)}")
    entry = _ENTRIES[name]
    if policy is not None and not entry.takes_policy:
        raise BadInput(f"--policy does not apply to {name}: it reads no policy file")
    if training_seed is not None and not entry.learned:
        raise BadInput(f"--training-seed does not apply to {name}: it is not a learned family")
    if training_seed is not None and training_seed < 0:
        raise BadInput(f"--training-seed must be >= 0, got {training_seed}")
    return entry.factory(skill, policy=policy, training_seed=training_seed)
