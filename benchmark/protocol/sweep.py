"""The training protocol as one sweep: a declarative plan of runs, played on a local process
pool or on a Ray cluster through one code path.

A plan is families × skills × training seeds with config overrides (default: every registered
learned family × its skills × seeds 1–3, the protocol). Each run is one
``python -m benchmark train`` process rooted at the sweep's root (``SSL_BENCH_ROOT``), so a Ray
worker, whose working directory is not the repository, writes where the plan says. A run folder
is named from the family, skill and seed, plus a short hash of the config fields the plan
changes (``seed1-3f2a9c1b``), so two plans with different settings never share a folder; it
holds ``sweep.json``, the run's resolved config. Finished runs are skipped, interrupted ones
resumed from their checkpoints; nothing is shipped unless asked.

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
import os
import subprocess
import sys
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baselines.family import Family
from baselines.registry import family, learned_families, make_controller
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import RESULTS_DIR, ROOT, SWEEP_PATH, TUNED_PARAMS_PATH, policy_dir
from benchmark.protocol.shipping import ship_run
from benchmark.skills import SKILLS
from benchmark.training.runs import CHECKPOINT

PROTOCOL_SEEDS = (1, 2, 3)
ABLATION_PLAN = Path(__file__).parent / "plans" / "ablation.toml"
PLAN_KEYS = {"name", "families", "skills", "seeds", "overrides", "tuning", "variants", "ship_to"}
RUN_RECORD = "sweep.json"
BACKENDS = ("local", "ray")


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
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    """config fields per family, as the family's ``train`` flags take them"""
    tuning: bool = True
    """also run the hand-coded threshold sweep (``tune-handcoded``) into runs/"""
    variants: tuple[Variant, ...] = ()
    """families with overrides of their own, instead of ``families`` and ``overrides``"""
    ship_to: str | None = None
    """where a variants plan's runs ship, under results/"""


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

    @property
    def label(self) -> str:
        return f"{self.family} {self.skill} seed {self.seed}"


def load_plan(path: Path) -> Plan:
    """A plan file; BadInput (one line) for anything wrong in it."""
    if not path.is_file():
        raise BadInput(f"no plan file at {path}")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise BadInput(f"{path}: corrupt plan ({err})") from None
    unknown = set(data) - PLAN_KEYS
    if unknown:
        raise BadInput(f"{path}: unknown plan keys {', '.join(sorted(unknown))}")
    variants = []
    for v in data.get("variants", []):
        if not isinstance(v, dict) or set(v) - {"family", "name", "overrides"} or "name" not in v:
            raise BadInput(f"{path}: a variant is a table of family, name and overrides")
        variants.append(Variant(str(v.get("family")), str(v["name"]), dict(v.get("overrides", {}))))
    if variants and ("families" in data or "overrides" in data):
        raise BadInput(f"{path}: give variants or families and overrides, not both")
    if bool(variants) != ("ship_to" in data):
        raise BadInput(f"{path}: a plan with variants names where they ship (ship_to), and only it")
    seeds = data.get("seeds", list(PROTOCOL_SEEDS))
    if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds):
        raise BadInput(f"{path}: seeds must be whole numbers >= 0")
    return Plan(
        name=str(data.get("name", path.stem)),
        families=tuple(data.get("families", ())),
        skills=tuple(data.get("skills", ())),
        seeds=tuple(seeds),
        overrides={k: dict(v) for k, v in data.get("overrides", {}).items()},
        tuning=bool(data.get("tuning", False)),
        variants=tuple(variants),
        ship_to=data.get("ship_to"),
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
    if plan.variants:
        return _variant_runs(plan)
    fams = [family(n) for n in plan.families] if plan.families else learned_families()
    for fam in fams:
        if not fam.learned:
            raise BadInput(f"{fam.name} is not a learned family")
    for name in plan.skills:
        if name not in SKILLS:
            raise BadInput(f"unknown skill {name!r}; choose one of {', '.join(SKILLS)}")
    for name in plan.overrides:
        if name not in {f.name for f in fams}:
            raise BadInput(f"overrides for {name}, which the plan does not train")
    runs = []
    for fam in fams:
        overrides = plan.overrides.get(fam.name, {})
        _checked_overrides(fam, overrides)
        skills = plan.skills or _default_skills(fam)
        for seed in plan.seeds:
            for skill in skills:
                if not fam.has_skill(skill):
                    raise BadInput(f"{fam.name} has no controller for {skill}")
                fam.config(skill=skill, seed=seed, **overrides).resolved()  # fails here, not later
                changed = non_default(fam, skill, seed, overrides)
                suffix = f"-{config_hash(changed)}" if changed else ""
                folder = f"runs/{fam.name}/{skill}/seed{seed}{suffix}"
                runs.append(Run(fam.name, skill, seed, overrides, folder))
    return runs


def _checked_overrides(fam: Family, overrides: dict[str, Any]) -> None:
    fields = {f.name for f in dataclasses.fields(fam.config)} - {"skill", "seed"}
    bad = set(overrides) - fields
    if bad:
        raise BadInput(f"{fam.name} has no config field {', '.join(sorted(bad))}")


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
            if not fam.learned:
                raise BadInput(f"{fam.name} is not a learned family")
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


def _flags(overrides: dict[str, Any]) -> list[str]:
    out = []
    for name, value in sorted(overrides.items()):
        text = str(value).lower() if isinstance(value, bool) else str(value)
        out += [f"--{name.replace('_', '-')}", text]
    return out


def finished(fam: Family, folder: Path) -> bool:
    return all((folder / name).is_file() for name in fam.shipped_files)


def shipped_dir(run: Run, root: Path) -> Path | None:
    """Where a run ships under ``root``'s results/: a variant's folder, a protocol run's
    policies/ folder, or None (a run the plan changed ships from nowhere here)."""
    if run.ship_to is not None:
        return root / "results" / run.ship_to
    fam = family(run.family)
    if run.overrides and non_default(fam, run.skill, run.seed, run.overrides):
        return None
    return policy_dir(fam.name, run.skill, run.seed, root / "results")


def is_done(run: Run, root: Path) -> bool:
    """Finished in its folder, or already shipped into results/."""
    shipped = shipped_dir(run, root)
    return finished(family(run.family), root / run.folder) or bool(shipped and shipped.is_dir())


def run_one(run: Run, root: str) -> dict[str, Any]:
    """Train (or resume) one run of a plan under ``root``: what a worker of either backend
    executes. The run's own process is single-threaded for DDPG-like families."""
    fam = family(run.family)
    folder = Path(root) / run.folder
    if finished(fam, folder):
        return {"run": run.folder, "status": "finished", "seconds": 0.0}
    resume = (folder / CHECKPOINT).is_file()
    folder.mkdir(parents=True, exist_ok=True)
    config = fam.config(skill=run.skill, seed=run.seed, **run.overrides).resolved()
    record = {"family": fam.name, "config": dataclasses.asdict(config), "overrides": run.overrides}
    write_text_atomic(folder / RUN_RECORD, json.dumps(record, indent=1, sort_keys=True) + "\n")
    cmd = [sys.executable, "-m", "benchmark", "train", fam.name, "--skill", run.skill]
    cmd += ["--seed", str(run.seed), "--out", str(folder), *_flags(run.overrides)]
    cmd += ["--resume"] if resume else []
    env = {**os.environ, "SSL_BENCH_ROOT": root}
    start = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=root)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        why = (proc.stderr.strip().splitlines() or ["exit status " + str(proc.returncode)])[-1]
        return {"run": run.folder, "status": "failed", "error": why, "seconds": seconds}
    return {"run": run.folder, "status": "resumed" if resume else "trained", "seconds": seconds}


def _local(runs: list[Run], root: str, slots: int, start, report) -> None:
    def one(i: int) -> None:
        start(i)
        report(i, run_one(runs[i], root))

    with ThreadPoolExecutor(slots) as pool:
        list(pool.map(one, range(len(runs))))


def _ray(runs: list[Run], root: str, address: str | None, start, report) -> None:
    try:
        import ray
    except ImportError:
        raise BadInput("--backend ray needs Ray: pip install -e '.[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(run_one)
        pending = {}
        for i, run in enumerate(runs):
            start(i)
            pending[task.remote(run, root)] = i
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            report(pending.pop(done[0]), ray.get(done[0]))
    finally:
        if started_here:
            ray.shutdown()


def sweep(
    plan: Plan,
    root: Path = ROOT,
    backend: str = "local",
    address: str | None = None,
    slots: int | None = None,
    out=print,
) -> list[tuple[Run, dict]]:
    """Run every run of the plan not yet finished; (run, result) for each, in the plan's order.
    A failed run is reported and the others go on."""
    if backend not in BACKENDS:
        raise BadInput(f"--backend must be one of {', '.join(BACKENDS)}")
    runs = plan_runs(plan)
    todo = [r for r in runs if not is_done(r, root)]
    done = len(runs) - len(todo)
    out(f"sweep {plan.name}: {len(runs)} runs, {done} finished, {len(todo)} to go")
    if plan.tuning:
        out(f"hand-coded tuning: {tune(root)}")
    results: dict[int, dict] = {}
    lock = threading.Lock()

    def start(i: int) -> None:
        with lock:
            out(f"start {todo[i].label} -> {todo[i].folder}")

    def report(i: int, result: dict) -> None:
        with lock:
            results[i] = result
            detail = result.get("error") or f"{result['seconds']:.0f} s"
            out(f"[{len(results)}/{len(todo)}] {todo[i].label}: {result['status']} ({detail})")

    if slots is None:
        cores = os.cpu_count() or 1
        slots = max(1, cores // max(family(r.family).cores_per_run for r in todo)) if todo else 1
    if backend == "local":
        _local(todo, str(root), slots, start, report)
    else:
        _ray(todo, str(root), address, start, report)
    by_folder = {todo[i].folder: result for i, result in results.items()}
    return [(r, by_folder.get(r.folder, {"status": "finished"})) for r in runs]


TUNING_FOLDER = "runs/handcoded-tuned"


def tune(root: Path) -> str:
    """The hand-coded threshold sweep into ``runs/handcoded-tuned/`` (both its cores), unless
    it has run or its result is shipped."""
    folder = root / TUNING_FOLDER
    if (root / "results" / TUNED_PARAMS_PATH.relative_to(RESULTS_DIR)).is_file():
        return "shipped"
    if (folder / TUNED_PARAMS_PATH.name).is_file():
        return "finished"
    cmd = [sys.executable, "-m", "benchmark", "tune-handcoded", "--out", str(folder)]
    proc = subprocess.run(cmd, env={**os.environ, "SSL_BENCH_ROOT": str(root)}, cwd=root)
    return "tuned" if proc.returncode == 0 else f"failed (exit status {proc.returncode})"


def ship_tuning(root: Path, out=print) -> list[str]:
    """Ship a finished tuning (its thresholds must load as the fine-tuned controller)."""
    folder = root / TUNING_FOLDER
    params = root / "results" / TUNED_PARAMS_PATH.relative_to(RESULTS_DIR)
    record = root / "results" / SWEEP_PATH.relative_to(RESULTS_DIR)
    if params.is_file() or not (folder / TUNED_PARAMS_PATH.name).is_file():
        return []
    try:
        make_controller("handcoded-tuned", "turn-and-shoot", policy=str(folder / params.name))
    except BadInput as err:
        return [f"hand-coded tuning: {err}"]
    for source, dest in ((folder / SWEEP_PATH.name, record), (folder / params.name, params)):
        text = source.read_text()
        write_text_atomic(dest, text)
        out(f"wrote {dest}")
    return []


def ship_finished(plan: Plan, root: Path = ROOT, out=print) -> list[str]:
    """Ship every finished protocol run of the plan not yet shipped (verified; a run the plan
    changed is never shipped from here). The runs that could not ship, with why."""
    refused = ship_tuning(root, out) if plan.tuning else []
    for run in plan_runs(plan):
        fam = family(run.family)
        dest = shipped_dir(run, root)
        if run.ship_to is None and run.overrides:
            dest = None  # a changed run of a protocol plan, or a variant that is the protocol's
        if dest is None or dest.is_dir() or not finished(fam, root / run.folder):
            continue
        # a variant ships at its plan's own budget, verified as any run and marked so
        allow_short = run.ship_to is not None
        try:
            for path in ship_run(
                fam, root / run.folder, dest, run.skill, run.seed, False, allow_short
            ):
                out(f"wrote {path}")
        except BadInput as err:
            refused.append(f"{run.label}: {err}")
    return refused
