"""The training protocol as one sweep: a plan's runs (``plans``) played on a local process pool
or on a Ray cluster through one code path.

Each run is one ``python -m benchmark train`` process rooted at the sweep's root
(``SSL_BENCH_ROOT``), so a Ray worker, whose working directory is not the repository, writes
where the plan says. Its folder holds ``sweep.json``, the run's resolved config. Finished runs
are skipped, interrupted ones resumed from their checkpoints; nothing is shipped unless asked.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from baselines.family import Family
from baselines.registry import family, make_controller
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.core.paths import TUNED_PARAMS, TUNING_SWEEP, policy_dir
from benchmark.protocol.plans import Plan, Run, non_default, plan_runs
from benchmark.protocol.provenance import training_compute
from benchmark.protocol.shipping import (
    POLICIES_BUDGET_BYTES,
    policies_budget,
    protocol_differences,
    ship_run,
)
from benchmark.training.runs import CHECKPOINT, SHIPPED, tree_bytes

RUN_RECORD = "sweep.json"
BACKENDS = ("local", "ray")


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


def stale_shipped(run: Run, dest: Path) -> dict:
    """The fields in which a protocol run's shipped folder (``shipped.json``'s config) differs
    from today's protocol config, such as a budget raised since it shipped: {} if none, or if
    the folder records no config (nothing says it is stale) or the run is a variant's."""
    path = dest / SHIPPED
    if run.ship_to is not None or not path.is_file():
        return {}
    config = json.loads(path.read_text()).get("config")
    if config is None:
        return {}
    return protocol_differences(family(run.family), run.skill, run.seed, config)


def is_done(run: Run, root: Path) -> bool:
    """Finished in its folder, or shipped into results/ at today's protocol config (a run
    shipped at an older one is to be trained again, and replaces it when it ships)."""
    shipped = shipped_dir(run, root)
    if finished(family(run.family), root / run.folder):
        return True
    return bool(shipped and shipped.is_dir() and not stale_shipped(run, shipped))


def run_one(run: Run, root: str) -> dict[str, Any]:
    """Train (or resume) one run of a plan under ``root``: what a worker of either backend
    executes. The run's own process is single-threaded for DDPG-like families."""
    fam = family(run.family)
    folder = Path(root) / run.folder
    if finished(fam, folder):
        return {"run": run.folder, "status": "finished", "seconds": 0.0}
    resume = (folder / CHECKPOINT).is_file()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:  # a file in the way, a folder it may not write: this run fails alone
        return {"run": run.folder, "status": "failed", "seconds": 0.0, "error": str(err)}
    config = fam.config(skill=run.skill, seed=run.seed, **run.overrides).resolved()
    record = {"family": fam.name, "config": dataclasses.asdict(config), "overrides": run.overrides}
    write_text_atomic(folder / RUN_RECORD, json.dumps(record, indent=1, sort_keys=True) + "\n")
    cmd = [sys.executable, "-m", "benchmark", "train", fam.name, "--skill", run.skill]
    cmd += ["--seed", str(run.seed), "--out", str(folder), *_flags(run.overrides)]
    cmd += ["--parent", str(os.getpid())]  # a killed sweep (or Ray worker) ends its runs
    cmd += ["--resume"] if resume else []
    cmd += ["--tensorboard", run.tensorboard] if run.tensorboard else []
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
    root: Path,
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


def dry_run(plan: Plan, root: Path, slots: int | None = None) -> list[str]:
    """What ``sweep`` would do, trained nothing: each run with its folder and state, and the
    slots the runs to go would share."""
    runs = plan_runs(plan)
    lines = []
    todo = []
    for run in runs:
        folder = root / run.folder
        if is_done(run, root):
            state = "finished" if finished(family(run.family), folder) else "shipped"
        else:
            todo.append(run)
            state = "resumes" if (folder / CHECKPOINT).is_file() else "trains"
        estimate = "" if is_done(run, root) else f" ({_shown(estimated_s(run, root))})"
        lines.append(f"{state:8s} {run.label} -> {run.folder}{estimate}")
    if slots is None:
        cores = os.cpu_count() or 1
        slots = max(1, cores // max(family(r.family).cores_per_run for r in todo)) if todo else 1
    tuning = f"; then the hand-coded tuning ({TUNING_FOLDER})" if plan.tuning else ""
    known = [e for e in (estimated_s(r, root) for r in todo) if e is not None]
    total = f", about {_shown(plan_wall_s(known, slots))} of {slots} slots" if known else ""
    if known and len(known) < len(todo):
        total += f" for the {len(known)} runs with a compute record"
    lines.append(policies_outlook(todo, root))
    lines.append(
        f"sweep {plan.name}: {len(runs)} runs, {len(todo)} to go, {slots} at once{tuning}{total} "
        "(dry run: nothing trained)"
    )
    return lines


def policies_outlook(todo: list[Run], root: Path) -> str:
    """results/policies now against its budget, and what the runs to go may add: each protocol
    run may ship its family's optional files (a best actor beside the final one, of the median
    size its family ships), which is most of what a retrained run adds."""
    policies = root / "results" / "policies"
    now = tree_bytes(policies)
    per_run: dict[str, int] = {}  # a family's optional files, as large as it ships them

    def optional_bytes(fam: Family) -> int:
        total = 0
        for name in fam.optional_files:
            shipped = list((policies / fam.name).rglob(name))
            if not shipped and fam.policy_file:  # none shipped yet: as large as its actors
                shipped = list((policies / fam.name).rglob(fam.policy_file))
            sizes = sorted(p.stat().st_size for p in shipped)
            total += sizes[len(sizes) // 2] if sizes else 0
        return total

    added = 0
    for run in todo:
        if run.ship_to is not None or shipped_dir(run, root) is None:
            continue  # a variant's, or not the protocol's: it ships elsewhere or not at all
        if run.family not in per_run:
            per_run[run.family] = optional_bytes(family(run.family))
        added += per_run[run.family]
    mb = 1e6
    line = (
        f"results/policies: {now / mb:.1f} MB of its {POLICIES_BUDGET_BYTES / mb:.0f} MB budget; "
        f"the runs to go add up to {added / mb:.1f} MB (a best actor beside each final one)"
    )
    if now + added > POLICIES_BUDGET_BYTES:
        line += f": {(now + added) / mb:.1f} MB, over it (a ship past it is refused)"
    return line


def estimated_s(run: Run, root: Path) -> float | None:
    """A run's training time, from the compute records of its family's shipped runs of the
    skill (wall seconds per step or generation, their mean, times this run's budget; scaled
    by the family's ``unit_cost`` where a config changes what a unit costs), or None where none
    is shipped or its family keeps no budget. Validation is not counted."""
    fam = family(run.family)
    if fam.describe_run is None or fam.budget_field is None or fam.config is None:
        return None
    cost = fam.unit_cost or (lambda _: 1.0)
    rates = []
    for seed in fam.shipped_seeds(run.skill, root / "results"):
        folder = policy_dir(fam.name, run.skill, seed, root / "results")
        wall = training_compute(folder)["training_wall_s"]
        shipped = fam.describe_run(folder)
        if wall and shipped.done:
            rates.append(wall / shipped.done / cost(shipped.config))
    if not rates:
        return None
    config = fam.config(skill=run.skill, seed=run.seed, **run.overrides).resolved()
    per_unit = sum(rates) / len(rates) * cost(dataclasses.asdict(config))
    return per_unit * getattr(config, fam.budget_field)


def plan_wall_s(estimates: list[float], slots: int) -> float:
    """About how long runs of these estimated times take on ``slots`` slots: they share the
    slots, but no run is split, so the longest one bounds it from below."""
    if not estimates:
        return 0.0
    return max(sum(estimates) / min(slots, len(estimates)), max(estimates))


def _shown(seconds: float | None) -> str:
    if seconds is None:
        return "no compute record to estimate from"
    return f"~{seconds / 3600:.1f} h" if seconds >= 3600 else f"~{seconds / 60:.0f} min"


TUNING_FOLDER = "runs/handcoded-tuned"


def tune(root: Path) -> str:
    """The hand-coded threshold sweep into ``runs/handcoded-tuned/`` (both its cores), unless
    it has run or its result is shipped."""
    folder = root / TUNING_FOLDER
    if (root / "results" / TUNED_PARAMS).is_file():
        return "shipped"
    if (folder / TUNED_PARAMS.name).is_file():
        return "finished"
    cmd = [sys.executable, "-m", "benchmark", "tune-handcoded", "--out", str(folder)]
    proc = subprocess.run(cmd, env={**os.environ, "SSL_BENCH_ROOT": str(root)}, cwd=root)
    return "tuned" if proc.returncode == 0 else f"failed (exit status {proc.returncode})"


def ship_tuning(root: Path, out=print) -> list[str]:
    """Ship a finished tuning (its thresholds must load as the fine-tuned controller)."""
    folder = root / TUNING_FOLDER
    params = root / "results" / TUNED_PARAMS
    record = root / "results" / TUNING_SWEEP
    if params.is_file() or not (folder / TUNED_PARAMS.name).is_file():
        return []
    try:
        make_controller("handcoded-tuned", "turn-and-shoot", policy=str(folder / params.name))
    except BadInput as err:
        return [f"hand-coded tuning: {err}"]
    for source, dest in ((folder / TUNING_SWEEP.name, record), (folder / params.name, params)):
        text = source.read_text()
        write_text_atomic(dest, text)
        out(f"wrote {dest}")
    return []


def ship_finished(
    plan: Plan, root: Path, out=print, shipped: list[tuple[str, str, int]] | None = None
) -> list[str]:
    """Ship every finished protocol run of the plan not yet shipped (verified). A run whose
    overrides change its config is not the protocol's: it is named with the command that
    ships it by hand, marked, instead. The runs that could not ship, with why; each run
    shipped into results/policies/ is appended to ``shipped`` (family, skill, seed)."""
    refused = ship_tuning(root, out) if plan.tuning else []
    counts = {
        "shipped": 0,
        "replaced": 0,
        "already shipped": 0,
        "not finished": 0,
        "not the protocol": 0,
    }
    for run in plan_runs(plan):
        fam = family(run.family)
        dest = shipped_dir(run, root)
        if not finished(fam, root / run.folder):
            counts["not finished"] += 1
            continue
        changed = non_default(fam, run.skill, run.seed, run.overrides)
        if run.ship_to is None and changed:
            counts["not the protocol"] += 1
            shown = ", ".join(f"{k} = {v!r}" for k, v in sorted(changed.items()))
            out(
                f"not shipped: {run.label} is not the protocol's config ({shown}); to ship it "
                f"anyway, marked in every table: python -m benchmark ship {fam.name} --skill "
                f"{run.skill} --seed {run.seed} --run {run.folder} --allow-short"
            )
            continue
        stale = dest is not None and dest.is_dir() and stale_shipped(run, dest)
        if dest is None or (dest.is_dir() and not stale):
            counts["already shipped"] += 1
            continue
        if stale:  # an older protocol's run leaves the record as its replacement ships
            shown = ", ".join(f"{k} {v[0]} (now {v[1]})" for k, v in sorted(stale.items()))
            out(f"replacing {dest}: shipped at an older protocol ({shown})")
        # a variant ships at its plan's own budget, verified as any run and marked so
        allow_short = run.ship_to is not None
        budget = None if run.ship_to else policies_budget(root / "results")
        try:
            for path in ship_run(
                fam, root / run.folder, dest, run.skill, run.seed, bool(stale), allow_short, budget
            ):
                out(f"wrote {path}")
            counts["replaced" if stale else "shipped"] += 1
            if shipped is not None and run.ship_to is None:
                shipped.append((fam.name, run.skill, run.seed))
        except BadInput as err:
            refused.append(f"{run.label}: {err}")
    out(f"ship {plan.name}: " + ", ".join(f"{n} {what}" for what, n in counts.items()))
    return refused
