"""The docs' counts of the record, computed (issue 52): a sentence in README.md, docs/ or
examples/ that gives how many seeds, runs or env ids the record has holds the number in a
marked block, ``<!-- fact: seeds -->1–5<!-- /fact -->``, which ``python -m benchmark tables``
fills from the code and the record (``benchmark.reports.doc_blocks``) and
``tests/test_docs.py`` holds to them. A
number measured once (a timing, a count of the cells a run played that day) sits in a dated
block instead, ``<!-- measured: 2026-12-20 -->...<!-- /measured -->``: it says when, so it
cannot go stale. Any other number of seeds, runs or env ids in prose is a finding of
``unmarked_counts``.

The facts: ``seeds`` (the protocol's training seeds), ``seeds:KEY`` (those of a
``PROTOCOL_FEWER_SEEDS`` key, such as ``cmaes-dr`` or ``td3/attack``, or of the ablation plan:
``seeds:ablation``), ``seed-count`` and ``seed-count:KEY`` (the same as a word), ``runs:protocol``
(the runs ``make train`` trains), ``runs:ablation`` (the ablation plan's), ``runs:shipped``
(the runs under ``results/policies/``), ``runs:backfilled`` (those whose ``shipped.json`` was
written after they shipped), ``actors:protocol`` (the protocol's runs that train a neural
actor), ``env-ids`` (the registered ``SSL/`` gym ids, as a word) and ``train-hours`` (the
shipped runs' training compute in core-hours, from ``results/compute.csv``).
"""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym

from baselines.registry import family
from benchmark.core.atomic import write_text_atomic
from benchmark.core.errors import BadInput
from benchmark.protocol.plans import (
    ABLATION_PLAN,
    PROTOCOL_FEWER_SEEDS,
    PROTOCOL_SEEDS,
    Plan,
    load_plan,
    plan_runs,
)
from benchmark.training.runs import SHIPPED

FACT = re.compile(r"<!-- fact: ([\w:/-]+) -->(.*?)<!-- /fact -->", re.S)
MEASURED = re.compile(r"<!-- measured: (\S+) -->(.*?)<!-- /measured -->", re.S)
DATE = re.compile(r"\d{4}-\d{2}-\d{2}")
WORDS = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
]
_NUMBER = r"(?:\d[\d,]*|" + "|".join(WORDS[1:]) + ")"
# "5 runs", "three training seeds", "four re-shipped runs", "seeds 1–3", "five env ids"
COUNT = re.compile(
    rf"\b{_NUMBER}(?: [a-z-]+)? (?:seeds|runs|env ids|envs)\b|\bseeds? \d+ ?[–-] ?\d+\b",
    re.I,
)
# a block computed into the page (a fact, a measured block, a copied table such as the
# README's ``<!-- results: table2_summary.md -->``) and code: not prose that can go stale
_BLOCK = re.compile(r"<!-- ([\w-]+): [^>]*? -->.*?<!-- /\1 -->", re.S)
_CODE = re.compile(r"```.*?```|`[^`\n]*`|^    [^\n]*$", re.S | re.M)


def word(n: int) -> str:
    """``five`` for 5: counts up to twelve read as words in prose."""
    return WORDS[n] if 0 <= n < len(WORDS) else f"{n:,}"


def seed_range(seeds: tuple[int, ...]) -> str:
    """``1–5`` for consecutive seeds, else ``1, 3, 4``."""
    if list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))) and len(seeds) > 1:
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(map(str, seeds))


def _seeds(key: str | None) -> tuple[int, ...]:
    if key is None:
        return PROTOCOL_SEEDS
    if key == "ablation":
        return load_plan(ABLATION_PLAN).seeds
    if key not in PROTOCOL_FEWER_SEEDS:
        raise BadInput(f"no fact seeds:{key}: not a PROTOCOL_FEWER_SEEDS key, nor ablation")
    return PROTOCOL_FEWER_SEEDS[key]


def _shipped(root: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted((root / "policies").rglob(SHIPPED))]


def fact_values(results: Path) -> dict[str, Callable[[str | None], str]]:
    """Each fact's name and how to compute it from its argument (``seeds:KEY``'s KEY), given
    the results folder the record is in."""
    return {
        "seeds": lambda key: seed_range(_seeds(key)),
        "seed-count": lambda key: word(len(_seeds(key))),
        "runs": lambda key: _runs(key, results),
        "actors": lambda key: _actors(key),
        "env-ids": lambda key: word(sum(1 for k in gym.registry if k.startswith("SSL/"))),
        "train-hours": lambda key: _train_hours(results),
    }


def _train_hours(results: Path) -> str:
    """The shipped runs' training compute in core-hours (``compute.csv``: runs x compute per
    run, each a one-thread process), to one decimal."""
    with (results / "compute.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    total_s = sum(int(r["runs"]) * float(r["wall_s_per_run"]) for r in rows)
    return f"{total_s / 3600:.1f}"


def _runs(key: str | None, results: Path) -> str:
    if key == "protocol":
        return f"{len(plan_runs(Plan())):,}"
    if key == "ablation":
        return f"{len(plan_runs(load_plan(ABLATION_PLAN))):,}"
    if key == "shipped":
        return f"{len(_shipped(results)):,}"
    if key == "backfilled":
        return f"{sum(1 for r in _shipped(results) if 'backfilled' in r):,}"
    raise BadInput(f"no fact runs:{key}; runs takes protocol, ablation, shipped or backfilled")


def _actors(key: str | None) -> str:
    if key != "protocol":
        raise BadInput(f"no fact actors:{key}; actors takes protocol")
    runs = plan_runs(Plan())
    return f"{sum(1 for r in runs if family(r.family).budget_field == 'total_steps'):,}"


def computed(name: str, values: dict[str, Callable[[str | None], str]]) -> str:
    """The value of one fact (``seeds``, ``seeds:cmaes-dr``)."""
    base, _, key = name.partition(":")
    if base not in values:
        raise BadInput(f"no fact {base!r}; the facts: {', '.join(values)}")
    return values[base](key or None)


def stale_facts(text: str, values) -> list[tuple[str, str, str]]:
    """(fact, what the text says, what it is) for each block that disagrees."""
    found = []
    for m in FACT.finditer(text):
        value = computed(m.group(1), values)
        if m.group(2) != value:
            found.append((m.group(1), m.group(2), value))
    return found


def filled(text: str, values) -> str:
    """The text with every fact block holding its computed value."""
    return FACT.sub(
        lambda m: f"<!-- fact: {m.group(1)} -->{computed(m.group(1), values)}<!-- /fact -->", text
    )


def undated(text: str) -> list[str]:
    """Measured blocks whose date is not a date."""
    return [m.group(1) for m in MEASURED.finditer(text) if not DATE.fullmatch(m.group(1))]


def unmarked_counts(text: str) -> list[str]:
    """Each number of seeds, runs or env ids the prose gives outside a fact or measured block
    (code is not prose: a command's ``--seed 4`` is an example, not the record)."""
    prose = _CODE.sub(" ", _BLOCK.sub(" ", text))
    return [m.group(0) for m in COUNT.finditer(prose)]


def pages(repo: Path) -> list[Path]:
    """The files whose prose describes the record: the README, docs/ and examples/."""
    return [
        repo / "README.md",
        *sorted((repo / "docs").glob("*.md")),
        *sorted((repo / "examples").glob("*.py")),
    ]


def write_facts(repo: Path, results: Path) -> list[Path]:
    """Fill every page's fact blocks; the pages rewritten."""
    values = fact_values(results)
    written = []
    for page in (p for p in pages(repo) if p.is_file()):  # a root of one's own may have none
        text = page.read_text()
        new = filled(text, values)
        if new != text:
            write_text_atomic(page, new)
            written.append(page)
    return written
