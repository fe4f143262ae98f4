"""A tuning study's ledger: every trial that ended, beside the study's record, so that a
study outlives the machine whose ``runs/`` held its SQLite (``tuning._open_study`` takes it
up where there is none)."""

from __future__ import annotations

import json
from pathlib import Path

from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.training.runs import LOG

LEDGER = ".trials.json"  # a study's ended trials, beside its record: ``write_ledger``


def ledger_path(record: Path) -> Path:
    """The ledger beside a study's record: ``turn-and-shoot.trials.json`` beside ``.csv``."""
    return record.with_suffix(LEDGER)


def write_ledger(study, folder: Path, path: Path) -> Path:
    """Every trial of ``study`` that ended (completed, pruned or failed: killed) as Optuna
    holds it, with its training CPU seconds: what a study on another machine starts from
    (``_open_study``), so that a study outlives the machine that ran part of it as a shipped
    run does. A queued or running trial is not in it."""
    from optuna.distributions import distribution_to_json
    from optuna.trial import TrialState

    ended = (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)
    entries = [
        {
            "number": t.number,
            "state": t.state.name.lower(),
            "value": t.value,
            "params": t.params,
            "distributions": {k: distribution_to_json(d) for k, d in t.distributions.items()},
            "intermediate_values": {str(k): v for k, v in sorted(t.intermediate_values.items())},
            "cpu_s": trial_cpu_s(t, folder),
        }
        for t in sorted(study.get_trials(deepcopy=False, states=ended), key=lambda t: t.number)
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, json.dumps(entries, indent=1) + "\n")
    return path


def read_ledger(path: Path) -> list:
    """A ledger's trials (``write_ledger``), in their order, to add to a new study; BadInput
    (one line) for a file that is not one."""
    from optuna.distributions import json_to_distribution
    from optuna.trial import TrialState, create_trial

    try:
        entries = json.loads(path.read_text())
        trials = [
            create_trial(
                state=TrialState[e["state"].upper()],
                value=e["value"],
                params=e["params"],
                distributions={k: json_to_distribution(d) for k, d in e["distributions"].items()},
                intermediate_values={int(k): v for k, v in e["intermediate_values"].items()},
                user_attrs={"cpu_s": e["cpu_s"]},
            )
            for e in entries
        ]
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
        raise BadInput(f"{path}: not a tuning ledger ({type(err).__name__}: {err})") from None
    if [e["number"] for e in entries] != list(range(len(entries))):
        raise BadInput(f"{path}: its trials are not numbered 0, 1, 2, ... in order")
    return trials


def trial_cpu_s(trial, folder: Path) -> float | None:
    """A trial's training CPU seconds: its run folder's log where the folder is here, else
    what a ledger carried (None: unknown)."""
    run = folder / f"trial{trial.number:03d}"
    if run.is_dir():
        return _trial_cpu_s(run)
    return trial.user_attrs.get("cpu_s")


def _trial_cpu_s(run: Path) -> float | None:
    """The CPU seconds a trial's log reached (its last row's ``cpu_s``): 0 where it logged no
    row, None (unknown) where its log keeps no CPU seconds."""
    path = run / LOG
    if not path.is_file():
        return 0.0
    lines = path.read_text().splitlines()
    if len(lines) < 2:
        return 0.0
    last = dict(zip(lines[0].split(","), lines[-1].split(","), strict=False))
    try:
        return float(last["cpu_s"])
    except (KeyError, ValueError):
        return None
