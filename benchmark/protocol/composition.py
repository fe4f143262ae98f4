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
reach (10 candidates per primitive give 1,000 plays of 200 episodes); one pass plays 30, and
says which combination each score is of. Its last row scores play-best's play on the same
episodes, so that the composition claim can take the better chosen of the two on validation.
"""

from __future__ import annotations

from pathlib import Path

from baselines.registry import composed_play, families
from benchmark.core.atomic import csv_text, write_text_atomic
from benchmark.core.seeds import train_validation_seeds
from benchmark.protocol.harness import Cell, evaluate

VALIDATION_EPISODES = 200  # the trainers' validation count (docs/protocol.md)
HEADER = ["skill", "controller", "validation_episodes", "successes", "chosen"]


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


def choose_on_play(
    root: Path, play_best: dict[str, str], episodes: int = VALIDATION_EPISODES, workers: int = 2
) -> list[dict]:
    """play-best-on-play's choice (this module's docstring): a row per (primitive, candidate)
    with the play's successes on attack's validation episodes, the chosen one marked, then a
    row (skill ``attack``) of ``play_best``'s play (its cells per primitive) on them."""
    seeds = train_validation_seeds(episodes)
    skills = composed_skills()
    scores: dict[tuple[str, ...], int] = {}

    def score(choice: dict[str, str]) -> int:
        key = tuple(choice[s] for s in skills)
        if key not in scores:
            label = f"{ATTACK}/" + " + ".join(key)
            play = composed_play(choice, root)
            cell = Cell(ATTACK, PLAY_BEST_ON_PLAY)
            records = evaluate(cell, episodes, workers, seeds=seeds, label=label, controller=play)
            scores[key] = sum(r["success"] for r in records)
        return scores[key]

    chosen = dict.fromkeys(skills, "handcoded")
    rows = []
    for skill in skills:
        tried = [(c.name, score({**chosen, skill: c.name})) for c in candidates(skill, root)]
        stage = _scored_rows(skill, tried, episodes)
        chosen[skill] = next(r["controller"] for r in stage if r["chosen"])
        rows += stage
    rows.append(
        {
            "skill": ATTACK,
            "controller": "play-best: " + " + ".join(play_best[s] for s in skills),
            "validation_episodes": episodes,
            "successes": score(play_best),
            "chosen": False,
        }
    )
    return rows


def write_choice(rows: list[dict], path: Path) -> Path:
    write_text_atomic(path, csv_text(HEADER, ([r[h] for h in HEADER] for r in rows)))
    return path
