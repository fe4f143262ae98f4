"""play-best's choice: for each primitive a play composes, the controller that scores best on it
on validation seeds (the trainers' held-out block, never the evaluation seeds), recorded in
``results/composition/play_best.csv`` for ``play-best`` to read.

The candidates are the hand-coded controller and every shipped run of each family a play is
made of (``Family.composition`` with ``runs_of``); a tie goes to the first in that order (the
hand-coded one, then the families in registration order, seeds ascending).

``play-best-on-play`` is chosen on the play itself instead (``choose_on_play``): one pass of
coordinate ascent from the hand-coded play, a primitive at a time in stage order, each
candidate scored by the play's successes on attack's own validation episodes (the same
held-out seed block on the attack skill, never evaluation seeds). A full search is out of
reach (every candidate of each primitive with every other's: with five seeds of three
families, 16 candidates give 4,096 plays of 200 episodes); one pass plays 48, and says which
combination each score is of. Its last row scores play-best's play on the same
episodes, so that the composition claim can take the better chosen of the two on validation.

Each row names the policies of the play it scored (``policies``: ``handcoded`` or the first
12 hex digits of a shipped actor's sha256, per primitive). A play's score is a function of its
primitives and the seeds, so a choice made again takes the score of a play already scored with
the same policies on the same episodes from the last choice (``known``), and plays only the
rest: a retrained run changes the plays it is in, not the other 40-odd.
"""

from __future__ import annotations

import csv
import hashlib
from collections.abc import Mapping
from pathlib import Path

from baselines.registry import composed_play, families, family
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.paths import policy_dir, split_run_name
from benchmark.core.seeds import train_validation_seeds
from benchmark.protocol.harness import Cell, evaluate

VALIDATION_EPISODES = 200  # the trainers' validation count (docs/protocol.md)
HEADER = ["skill", "controller", "validation_episodes", "successes", "chosen"]
POLICIES = "policies"  # play-best-on-play's rows: the scored play's policies (``fingerprint``)


def composed_skills() -> tuple[str, ...]:
    """The primitives the registered plays compose (every play composes the same ones)."""
    found = {f.composition.skills for f in families() if f.composition}
    if len(found) != 1:
        raise ValueError(f"the plays compose different skills: {sorted(found)}")
    return found.pop()


def candidates(skill: str, root: Path) -> list[Cell]:
    """The controllers play-best may take for a primitive: hand-coded, then every shipped run
    of each family whose runs make a play."""
    played = [f.runs_of for f in families() if f.composition and f.runs_of]
    cells = [Cell(skill, "handcoded")]
    for fam in (f for f in families() if f.name in played):
        cells += [Cell(skill, fam.name, training_seed=k) for k in fam.shipped_seeds(skill, root)]
    return cells


def choose_best(root: Path, episodes: int = VALIDATION_EPISODES, workers: int = 2) -> list[dict]:
    """Every candidate's successes on the validation seeds, and which one each primitive
    takes (one row per candidate)."""
    seeds = train_validation_seeds(episodes)
    rows = []
    for skill in composed_skills():
        scored = []
        for cell in candidates(skill, root):
            records = evaluate(cell, episodes, workers, seeds=seeds, label=f"{skill}/{cell.name}")
            scored.append((cell.name, sum(r["success"] for r in records)))
        rows += _scored_rows(skill, scored, episodes)
    return rows


def _scored_rows(skill: str, scored: list[tuple[str, int]], episodes: int) -> list[dict]:
    """A primitive's rows of a choice: each (cell, successes), the most successful chosen (a
    tie to the first)."""
    best = max(range(len(scored)), key=lambda i: (scored[i][1], -i))
    return [
        {
            "skill": skill,
            "controller": name,
            "validation_episodes": episodes,
            "successes": k,
            "chosen": i == best,
        }
        for i, (name, k) in enumerate(scored)
    ]


ATTACK = "attack"  # the skill the plays play
PLAY_BEST_ON_PLAY = "play-best-on-play"


def fingerprint(skill: str, cell: str, root: Path) -> str:
    """The policy a candidate plays on ``skill``: a controller without a shipped run by its
    name (``handcoded``), a shipped run by the first 12 hex digits of its policy file's
    sha256 under ``root``."""
    name, seed = split_run_name(cell)
    if seed is None:
        return cell
    path = policy_dir(name, skill, seed, root) / family(name).policy_file
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def known_scores(path: Path, episodes: int) -> dict[str, int]:
    """The scores of a committed on-play choice, by the ``policies`` of each play scored on
    ``episodes`` validation episodes: what a choice made again need not play again. Nothing
    where there is no such file, or it predates the column."""
    if not path.is_file():
        return {}
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    return {
        r[POLICIES]: int(r["successes"])
        for r in rows
        if r.get(POLICIES) and int(r["validation_episodes"]) == episodes
    }


def choose_on_play(
    root: Path,
    play_best: dict[str, str],
    episodes: int = VALIDATION_EPISODES,
    workers: int = 2,
    known: Mapping[str, int] | None = None,
    out=print,
) -> list[dict]:
    """play-best-on-play's choice (this module's docstring): a row per (primitive, candidate)
    with the play's successes on attack's validation episodes, the chosen one marked, then a
    row (skill ``attack``) of ``play_best``'s play (its cells per primitive) on them. A play
    whose ``policies`` are in ``known`` takes that score instead of being played."""
    seeds = train_validation_seeds(episodes)
    skills = composed_skills()
    scores = dict(known or {})
    reused, played = set(), set()

    def policies(choice: dict[str, str]) -> str:
        return " ".join(fingerprint(s, choice[s], root) for s in skills)

    def score(choice: dict[str, str]) -> int:
        key = policies(choice)
        if key in scores:
            if key not in played:
                reused.add(key)
        else:
            label = f"{ATTACK}/" + " + ".join(choice[s] for s in skills)
            play = composed_play(choice, root)
            cell = Cell(ATTACK, PLAY_BEST_ON_PLAY)
            records = evaluate(cell, episodes, workers, seeds=seeds, label=label, controller=play)
            scores[key] = sum(r["success"] for r in records)
            played.add(key)
        return scores[key]

    chosen = dict.fromkeys(skills, "handcoded")
    rows = []
    for skill in skills:
        stage = []
        tried = []
        for c in candidates(skill, root):
            choice = {**chosen, skill: c.name}
            tried.append((c.name, score(choice)))
            stage.append(policies(choice))
        scored = _scored_rows(skill, tried, episodes)
        for row, key in zip(scored, stage, strict=True):
            row[POLICIES] = key
        chosen[skill] = next(r["controller"] for r in scored if r["chosen"])
        rows += scored
    rows.append(
        {
            "skill": ATTACK,
            "controller": "play-best: " + " + ".join(play_best[s] for s in skills),
            "validation_episodes": episodes,
            "successes": score(play_best),
            "chosen": False,
            POLICIES: policies(play_best),
        }
    )
    kept = f"{len(reused)} scores kept from the last choice"
    out(f"play-best-on-play: {len(played)} plays played, {kept}")
    return rows


def write_choice(rows: list[dict], path: Path) -> Path:
    """A choice's rows as CSV (``HEADER``, and ``policies`` where the rows carry it)."""
    header = HEADER + [POLICIES] * all(POLICIES in r for r in rows)
    write_text_atomic(path, csv_text(header, ([r[h] for h in header] for r in rows)))
    return path
