"""The registered controller families, and controllers from outside the benchmark.

``make_controller(name, skill)`` resolves, in order: a registered family (``register``), a
``package.module:factory`` reference, or an installed package's entry point in the group
``ssl_benchmark.controllers``. An outside factory is a callable taking the skill name and
returning a controller (``baselines.base.Controller``). An option a controller does not take is
an error, never silently ignored.

An installed package can add whole families (trained, shipped and tabled like the built-in
ones) through the entry-point group ``ssl_benchmark.families``, each entry a ``Family``.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import sys
from collections.abc import Mapping
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from baselines import cmaes, ddpg, handcoded, plays, sac, td3
from baselines.actor_critic import best_mode
from baselines.base import Controller, RandomController, ScriptedController, check_controller
from baselines.family import Family
from baselines.sac.policy import load_sac_actor
from benchmark.core.errors import BadInput
from benchmark.core.paths import results_dir
from benchmark.skills import SKILLS

ENTRY_POINT_GROUP = "ssl_benchmark.controllers"
FAMILY_ENTRY_POINTS = "ssl_benchmark.families"

_FAMILIES: dict[str, Family] = {}
_SHOWN: dict[str, Any] = {}
_ENTRY_POINTS_LOADED = False


def register(family: Family, shown: Any = None) -> None:
    """Make a family known to the command line, the harness, the tables and the check;
    ``shown`` (a ``benchmark.reports.presentation.Shown``) is how the reports show it, kept
    here for them and never read below them."""
    if family.name in _FAMILIES and _FAMILIES[family.name] != family:
        raise ValueError(f"family {family.name!r} is already registered")
    if ":" in family.name or "-seed" in family.name:
        raise ValueError(f"family name {family.name!r} may hold neither ':' nor '-seed'")
    _FAMILIES[family.name] = family
    if shown is not None:
        _SHOWN[family.name] = shown


def presentation(name: str) -> Any:
    """What a family's registration said of how the reports show it, or None."""
    _registered()
    return _SHOWN.get(name)


def _registered() -> dict[str, Family]:
    """The registered families: the built-in ones, and on first use the entry points' (an
    outside package's families load when the registry is first asked, not at import)."""
    global _ENTRY_POINTS_LOADED
    if not _ENTRY_POINTS_LOADED:
        _ENTRY_POINTS_LOADED = True
        register(_scripted())  # built-in, but it reads the skills, an installed package's too
        for entry in entry_points(group=FAMILY_ENTRY_POINTS):
            loaded = entry.load()  # a Family, or a (Family, Shown) pair
            register(*loaded) if isinstance(loaded, tuple) else register(loaded)
    return _FAMILIES


def _scripted() -> Family:
    return Family(
        "scripted",
        lambda skill, **_: ScriptedController(skill),
        about="the paper's demonstration action, always (skills with demonstrations)",
        skills=tuple(name for name, spec in SKILLS.items() if spec.demo_action is not None),
    )


def families() -> list[Family]:
    """Every registered family, in registration order (the tables' column order)."""
    return list(_registered().values())


def learned_families() -> list[Family]:
    """The families that train and ship runs of their own (not one that plays another's)."""
    return [f for f in _registered().values() if f.trains]


def family(name: str) -> Family:
    if name not in _registered():
        raise BadInput(f"unknown family {name!r}; choose one of {', '.join(_registered())}")
    return _registered()[name]


def never_plays(name: str, skill: str) -> str | None:
    """Why a registered family can never have a cell of ``skill`` (no controller for it, or,
    for a learned one, no config its runs could train with), or None: it can, or the name is
    not a registered family (an outside controller says for itself, when it is made)."""
    fam = _registered().get(name)
    if fam is None:
        return None
    if not fam.has_skill(skill):
        return f"{name} has no controller for {skill}"
    trains = _registered().get(fam.runs_family)
    if fam.composition:  # a play: its runs are those of the skills it composes
        return None
    if fam.learned and trains is not None and trains.config is not None:
        if not trains.has_skill(skill):
            return f"{trains.name} trains no {skill} run"
        try:
            trains.config(skill=skill).resolved()
        except BadInput:
            return f"{trains.name} has no {skill} settings (its config does not resolve)"
    return None


def controller_names() -> list[str]:
    return list(_registered())


def is_learned(name: str) -> bool:
    return name in _registered() and _registered()[name].learned


def outside_names() -> list[str]:
    """The controllers installed packages offer through the entry-point group."""
    return sorted(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))


def is_play(name: str) -> bool:
    """Whether ``name`` is a play: a family composed of other skills' controllers."""
    return name in _registered() and bool(_registered()[name].composition)


def is_outside(name: str) -> bool:
    """Whether ``name`` is an outside controller (``module:factory`` or an entry point)."""
    return name not in _registered() and (":" in name or name in outside_names())


# A declared row name is a file name on every OS, and cannot be read back as a learned run.
_ROW_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def declared_name(controller: object, reference: str) -> str | None:
    """The table row an outside controller declares (its optional ``name``), checked, or None.

    The name must be file-safe (letters, digits, ``_ . -``; at most 64), hold no ``-seed``, and
    be neither a registered family nor an entry point: it names the controller's per-episode
    files, and ``reproduce-tables`` finds ``reference`` again from them."""
    name = getattr(controller, "name", None)
    if name is None or name == reference:
        return None
    if not isinstance(name, str) or not _ROW_NAME.fullmatch(name) or "-seed" in name:
        raise BadInput(
            f"{reference}: its name {name!r} must be 1-64 letters, digits, '_', '.' or '-' "
            "(starting with a letter or digit) without '-seed'"
        )
    if name in _registered() or name in outside_names():
        raise BadInput(f"{reference}: its name {name!r} is already a controller's")
    return name


def _signature(fn) -> str:
    try:
        return str(inspect.signature(fn))
    except (TypeError, ValueError):  # a builtin or C callable: no signature to read
        return "unknown"


def _takes_one_argument(fn) -> bool:
    """Whether ``fn(skill)`` binds (a callable whose signature cannot be read is given the
    benefit of the doubt)."""
    try:
        inspect.signature(fn).bind("go-to-ball")
    except TypeError:
        return False
    except ValueError:
        return True
    return True


def _outside_factory(name: str):
    if ":" in name:
        module, _, attr = name.partition(":")
        if str(Path.cwd()) not in sys.path and "" not in sys.path:
            sys.path.append(str(Path.cwd()))  # as ``python -m`` does, for the ssl-bench script
        try:
            factory = importlib.import_module(module)
            for part in attr.split("."):
                factory = getattr(factory, part)
        except (ImportError, AttributeError) as err:
            raise BadInput(f"--controller {name}: cannot import it ({err})") from None
        return factory
    found = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == name]
    if not found:
        known = [*_registered(), *outside_names()]
        raise BadInput(
            f"unknown controller {name!r}; choose one of {', '.join(known)}, or give "
            "package.module:factory"
        )
    return found[0].load()


def make_controller(
    name: str,
    skill: str,
    policy: str | None = None,
    training_seed: int | None = None,
    root: Path | None = None,
) -> Controller:
    """A controller by name for a skill; learned families take a policy file or training seed,
    their shipped runs read from the record ``root`` (by default the repository's results/:
    the one place a family's files are looked up, so that no family reads a global)."""
    if skill not in SKILLS:
        raise BadInput(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")
    if training_seed is not None and training_seed < 0:
        raise BadInput(f"--training-seed must be >= 0, got {training_seed}")
    if name not in _registered():
        factory = _outside_factory(name)
        if policy is not None or training_seed is not None:
            raise BadInput(f"--policy and --training-seed do not apply to {name}")
        if not callable(factory):
            raise BadInput(f"--controller {name}: {factory!r} is not callable")
        if not _takes_one_argument(factory):
            raise BadInput(
                f"{name} must take the skill name: def {getattr(factory, '__name__', 'make')}"
                f"(skill: str) -> Controller (its signature is {_signature(factory)})"
            )
        controller = factory(skill)
        check_controller(controller, skill, name)
        declared_name(controller, name)  # a bad row name fails before any episode
        return controller
    entry = _registered()[name]
    if not entry.has_skill(skill):
        raise BadInput(f"{name} has no controller for {skill}; it has {', '.join(entry.skills)}")
    if policy is not None and not entry.takes_policy:
        raise BadInput(f"--policy does not apply to {name}: it reads no policy file")
    if training_seed is not None and not entry.learned:
        raise BadInput(f"--training-seed does not apply to {name}: it is not a learned family")
    root = results_dir() if root is None else root
    return entry.make(skill, policy=policy, training_seed=training_seed, root=root)


def play_stages() -> dict[str, str]:
    """The attack play's stages in order, each with the primitive skill that plays it."""
    return dict(plays.STAGE_SKILLS)


def recording_handoffs(controller: Controller) -> Controller:
    """The same play, also giving in each episode's notes the state each stage was first
    handed (``benchmark.skills.observations.HANDOFF_FIELDS``); BadInput if it is no play."""
    return plays.recording_handoffs(controller)


def composed_play(chosen: Mapping[str, str], root: Path | None = None) -> Controller:
    """The attack play of these cells (skill -> ``handcoded``, ``td3-seed2``) shipped under the
    record ``root`` (results/): what a play family builds, for a choice of primitives that is
    not one yet (``protocol.composition``)."""
    return plays.composed(make_controller, chosen, results_dir() if root is None else root)


def best_choice(path: Path) -> dict[str, str]:
    """play-best's chosen cell for each primitive, as ``composition.choose_best`` wrote it."""
    return plays.read_best_choice(path)


def demonstrator(skill: str) -> Controller:
    """The skill's hand-coded controller (its first table row's: the hand-coded play for
    attack), whose episodes are an actor-critic run's demonstrations under ``demo_source =
    handcoded``: handed to the trainer here, so that it never looks a controller up."""
    return make_controller(SKILLS[skill].rows[0].handcoded, skill)


def _demonstrated(family: Family) -> Family:
    return dataclasses.replace(family, trainer_options={"demonstrator": demonstrator})


for _family in (
    *handcoded.FAMILIES,
    _demonstrated(ddpg.FAMILY),
    cmaes.FAMILY,
    cmaes.DR_FAMILY,
    _demonstrated(td3.FAMILY),
    _demonstrated(td3.DR_FAMILY),
    _demonstrated(sac.FAMILY),
    sac.SAMPLED_FAMILY,
    *(best_mode(f) for f in (ddpg.FAMILY, td3.FAMILY, td3.DR_FAMILY)),
    best_mode(sac.FAMILY, load_sac_actor),
    *plays.families(make_controller),
    Family(
        "random",
        lambda skill, **_: RandomController(skill),
        about="uniform random actions: the floor",
        protocol=True,
    ),
):
    register(_family)
