"""Shipping a finished run into ``results/policies/``, verified: the run's own record must name
the family, skill and seed it is shipped as, its policy must load through the family's
controller, and it must have run the protocol's config to the end, or be shipped with
``allow_short`` and marked. What was verified is written beside the copy (``shipped.json``:
the run's config, how far it ran, whether it is the protocol, the sha256 of every file as the
run wrote it: ``log.csv``'s is of the text that ships xz-compressed as ``log.csv.xz``)."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import lzma
from pathlib import Path
from typing import Any

from baselines.family import Family
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.training.runs import LOG, SHIPPED, SHIPPED_LOG, RunError, copy_run

# The budget of everything under results/policies, decided in the fair-race issue (51),
# replacing issue 38's 40 MB: about 78 MLP actors (DDPG, TD3, td3-dr and SAC on their skills x
# 5 seeds, and TD3's attack runs) at about 0.44 MB each as byte planes is about 34 MB for the
# final actors, and a best actor beside about half of them (where it is not the final one)
# about 17 MB more, plus CMA-ES and the JSON, CSV and xz files. A ship that would pass it is
# refused (``ship_run``), so that no ship can land a record its own test rejects.
POLICIES_BUDGET_BYTES = 64_000_000


def policies_budget(results: Path) -> tuple[Path, int]:
    """``ship_run``'s ``budget`` for a protocol run shipped into ``results``' policies/."""
    return results / "policies", POLICIES_BUDGET_BYTES


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def protocol_differences(fam: Family, skill: str, seed: int, config: dict[str, Any]) -> dict:
    """The recorded config's fields that differ from the protocol's config of this skill and
    seed: {field: (recorded, protocol)}. A field the run did not record (written before it
    existed) counts as the default it had then."""
    protocol = dataclasses.asdict(fam.config(skill=skill, seed=seed).resolved())
    return {
        name: (value, protocol[name])
        for name, value in config.items()
        if name in protocol and value != protocol[name]
    }


def _why_not_finished(fam: Family, run: Path, missing: list[str]) -> str:
    """A run folder without the family's files: of another family (its sweep record says), a
    folder that is not there (naming the sweep's hashed folders of the same seed), or unfinished."""
    if not run.is_dir():
        siblings = sorted(p.name for p in run.parent.glob(f"{run.name}-*") if p.is_dir())
        hint = f"; the sweep's folders of it: {', '.join(siblings)} (pass --run)"
        hint = hint if siblings else ""
        return f"no run folder at {run}{hint}"
    record = run / "sweep.json"
    if record.is_file():
        try:
            said = json.loads(record.read_text()).get("family")
        except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
            said = None
        if said and said != fam.name:
            return f"{run} is a {said} run, not {fam.name}"
    return f"{run} is not a finished run (missing {', '.join(missing)})"


def _run_fields(said, differs: dict) -> dict[str, Any]:
    """What ``shipped.json`` says of a run's own record: protocol or not, how, and how far."""
    return {
        "protocol": not differs,
        "differs": {k: {"run": a, "protocol": b} for k, (a, b) in differs.items()},
        "config": said.config,
        "done": said.done,
        "unit": said.unit,
    }


def verify_run(
    fam: Family, run: Path, skill: str, seed: int, allow_short: bool = False
) -> dict[str, Any]:
    """The record ``shipped.json`` will hold; RunError (one line) for a run that cannot ship."""
    missing = [n for n in fam.shipped_files if not (run / n).is_file()]
    missing += [n for n in fam.shipped_folders if not (run / n).is_dir()]
    if missing:
        raise RunError(_why_not_finished(fam, run, missing))
    record = {"family": fam.name, "skill": skill, "training_seed": seed, "protocol": True}
    if fam.describe_run is not None:
        said = fam.describe_run(run)
        if said.family is not None and said.family != fam.name:
            raise RunError(f"{run} is a {said.family} run, not {fam.name}")
        if said.skill != skill or said.seed != seed:
            raise RunError(f"{run} is {said.skill} seed {said.seed}, not {skill} seed {seed}")
        budget = said.config.get(fam.budget_field) if fam.budget_field else None
        if budget is not None and said.done < budget:
            raise RunError(f"{run} stopped at {said.done} of its {budget} {said.unit}")
        differs = protocol_differences(fam, skill, seed, said.config)
        if differs and not allow_short:
            shown = ", ".join(f"{k} {a} (protocol {b})" for k, (a, b) in differs.items())
            raise RunError(f"{run} is not the protocol's run ({shown}); pass --allow-short")
        record.update(_run_fields(said, differs))
    if fam.policy_file is not None:
        try:
            fam.make(skill, policy=str(run / fam.policy_file), root=run)  # a file: no record read
        except BadInput as err:
            raise RunError(f"{run}: its policy does not load ({err})") from None
    record["sha256"] = {name: sha256(run / name) for name in shipped_files(fam, run)}
    return record


def shipped_files(fam: Family, run: Path) -> tuple[str, ...]:
    """The files a run ships: the family's, and those of its optional ones the run holds."""
    return (*fam.shipped_files, *(n for n in fam.optional_files if (run / n).is_file()))


def backfilled_record(fam: Family, folder: Path, skill: str, seed: int, source: str) -> dict:
    """The ``shipped.json`` of a run shipped before ship wrote one: what ``verify_run`` records,
    read from the shipped folder itself (its log from ``log.csv.xz``), and ``backfilled``
    saying from what; its sha256 are of the files as they are shipped now (an actor repacked as
    byte planes is not the bytes its run wrote, only the same arrays)."""
    record: dict[str, Any] = {"family": fam.name, "skill": skill, "training_seed": seed}
    if fam.describe_run is not None:
        said = fam.describe_run(folder)
        differs = protocol_differences(fam, skill, seed, said.config)
        record.update(_run_fields(said, differs))
    digests = {}
    for name in fam.shipped_files:
        path = folder / name
        if name == LOG and not path.is_file() and (folder / SHIPPED_LOG).is_file():
            digests[name] = hashlib.sha256(
                lzma.decompress((folder / SHIPPED_LOG).read_bytes())
            ).hexdigest()
        elif path.is_file():
            digests[name] = sha256(path)
    record["sha256"] = digests
    record["backfilled"] = source
    return record


def ship_run(
    fam: Family,
    run: Path,
    dest: Path,
    skill: str,
    seed: int,
    force: bool = False,
    allow_short: bool = False,
    budget: tuple[Path, int] | None = None,
) -> list[Path]:
    """Verify, copy, and record: the shipped folder's files and its ``shipped.json``. With
    ``budget`` (``copy_run``'s), a run that would take its folder past it is refused."""
    record = verify_run(fam, run, skill, seed, allow_short)
    text = json.dumps(record, indent=1, sort_keys=True) + "\n"
    if budget is not None:  # shipped.json is written beside the copy: it counts too
        budget = (budget[0], budget[1] - len(text.encode()))
    files = shipped_files(fam, run)
    written = copy_run(run, dest, files, fam.shipped_folders, force=force, budget=budget)
    path = dest / SHIPPED
    write_text_atomic(path, text)
    return [*written, path]
