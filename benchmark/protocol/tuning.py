"""Equal tuning effort for the learned families (issue 51): Optuna's TPE sampler over the search
space a family declares beside its config (``Family.search_space``), the same number of trials
of the same steps for every family, each trial pruned on its validation curve by the median
rule.

A space of choices with no more points than trials (CMA-ES's: the episodes that score a
candidate) is played as a grid instead, each point once, in the space's order: a trial at the
tuning seed is deterministic, so TPE's repeats would teach nothing.

A trial is one training run of the family on the skill, at training seed ``TUNING_SEED`` (the
protocol trains seeds 1-5), with the sampled values over the family's protocol config; it
validates every snapshot (CMA-ES: its strategy's mean every fifth of the trial) on the 200
validation episodes (seeds from 900,000: a trial never sees an evaluation episode) and
reports each rate to the pruner. Its value is the mean of its
last ``SCORED_SNAPSHOTS`` validation rates: the paper reports final policies, and a mean of
the last three rewards training that holds over one lucky snapshot.

A study lives in SQLite under ``runs/tuning/`` with a heartbeat, so that it resumes after a
kill (a trial whose process died is failed and tried again once) and several processes can
share it (``tune`` twice side by side). ``results/tuning/<family>/<skill>.{csv,md}`` holds
every trial (its values, pruned or not, its rate) and the chosen values, written only by the
protocol's tuning (``TUNING_TRIALS`` trials of a quarter of the protocol budget); any other
goes to ``scratch/``. With one process a study is reproducible from its seed; trials that run
side by side see each other's results in the order they finish.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import shutil
import warnings
from collections.abc import Mapping
from itertools import product
from pathlib import Path
from typing import Any

from baselines.family import Family
from baselines.registry import family
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.config import Searched
from benchmark.core.errors import BadInput
from benchmark.protocol.tuning_ledger import ledger_path, read_ledger, trial_cpu_s, write_ledger
from benchmark.skills import skill_class, skill_spec
from benchmark.training.runs import CHECKPOINT, VALIDATION
from benchmark.training.snapshots import SNAPSHOTS, curve_point

TUNING_TRIALS = 12  # the issue's: the same for every family and skill
BUDGET_SHARE = 4  # a trial trains a quarter of the protocol budget
TUNING_SEED = 0  # a training seed the protocol does not train
SCORED_SNAPSHOTS = 3
SAMPLER_SEED = 0
TRIAL_HEADER = ["trial", "state", "value", "last_step", "steps", "cpu_s"]
STARTUP_TRIALS = 4  # trials the sampler draws at random and the pruner never prunes before


VALIDATIONS = 5  # a trial's validation curve: five points, as 10,000 of 50,000 steps give


def protocol_steps(fam: Family, skill: str) -> int:
    """A trial's budget in the protocol's tuning, in the family's unit (steps, or CMA-ES's
    generations): a quarter of the family's budget."""
    return getattr(fam.config(skill=skill).resolved(), fam.budget_field) // BUDGET_SHARE


def budget_unit(fam: Family) -> str:
    """What a trial's budget counts: CMA-ES's generations, or an actor-critic's steps."""
    return "generations" if fam.budget_field == "generations" else "steps"


def trial_fields(fam: Family, budget: int) -> dict[str, Any]:
    """What a trial of ``budget`` sets in the family's config besides the sampled values: the
    budget and a curve on the 200 validation episodes: an actor-critic's snapshot every 10,000
    steps (no curve of evaluation-style episodes), CMA-ES's mean every fifth of the trial."""
    if budget_unit(fam) == "generations":
        every = max(1, budget // VALIDATIONS)
        return {"generations": budget, "validate_every": every, "validation_episodes": 200}
    return {
        "total_steps": budget,
        "snapshot_every": min(10_000, budget),
        "validation_episodes": 200,
        "curve_episodes": 0,
    }


def open_fields(fam: Family, skill: str) -> dict[str, Searched]:
    """The family's search space on ``skill``: its declared fields, less those the skill
    makes moot (the kick where the skill has none; the demonstrations' share and source where
    the protocol trains without demonstrations)."""
    if fam.search_space is None:
        raise BadInput(
            f"{fam.name} declares no search space (a robust twin takes its base's tuned values)"
        )
    config = fam.config(skill=skill).resolved()
    moot = set()
    if skill_class(skill).kick_index is None:
        moot.add("kick")
    if not getattr(config, "demonstrations", 0):
        moot |= {"demo_fraction", "demo_source"}
    if skill_spec(skill).demo_action is None:
        moot.add("demo_source")  # no hand-coded demonstrator's episodes to use either
    return {k: v for k, v in fam.search_space.items() if k not in moot}


def sampled(trial, space: Mapping[str, Searched]) -> dict[str, Any]:
    """The trial's values of ``space`` (Optuna's ``suggest_*``)."""
    out = {}
    for name, s in space.items():
        if s.choices is not None:
            out[name] = trial.suggest_categorical(name, list(s.choices))
        else:
            out[name] = trial.suggest_float(name, s.low, s.high, log=s.log)
    return out


def trial_score(validation: dict[str, Any]) -> float:
    """The mean of the last ``SCORED_SNAPSHOTS`` validation rates of a run's curve (an
    actor-critic's snapshots, ``step00010000.npz``; CMA-ES's means, ``generation000050``)."""
    counts = sorted(validation["successes"].items(), key=lambda kv: curve_point(kv[0]))
    last = [k for _, k in counts[-SCORED_SNAPSHOTS:]]
    return sum(last) / len(last) / validation["episodes"]


def grid(space: Mapping[str, Searched], trials: int) -> dict[str, list] | None:
    """``space`` as a grid of every combination, where it is one of choices only with no more
    combinations than ``trials`` (CMA-ES's): TPE would draw some twice, and a trial at the
    tuning seed is deterministic, so each is played once instead; None otherwise."""
    if any(s.choices is None for s in space.values()):
        return None
    if math.prod(len(s.choices) for s in space.values()) > trials:
        return None
    return {name: list(s.choices) for name, s in space.items()}


def _open_study(folder: Path, study_name: str, ledger: Path | None = None):
    """The study in ``folder``'s SQLite, made or resumed: TPE from a fixed seed, median
    pruning, each trial's heartbeat watched (a killed trial is tried once more). A new study
    (no SQLite: another machine) starts from ``ledger``'s trials, where that file exists.

    TPE's random stream starts at ``SAMPLER_SEED`` plus the trials the study already holds:
    a new study starts at the seed itself, and a resumed one goes on from a seed its history
    fixes. (From the bare seed, a process resuming a study before its ``STARTUP_TRIALS``
    random draws are done would draw the first trials' values again.)"""
    import optuna  # the tune extra: ``tune`` said so in one line where it is missing
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback

    with warnings.catch_warnings():  # the heartbeat and its retry are "experimental"
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        storage = RDBStorage(
            f"sqlite:///{folder / 'study.db'}",
            heartbeat_interval=60,
            grace_period=180,
            heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=1),
        )
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=study_name,
        storage=storage,
        pruner=optuna.pruners.MedianPruner(n_startup_trials=STARTUP_TRIALS),
        direction="maximize",
        load_if_exists=True,
    )
    if ledger is not None and ledger.is_file() and not study.get_trials(deepcopy=False):
        for trial in read_ledger(ledger):
            study.add_trial(trial)
    held = len(study.get_trials(deepcopy=False))
    study.sampler = optuna.samplers.TPESampler(
        seed=SAMPLER_SEED + held, n_startup_trials=STARTUP_TRIALS
    )
    return study


def tune(
    name: str,
    skill: str,
    root: Path,
    trials: int = TUNING_TRIALS,
    steps: int | None = None,
    out=print,
) -> list[Path]:
    """Run the study of ``name`` on ``skill`` under ``root`` until it holds ``trials``
    finished trials (completed or pruned), then write its record; the record's paths. Each
    trial that ends is written to the ledger beside the record (``<skill>.trials.json``), which
    a study started where ``runs/`` is gone (another machine) takes up."""
    try:
        import optuna
    except ImportError:
        raise BadInput("tune needs Optuna: pip install -e '.[tune]' (or make install)") from None
    fam = family(name)
    if not fam.trains or fam.config is None:
        raise BadInput(f"{name} is not a learned family that trains")
    space = open_fields(fam, skill)
    steps = protocol_steps(fam, skill) if steps is None else steps
    protocol = trials == TUNING_TRIALS and steps == protocol_steps(fam, skill)
    unit = budget_unit(fam)
    folder = root / "runs" / "tuning" / name / skill / f"{unit}{steps}"
    folder.mkdir(parents=True, exist_ok=True)
    grid_space = grid(space, trials)
    dest = (root / "results" if protocol else root / "scratch") / "tuning" / name
    ledger = ledger_path(dest / f"{skill}.csv")
    study = _open_study(folder, f"{name}-{skill}-{steps}", ledger)

    def objective(trial) -> float:
        values = sampled(trial, space)
        config = fam.config(
            skill=skill, seed=TUNING_SEED, **trial_fields(fam, steps), **values
        ).resolved()
        run = folder / f"trial{trial.number:03d}"
        shutil.rmtree(run, ignore_errors=True)  # a retried trial starts over

        def report(step: int, rate: float) -> None:
            trial.report(rate, step)
            if trial.should_prune():
                said = f"pruned at {step} {unit} ({rate:.3f})"
                out(f"{name} {skill} trial {trial.number}: {said}")
                raise optuna.TrialPruned(said)

        trainer = dataclasses.replace(
            fam, trainer_options={**fam.trainer_options, "on_validation": report}
        )
        try:
            trainer.train(config, run)
        finally:
            # a trial keeps its record (config, log, validation), not its bulk
            (run / CHECKPOINT).unlink(missing_ok=True)
            shutil.rmtree(run / SNAPSHOTS, ignore_errors=True)
        score = trial_score(json.loads((run / VALIDATION).read_text()))
        out(f"{name} {skill} trial {trial.number}: {score:.3f} {values}")
        return score

    def keep(study, _trial) -> None:  # each trial that ends lands in the ledger
        write_ledger(study, folder, ledger)

    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    if grid_space is not None:
        _play_grid(study, objective, grid_space, finished, [keep])
    # the callback stops the study only after a trial ends, so a study already complete (a
    # second tune, or a process that joined late) would train one trial more without this
    elif len(study.get_trials(deepcopy=False, states=finished)) < trials:
        study.optimize(
            objective,
            callbacks=[optuna.study.MaxTrialsCallback(trials, states=finished), keep],
        )
    # a trial whose process was killed stays "running" until its heartbeat is seen stale:
    # the record says it failed (its retry, queued, has not run and is no trial of it)
    optuna.storages.fail_stale_trials(study)
    write_ledger(study, folder, ledger)
    return write_tuning(study, fam, skill, steps, folder, dest)


def _play_grid(
    study, objective, grid_space: dict[str, list], finished: tuple, callbacks: list = ()
) -> None:
    """Each point of the grid not yet finished, queued in the grid's declared order and played
    once: a point whose trial was killed (and its one retry too) is queued again, and no point
    is played twice. (Optuna's GridSampler counts a killed trial's point as visited, and
    ``enqueue_trial(skip_if_exists=True)`` any trial's, so neither is used.)"""
    from optuna.trial import TrialState

    done = [t.params for t in study.get_trials(deepcopy=False, states=finished)]
    queued = [
        t.system_attrs.get("fixed_params", t.params)
        for t in study.get_trials(deepcopy=False, states=(TrialState.WAITING,))
    ]
    values = product(*grid_space.values())
    todo = [p for p in (dict(zip(grid_space, v, strict=True)) for v in values) if p not in done]
    for point in todo:
        if point not in queued:  # a killed trial's retry may be queued already
            study.enqueue_trial(point)
    if todo:
        study.optimize(objective, n_trials=len(todo), callbacks=list(callbacks))


def tuning_description(fam_name: str) -> str:
    """How a family's trials were drawn and scored, for its table."""
    fam = family(fam_name)
    declared = f"`{fam_name}`'s declared search space (its config's `{_search_name(fam_name)}`)"
    points = grid(fam.search_space or {}, TUNING_TRIALS)
    if points is None:
        drawn = (
            f"Optuna's TPE sampler (seed {SAMPLER_SEED}, {STARTUP_TRIALS} random trials first) "
            f"and median pruner over {declared}"
        )
    else:
        drawn = (
            f"Every point of {declared} once, a grid of {math.prod(map(len, points.values()))} "
            f"where TPE's {TUNING_TRIALS} trials would repeat points (each queued in the "
            "space's order; median pruner)"
        )
    if budget_unit(fam) == "generations":
        curve = (
            "its strategy's mean on the 200 validation episodes every fifth of the trial; a "
            f"trial's value is the mean of its last {SCORED_SNAPSHOTS} validations' rates."
        )
    else:
        curve = (
            "every snapshot on the 200 validation episodes; a trial's value is the mean of its "
            f"last {SCORED_SNAPSHOTS} snapshots' rates."
        )
    return f"{drawn}, at training seed {TUNING_SEED}, {curve}"


def _search_name(fam_name: str) -> str:
    return f"{fam_name.upper().replace('-', '_')}_SEARCH"


def write_tuning(study, fam: Family, skill: str, steps: int, folder: Path, dest: Path):
    """``<skill>.csv``: every trial, its state, value, last reported step, steps, training CPU
    seconds and values (``benchmark.reports.tuning`` writes the table and the choice); a
    queued trial that has not run is not one of them."""
    from optuna.trial import TrialState

    space = list(open_fields(fam, skill))
    rows = []
    ran = (t for t in study.trials if t.state != TrialState.WAITING)
    for t in sorted(ran, key=lambda t: t.number):
        reported = t.intermediate_values
        value = "" if t.value is None else f"{t.value:.4f}"
        cpu = trial_cpu_s(t, folder)
        cpu_s = "" if cpu is None else f"{cpu:.1f}"
        shown = [_shown(t.params[k]) if k in t.params else "" for k in space]
        last = max(reported) if reported else ""
        rows.append([t.number, t.state.name.lower(), value, last, steps, cpu_s, *shown])
    header = [*TRIAL_HEADER, *space]
    csv_path = dest / f"{skill}.csv"
    write_text_atomic(csv_path, csv_text(header, rows))
    return [csv_path]


def best_trial(rows: list[dict[str, str]]) -> dict[str, str] | None:
    """A study record's chosen trial: the best completed one, the earlier of equals; None
    where none completed, or where the best value is nothing (no validation episode of the
    last snapshots succeeded in any trial: the data choose no values, the family keeps its)."""
    complete = [r for r in rows if r["state"] == "complete"]
    if not complete:
        return None
    best = max(complete, key=lambda r: (float(r["value"]), -int(r["trial"])))
    return best if float(best["value"]) > 0 else None


def chosen_values(csv_path: Path, space: Mapping[str, Searched]) -> dict[str, Any]:
    """The values a study's record chooses: its best completed trial's (the earlier of equals,
    as its table says), each as its field takes it (a choice as the declared choice, an
    interval's value as the record shows it, four significant digits)."""
    with csv_path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    best = best_trial(rows)
    if best is None and any(r["state"] == "complete" for r in rows):
        return {}  # every completed trial scored nothing: nothing to choose
    if best is None:
        raise BadInput(f"{csv_path}: no completed trial to choose from")
    out = {}
    for name, s in space.items():
        if best.get(name, "") == "":
            continue
        if s.choices is None:
            out[name] = float(best[name])
        else:
            out[name] = next(c for c in s.choices if str(c) == best[name])
    return out


def _shown(value: Any) -> str:
    """A trial's value as the record shows it: a sampled float to four significant digits."""
    return f"{value:.4g}" if isinstance(value, float) else str(value)
