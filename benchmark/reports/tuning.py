"""The table of a family's tuning (``results/tuning/<family>/<skill>.md``), from its CSV alone:
every trial, the values chosen (the best completed trial's; the earlier of equals) and the
effort (trials × steps, CPU seconds)."""

from __future__ import annotations

import csv
from pathlib import Path

from baselines.registry import family
from benchmark.core.atomic import write_text_atomic
from benchmark.protocol.tuning import TRIAL_HEADER, best_trial, budget_unit, tuning_description
from benchmark.reports.markdown import md_header, md_row


def tuning_markdown(csv_path: Path) -> str:
    fam, skill = csv_path.parent.name, csv_path.stem
    with csv_path.open(newline="") as f:
        reader = csv.DictReader(f)
        space = [h for h in reader.fieldnames or [] if h not in TRIAL_HEADER]
        rows = list(reader)
    steps = max((int(r["steps"]) for r in rows), default=0)
    cpu_s = cpu_text(rows)
    unit = budget_unit(family(fam))
    finished = sum(r["state"] in FINISHED for r in rows)
    md = [
        f"# Tuning: {fam} on {skill}",
        "",
        f"{tuning_description(fam)} {finished} trials of at most {steps:,} {unit}"
        f"{killed_text(rows)}; effort {finished} × {steps:,} {unit} at most, {cpu_s}. Written "
        "by `python -m benchmark tune`.",
        "",
        *md_header(["trial", "state", "value", f"last {unit.removesuffix('s')}", *space]),
        *(
            md_row([r["trial"], r["state"], r["value"], r["last_step"], *(r[k] for k in space)])
            for r in rows
        ),
        "",
    ]
    best = best_trial(rows)
    if best is not None:
        chosen = ", ".join(f"`{k} = {best[k]}`" for k in space if best[k] != "")
        md.append(f"Chosen (trial {best['trial']}, {float(best['value']):.3f}): {chosen}.")
    elif any(r["state"] == "complete" for r in rows):
        md.append(
            "Chosen: none. No completed trial's last validations succeeded in any episode, so "
            "the data choose no values and the family keeps its own."
        )
    else:
        md.append("Chosen: none yet (no trial completed).")
    return "\n".join(md) + "\n"


FINISHED = ("complete", "pruned")  # a "fail" is a trial killed with its process


def cpu_text(rows: list[dict[str, str]]) -> str:
    """The trials' CPU seconds, or what of them is unknown (a trial whose log kept none)."""
    known = [float(r["cpu_s"]) for r in rows if r["cpu_s"] != ""]
    if len(known) == len(rows):
        return f"{sum(known):,.0f} CPU s of training"
    if not known:
        return "its CPU seconds unknown (its trials' logs kept none)"
    return (
        f"{sum(known):,.0f} CPU s of training for {len(known)} of its {len(rows)} trials (the "
        "rest unknown)"
    )


def killed_text(rows: list[dict[str, str]]) -> str:
    """What a study's killed trials were, where it has any: each is tried again once, with
    the same values, as a trial of its own (``benchmark.protocol.tuning``), and the CPU
    seconds it spent count in the effort."""
    killed = [r["trial"] for r in rows if r["state"] == "fail"]
    if not killed:
        return ""
    if len(killed) == 1:
        return f" (trial {killed[0]} was killed with its process and tried again)"
    return f" (trials {', '.join(killed)} were killed with their processes and tried again)"


def write_tuning_table(csv_path: Path) -> Path:
    path = csv_path.with_suffix(".md")
    write_text_atomic(path, tuning_markdown(csv_path))
    return path
