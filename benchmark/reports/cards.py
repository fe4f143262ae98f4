"""A card per shipped run (``results/policies/<family>/<skill>/seed<K>/README.md``), as RL Zoo
and the Hugging Face model cards give a shipped agent: what it is, its budget and compute, its
rates with intervals on default and reality-gap (every mode that plays its runs), how to load
it in one line, and its learning curve. Written by ``tables`` from the run's own files and the
committed per-episode files, so ``check`` holds every card to them."""

from __future__ import annotations

import json
from pathlib import Path

from baselines.registry import families, learned_families
from benchmark.core.paths import learned_render, policy_dir, shipped_seeds
from benchmark.core.stats import wilson_interval
from benchmark.protocol.provenance import training_compute
from benchmark.protocol.record import Record
from benchmark.protocol.store import shipped_problem
from benchmark.reports.markdown import interval_text, md_header
from benchmark.sim.params import TABLE_PROFILES
from benchmark.skills import SKILLS
from benchmark.training.runs import VALIDATION
from benchmark.training.snapshots import is_unstable, snapshot_step

CARD = "README.md"


def _rates(record: Record, skill: str, seed: int, modes: list[str]) -> list[str]:
    lines = []
    for mode in modes:
        for profile in TABLE_PROFILES:
            files = [p for k, p in record.cell_files(skill, mode, profile) if k == seed]
            if not files:
                continue
            df = record.episodes(files[0])
            k, n = int(df["success"].sum()), len(df)
            lo, hi = wilson_interval(k, n)
            mark = "" if record.problem(files[0]) is None else " (not the protocol's)"
            lines.append(f"| {mode} | {profile} | {interval_text(k / n, lo, hi)} | {n}{mark} |")
    return lines


def card_text(record: Record, name: str, skill: str, seed: int) -> str:
    fam = next(f for f in families() if f.name == name)
    folder = policy_dir(name, skill, seed, record.root)
    said = fam.describe_run(folder) if fam.describe_run is not None else None
    modes = [
        f.name for f in families() if f.learned and not f.composition and f.runs_family == name
    ]
    compute = training_compute(folder)
    wall, cpu = compute["training_wall_s"], compute["training_cpu_s"]
    md = [
        f"# {name} · {skill} · training seed {seed}",
        "",
        f"{fam.about}. "
        + (
            "A shipped run of the benchmark's protocol"
            if (problem := shipped_problem(folder)) is None
            else f"A shipped run that is not the protocol's: {problem}"
        )
        + "; its files are this folder's (`config.json` or `policy.json` hold its config).",
        "",
        "```python",
        "from benchmark import load_controller",
        f'controller = load_controller("{name}", "{skill}", training_seed={seed})',
        "```",
        "",
        f"    python -m benchmark evaluate --skill {skill} --controller {name} "
        f"--training-seed {seed}",
        "",
        "## Training",
        "",
    ]
    if said is not None:
        budget = said.config.get(fam.budget_field) if fam.budget_field else None
        md.append(f"- budget: {budget:,} {said.unit}; ran {said.done:,}" if budget else
                  f"- ran {said.done:,} {said.unit}")  # fmt: skip
    md.append(
        "- compute: "
        + ("unknown" if wall is None else f"{wall:,.0f} s of its processes' time")
        + ("" if cpu is None else f", {cpu:,.0f} CPU s")
    )
    if (folder / VALIDATION).is_file():
        validation = json.loads((folder / VALIDATION).read_text())
        md += _actor_lines(validation)
    md += [
        "",
        "## Success on the 500 evaluation episodes",
        "",
        *md_header(["mode", "profile", "success [95 % Wilson]", "episodes"]),
        *_rates(record, skill, seed, modes),
    ]
    if seed == 1:  # figures draws one episode of each family's seed 1 run per skill
        md += [
            "",
            "## On the field (episode seed 0, default profile)",
            "",
            f"![{name} {skill} seed 1](../../../../{learned_render(name, skill)})",
        ]
    if (folder / VALIDATION).is_file():  # Fig. 4's points: the evaluation episodes stay out
        validation = json.loads((folder / VALIDATION).read_text())
        counts = sorted(validation["successes"].items(), key=lambda c: snapshot_step(c[0]))
        n = validation["episodes"]
        md += [
            "",
            f"## Learning curve (each snapshot on the {n} validation episodes)",
            "",
            *md_header(["step", "success"]),
            *(f"| {snapshot_step(name):,} | {k / n:.2f} |" for name, k in counts),
        ]
    return "\n".join(md) + "\n"


def _actor_lines(validation: dict) -> list[str]:
    """Which snapshot the run's actor is, and its best-validation snapshot beside it."""
    counts, n = validation["successes"], validation["episodes"]
    best = validation["chosen"]
    final = max(counts, key=snapshot_step)
    if validation.get("actor") != "final":  # a run from before final policies shipped
        line = (
            f"- its actor: `{best}`, the snapshot that succeeded most on {n} validation "
            f"episodes ({counts[best]} of them)"
        )
        if best != final:
            line += (
                f"; its final snapshot, `{final}` ({counts[final]} of {n}), was not shipped "
                "(the protocol before issue 51)"
            )
        return [line]
    lines = [f"- its actor: `{final}`, the final snapshot ({counts[final]} of {n} validation "
             "episodes), as the paper evaluates final policies (§IV-B)"]  # fmt: skip
    if best != final:
        lines.append(
            f"- its best on validation: `{best}` ({counts[best]} of {n}), shipped as `best.npz`"
        )
    if is_unstable(validation):
        lines.append(
            "- **unstable**: its final snapshot's validation rate is more than 0.10 below its "
            "best's (training did not hold what it reached)"
        )
    return lines


def cards(record: Record) -> dict[Path, str]:
    """Every shipped run's card, by path."""
    return {
        policy_dir(fam.name, skill, seed, record.root) / CARD: card_text(
            record, fam.name, skill, seed
        )
        for fam in learned_families()
        for skill in SKILLS
        for seed in shipped_seeds(fam.name, skill, record.root)
    }
