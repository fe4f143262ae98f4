"""What a sweep trains: a declarative plan of runs, checked before any starts (``sweep``
plays them).

A plan is families × skills × training seeds with config overrides (default: every registered
learned family × its skills × seeds 1–5, fewer where ``PROTOCOL_FEWER_SEEDS`` says: the
protocol). A run folder is named from the family, skill and seed, plus a short hash of the
config fields the plan changes (``seed1-3f2a9c1b``), so two plans with different settings
never share a folder.

Plan files are TOML::

    name = "more-seeds"
    families = ["td3"]
    skills = ["turn-and-shoot"]
    seeds = [4, 5, 6]
    [overrides.td3]
    total_steps = 60000

A plan may instead list **variants**, each a family with its own overrides and a name, and a
``ship_to`` folder under results/ (``ABLATION_PLAN``, the turn-and-shoot ablation): its
runs train into ``runs/<plan>/<skill>/<family>-<variant>/seed<K>`` and ship, at the plan's own
budget, into ``results/<ship_to>/<family>-<variant>/seed<K>``. A variant whose overrides change
nothing is the family's protocol run, shipped by the protocol into ``results/policies/``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baselines.family import Family
from baselines.registry import family, learned_families
from benchmark.core.errors import BadInput
from benchmark.skills import SKILLS

PROTOCOL_SEEDS = (1, 2, 3, 4, 5)
# Where the protocol trains fewer seeds (issue 38), keyed "family" or "family/skill":
PROTOCOL_FEWER_SEEDS = {
    # up to 5,165 s a run on 2 cores, and 0 on two of its three skills at seeds 1-3
    "cmaes-dr": (1, 2, 3),
    # TD3 end to end on attack learned nothing at seeds 1-3 (never past 1/200 on validation);
    # two more runs would cost about 5 hours of a core
    "td3/attack": (1, 2, 3),
}
ABLATION_PLAN = Path(__file__).parent / "plans" / "ablation.toml"
BUDGET_STUDY_PLAN = Path(__file__).parent / "plans" / "budget-study.toml"
PLAN_KEYS = {
    "name",
    "families",
    "skills",
    "seeds",
    "fewer_seeds",
    "overrides",
    "tuning",
    "variants",
    "ship_to",
    "tensorboard",
}


@dataclass(frozen=True)
class Variant:
    """One arm of a plan's variants axis: a family trained with its own overrides."""

    family: str
    name: str
    """its label in folder names: ``<family>-<name>``"""
    overrides: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"{self.family}-{self.name}"


@dataclass(frozen=True)
class Plan:
    name: str = "protocol"
    families: tuple[str, ...] = ()
    """learned families (empty: every registered one)"""
    skills: tuple[str, ...] = ()
    """skills (empty: every skill each family has)"""
    seeds: tuple[int, ...] = PROTOCOL_SEEDS
    fewer_seeds: dict[str, tuple[int, ...]] = field(
        default_factory=lambda: dict(PROTOCOL_FEWER_SEEDS)
    )
    """the seeds a family (key ``family``) or one of its skills (``family/skill``) trains
    instead of ``seeds``: only those of them that ``seeds`` also lists (a plan file's are its
    own, none by default)"""
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    """config fields per family (key ``family``) or per one of its skills (``family/skill``,
    which wins over the family's), as the family's ``train`` flags take them"""
    tuning: bool = True
    """also run the hand-coded threshold sweep (``tune-handcoded``) into runs/"""
    variants: tuple[Variant, ...] = ()
    """families with overrides of their own, instead of ``families`` and ``overrides``"""
    ship_to: str | None = None
    """where a variants plan's runs ship, under results/"""
    tensorboard: str | None = None
    """a folder (relative to the root) under which each run of a family that tracks logs to
    TensorBoard, in ``<family>/<skill>/seed<K>`` as its run folder"""


@dataclass(frozen=True)
class Run:
    family: str
    skill: str
    seed: int
    overrides: dict[str, Any]
    folder: str
    """relative to the root: ``runs/<family>/<skill>/seed<K>[-<hash>]``"""
    ship_to: str | None = None
    """a variant's shipped folder relative to results/ (None: the protocol's policies/)"""
    tensorboard: str | None = None
    """its TensorBoard folder (relative to the root), if the plan keeps one"""

    @property
    def label(self) -> str:
        return f"{self.family} {self.skill} seed {self.seed}"


# Each plan key's TOML type, as the plan's one-line errors name it
PLAN_TYPES = {
    "name": (str, "a string"),
    "families": (list, "a list of family names"),
    "skills": (list, "a list of skill names"),
    "seeds": (list, "a list of whole numbers"),
    "fewer_seeds": (dict, 'a table of seed lists ("family" or "family/skill" = [1, 2, 3])'),
    "overrides": (dict, 'a table of tables, one per "family" or "family/skill"'),
    "tuning": (bool, "true or false"),
    "variants": (list, "an array of tables ([[variants]])"),
    "ship_to": (str, "a folder under results/"),
    "tensorboard": (str, "a folder"),
}


def _checked_keys(path: Path, data: dict[str, Any]) -> None:
    unknown = set(data) - PLAN_KEYS
    if unknown:
        raise BadInput(f"{path}: unknown plan keys {', '.join(sorted(unknown))}")
    for key, value in data.items():
        kind, what = PLAN_TYPES[key]
        if not isinstance(value, kind):
            raise BadInput(f"{path}: {key} must be {what}, got {value!r}")
    for key in ("families", "skills"):
        names = data.get(key, [])
        if not all(isinstance(n, str) for n in names):
            raise BadInput(f"{path}: {key} must be {PLAN_TYPES[key][1]}, got {names!r}")
        if len(set(names)) != len(names):
            raise BadInput(f"{path}: {key} names one twice: {names!r}")
    seeds = data.get("seeds", [])
    if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds):
        raise BadInput(f"{path}: seeds must be whole numbers >= 0, got {seeds!r}")
    if len(set(seeds)) != len(seeds):
        raise BadInput(f"{path}: seeds names one twice: {seeds!r} (each seed is one run folder)")
    for key, listed in data.get("fewer_seeds", {}).items():
        if not isinstance(listed, list) or not all(
            isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in listed
        ):
            raise BadInput(f"{path}: fewer_seeds.{key} must be a list of whole numbers >= 0")
    if not all(isinstance(v, dict) for v in data.get("overrides", {}).values()):
        raise BadInput(f"{path}: overrides must be {PLAN_TYPES['overrides'][1]}")


def load_plan(path: Path) -> Plan:
    """A plan file; BadInput (one line) for anything wrong in it: an unknown key, a value of
    the wrong type, a seed, skill or family named twice (``plan_runs`` checks the rest)."""
    if not path.is_file():
        raise BadInput(f"no plan file at {path}")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise BadInput(f"{path}: corrupt plan ({err})") from None
    _checked_keys(path, data)
    variants = []
    for v in data.get("variants", []):
        if not isinstance(v, dict) or set(v) - {"family", "name", "overrides"} or "name" not in v:
            raise BadInput(f"{path}: a variant is a table of family, name and overrides")
        if not isinstance(v.get("overrides", {}), dict):
            raise BadInput(f"{path}: a variant's overrides must be a table")
        variants.append(Variant(str(v.get("family")), str(v["name"]), dict(v.get("overrides", {}))))
    if variants and ("families" in data or "overrides" in data):
        raise BadInput(f"{path}: give variants or families and overrides, not both")
    if bool(variants) != ("ship_to" in data):
        raise BadInput(f"{path}: a plan with variants names where they ship (ship_to), and only it")
    return Plan(
        name=data.get("name", path.stem),
        families=tuple(data.get("families", ())),
        skills=tuple(data.get("skills", ())),
        seeds=tuple(data.get("seeds", PROTOCOL_SEEDS)),
        fewer_seeds={k: tuple(v) for k, v in data.get("fewer_seeds", {}).items()},
        overrides={k: dict(v) for k, v in data.get("overrides", {}).items()},
        tuning=data.get("tuning", False),
        variants=tuple(variants),
        ship_to=data.get("ship_to"),
        tensorboard=data.get("tensorboard"),
    )


def config_hash(overrides: dict[str, Any]) -> str:
    text = json.dumps(overrides, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def non_default(fam: Family, skill: str, seed: int, overrides: dict[str, Any]) -> dict:
    """The overrides that change the resolved config (one equal to the default changes none)."""
    base = dataclasses.asdict(fam.config(skill=skill, seed=seed).resolved())
    return {k: v for k, v in overrides.items() if base[k] != v}


def _default_skills(fam: Family) -> tuple[str, ...]:
    """The skills a plan that names none trains for a family: every skill it has a controller
    for and whose default config resolves. A family that takes any skill (DDPG, TD3, CMA-ES)
    still needs per-skill values (DDPG's table, CMA-ES's step size) that an outside skill
    lacks: such a skill is trained by a plan that names it and sets them, instead of the whole
    protocol being refused. The plan's overrides are checked on every run below."""
    out = []
    for skill in SKILLS:
        if not fam.has_skill(skill):
            continue
        try:
            fam.config(skill=skill).resolved()
        except BadInput:
            continue
        out.append(skill)
    return tuple(out)


def plan_runs(plan: Plan) -> list[Run]:
    """The plan's runs, each checked (family, skill, overrides in range) before any starts."""
    runs = _variant_runs(plan) if plan.variants else _family_runs(plan)
    if plan.tensorboard is None:
        return runs
    return [
        dataclasses.replace(
            r, tensorboard=str(Path(plan.tensorboard) / r.folder.removeprefix("runs/"))
        )
        if family(r.family).tracks
        else r
        for r in runs
    ]


def _family_runs(plan: Plan) -> list[Run]:
    fams = [family(n) for n in plan.families] if plan.families else learned_families()
    for fam in fams:
        _check_trains(fam)
    for name in plan.skills:
        if name not in SKILLS:
            raise BadInput(f"unknown skill {name!r}; choose one of {', '.join(SKILLS)}")
    for key in plan.overrides:
        name, _, skill = key.partition("/")
        if name not in {f.name for f in fams}:
            raise BadInput(f"overrides for {key}, which the plan does not train")
        if skill and skill not in SKILLS:
            raise BadInput(f"overrides for {key}: unknown skill {skill!r}")
    for key in plan.fewer_seeds:
        name, _, skill = key.partition("/")
        if name not in {f.name for f in learned_families()} or (skill and skill not in SKILLS):
            raise BadInput(f"fewer_seeds.{key}: not a learned family or family/skill")
    runs = []
    for fam in fams:
        skills = plan.skills or _default_skills(fam)
        for seed in plan.seeds:
            for skill in skills:
                if not fam.has_skill(skill):
                    raise BadInput(f"{fam.name} has no controller for {skill}")
                overrides = {
                    **plan.overrides.get(fam.name, {}),
                    **plan.overrides.get(f"{fam.name}/{skill}", {}),
                }
                _checked_overrides(fam, overrides)
                if seed not in seeds_of(plan, fam.name, skill):
                    continue
                fam.config(skill=skill, seed=seed, **overrides).resolved()  # fails here, not later
                changed = non_default(fam, skill, seed, overrides)
                suffix = f"-{config_hash(changed)}" if changed else ""
                folder = f"runs/{fam.name}/{skill}/seed{seed}{suffix}"
                runs.append(Run(fam.name, skill, seed, overrides, folder))
    return runs


def seeds_of(plan: Plan, name: str, skill: str) -> tuple[int, ...]:
    """The seeds the plan trains of one family's skill (``fewer_seeds``, most specific first)."""
    fewer = plan.fewer_seeds.get(f"{name}/{skill}", plan.fewer_seeds.get(name))
    return plan.seeds if fewer is None else tuple(s for s in plan.seeds if s in fewer)


def _check_trains(fam: Family) -> None:
    if not fam.learned:
        raise BadInput(f"{fam.name} is not a learned family")
    if not fam.trains:
        raise BadInput(f"{fam.name} plays {fam.runs_of}'s runs and trains none of its own")


def _checked_overrides(fam: Family, overrides: dict[str, Any]) -> None:
    fields = {f.name: f for f in dataclasses.fields(fam.config)}
    bad = set(overrides) - (set(fields) - {"skill", "seed"})
    if bad:
        raise BadInput(f"{fam.name} has no config field {', '.join(sorted(bad))}")
    for name, value in overrides.items():
        wanted = _field_kinds(str(fields[name].type))
        if not any(_is_kind(value, kind) for kind in wanted):
            kinds = " or ".join(sorted(wanted))
            raise BadInput(f"{fam.name}: {name} must be {kinds}, got {value!r}")


def _field_kinds(annotation: str) -> set[str]:
    """The kinds a config field's annotation (``int | None``, ``float``...) admits."""
    parts = {p.strip() for p in annotation.split("|")}
    return {p for p in parts if p in ("int", "float", "bool", "str", "None")} or {"any"}


def _is_kind(value: Any, kind: str) -> bool:
    if kind == "any":
        return True
    if kind == "None":
        return value is None
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "float":  # a whole number is a float's value too
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, str)


def _variant_runs(plan: Plan) -> list[Run]:
    """A variants plan's runs: each variant x skill x seed, in plan order (seed, then skill)."""
    for name in plan.skills:
        if name not in SKILLS:
            raise BadInput(f"unknown skill {name!r}; choose one of {', '.join(SKILLS)}")
    labels = [v.label for v in plan.variants]
    if len(set(labels)) != len(labels):
        raise BadInput(f"plan {plan.name}: two variants share a name")
    runs = []
    for seed in plan.seeds:
        for v in plan.variants:
            fam = family(v.family)
            _check_trains(fam)
            _checked_overrides(fam, v.overrides)
            for skill in plan.skills or _default_skills(fam):
                if not fam.has_skill(skill):
                    raise BadInput(f"{fam.name} has no controller for {skill}")
                fam.config(skill=skill, seed=seed, **v.overrides).resolved()
                protocol = not non_default(fam, skill, seed, v.overrides)
                folder = f"runs/{plan.name}/{skill}/{v.label}/seed{seed}"
                ship_to = None if protocol else f"{plan.ship_to}/{v.label}/seed{seed}"
                runs.append(Run(fam.name, skill, seed, v.overrides, folder, ship_to))
    return runs
