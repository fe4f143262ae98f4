"""The paper's conjectures and future work, judged (``claims.md``'s second section): its open
angle (§IV-B, §V: the deterministic policy shoots to one side and fails once the goalie learns
to block it; a stochastic policy would learn the open angle, ``benchmark.reports.open_angle``)
and its case for primitives (§I, §V: they compose into a complex skill,
``benchmark.reports.composition``). A claim about a policy is decided run by run; the one
about composition, a claim about the end-to-end learner, on its runs."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from baselines.registry import families, is_learned, is_play
from benchmark.core.paper import TRAINED
from benchmark.core.paths import (
    PLAY_BEST_CHOICE,
    PLAY_BEST_ON_PLAY_CHOICE,
    policy_dir,
    split_run_name,
)
from benchmark.core.stats import (
    binomial_tail,
    holm_adjusted,
    mcnemar_exact,
    run_level_interval,
    two_family_interval,
    wilson_interval,
)
from benchmark.protocol.composition import candidates, composed_skills
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import Side, sides
from benchmark.reports.markdown import interval_text
from benchmark.reports.open_angle import open_angle_rows
from benchmark.reports.presentation import shown
from benchmark.reports.tables import p_text
from benchmark.reports.verdicts import (
    FAILS,
    FAILS_BELOW,
    HOLDS,
    ONE_SIDE_FROM,
    OPEN_ANGLE_DROP,
    OPEN_ANGLE_SHARE,
    SIGNIFICANCE,
    UNSURE,
    ci_text,
    runs_verdict,
    side_named,
)
from benchmark.training.runs import VALIDATION


def _paper_ddpg() -> str:
    return next(f.name for f in families() if shown(f).paper_column == TRAINED)


def _shooter_rows(record: Record, family: str) -> tuple[list[dict], dict | None]:
    """A family's shoot-goalie open-angle rows: its protocol runs, and its pooled row."""
    rows = [r for r in open_angle_rows(record) if r["skill"] == "shoot-goalie"]
    runs = [r for r in rows if r["controller"].startswith(f"{family}-seed") and not r["problem"]]
    pooled = next((r for r in rows if r["controller"] == f"{family} (pooled)"), None)
    return runs, pooled


def _larger_side(r: dict) -> tuple[float, float, float]:
    """The share of the side a run scores more often on, with its Wilson interval."""
    if r["left"] >= r["right"]:
        return r["left_share"], r["left_ci95_low"], r["left_ci95_high"]
    return 1 - r["left_share"], 1 - r["left_ci95_high"], 1 - r["left_ci95_low"]


def one_side(record: Record) -> dict | None:
    """A claim about a policy: each DDPG run tested on its own, Holm-corrected across runs."""
    runs, _ = _shooter_rows(record, _paper_ddpg())
    if not runs or any(r["goals"] == 0 for r in runs):
        return None
    sides_ = [_larger_side(r) for r in runs]
    ps = [
        binomial_tail(max(r["left"], r["right"]), r["goals"], ONE_SIDE_FROM, "greater")
        for r in runs
    ]
    follows = [q < SIGNIFICANCE for q in holm_adjusted(ps)]
    verdict, others = runs_verdict([r["controller"] for r in runs], follows)
    parts = [
        f"{r['controller']}: {r['left']} left / {r['right']} right, larger side "
        f"{interval_text(share, low, high)}"
        for r, (share, low, high) in zip(runs, sides_, strict=True)
    ]
    return {
        "claim": "the deterministic policy shoots to one side (§IV-B, Fig. 5: 498 of 500 goals)",
        "measured": f"{sum(follows)} of {len(runs)} runs one-sided{others}. " + "; ".join(parts),
        "test": "each DDPG run's goals on shoot-goalie by side; a run is one-sided when an exact "
        f"binomial test rejects a larger-side share <= {ONE_SIDE_FROM} (Holm-corrected across "
        f"the runs, p < {SIGNIFICANCE}); holds if every run is, does not hold if none is",
        "verdict": verdict,
    }


def _best_response_part(r: dict) -> str:
    low, high = wilson_interval(r["best_response_successes"], r["episodes"])
    return (
        (
            f"{r['controller']}: {r['default_rate']:.3f} -> "
            f"{interval_text(r['best_response_rate'], low, high)} against a goalie at its y*, "
            f"{r['difference']:+.3f} "
            f"{ci_text(r['ci95_low'], r['ci95_high'])}, {p_text(r['mcnemar_p'])}"
        ),
        low,
        high,
    )


def fails_when_blocked(record: Record) -> dict | None:
    runs, _ = _shooter_rows(record, _paper_ddpg())
    if not runs or any("difference" not in r for r in runs):
        return None
    parts = []
    for r in runs:
        text, _, _ = _best_response_part(r)
        parts.append(text + f" (y* {r['goalie_y_m']:+.2f} m)")
    ps = [
        binomial_tail(r["best_response_successes"], r["episodes"], FAILS_BELOW, "less")
        for r in runs
    ]
    follows = [q < SIGNIFICANCE for q in holm_adjusted(ps)]
    verdict, others = runs_verdict([r["controller"] for r in runs], follows)
    return {
        "claim": "the deterministic policy fails once the goalie learns to block its side (§IV-B)",
        "measured": f"{sum(follows)} of {len(runs)} runs fail{others}. " + "; ".join(parts),
        "test": "each DDPG run's 500 evaluation episodes replayed with the goalie standing where "
        "it would have blocked the most of that run's goals (results/open_angle.md), paired "
        f"with its default cell; a run fails when an exact binomial test rejects a success "
        f"rate >= {FAILS_BELOW} against that goalie (Holm-corrected across the runs, "
        f"p < {SIGNIFICANCE}); holds if every run fails, does not hold if none does",
        "verdict": verdict,
    }


def _open_angle_summary(runs: list[dict]) -> str:
    """A family's shooters over its runs: mean left share, loss to the best response and
    success against the reactive goalie."""
    reactive = [r["reactive_rate"] for r in runs if r.get("reactive_rate") is not None]
    shown = f", against the reactive goalie {np.mean(reactive):.3f}" if reactive else ""
    larger = np.mean([_larger_side(r)[0] for r in runs])
    return (
        f"larger side {larger:.3f}, against its best response "
        f"{np.mean([r['difference'] for r in runs]):+.3f}{shown} (means over {len(runs)} runs)"
    )


def stochastic_open_angle(record: Record) -> dict | None:
    """A claim about a policy, run by run: each run of the stochastic mode must shoot to both
    sides and lose at most OPEN_ANGLE_DROP to its best-response goalie."""
    stochastic = next((f.name for f in families() if shown(f).stochastic), None)
    if stochastic is None:
        return None
    runs, _ = _shooter_rows(record, stochastic)
    if not runs or any("difference" not in r for r in runs):
        return None
    lo, hi = OPEN_ANGLE_SHARE
    follows, fails = [], []
    for r in runs:
        share_ok = lo <= r["left_ci95_low"] and r["left_ci95_high"] <= hi
        share_out = r["left_ci95_high"] < lo or r["left_ci95_low"] > hi
        drop_ok, drop_out = r["ci95_low"] >= -OPEN_ANGLE_DROP, r["ci95_high"] < -OPEN_ANGLE_DROP
        follows.append(share_ok and drop_ok)
        fails.append(share_out or drop_out)
    verdict, others = runs_verdict([r["controller"] for r in runs], follows)
    if not all(follows) and not all(fails):
        verdict = verdict if any(follows) else UNSURE
    beside = []
    mean_mode = next((f.runs_family for f in families() if f.name == stochastic), None)
    for name in dict.fromkeys([mean_mode, *(f.name for f in families() if f.learned)]):
        if name in (None, stochastic):
            continue
        theirs, _ = _shooter_rows(record, name)
        if theirs and all("difference" in r and r["goals"] for r in theirs):
            beside.append(f"{name}: {_open_angle_summary(theirs)}")
    return {
        "claim": "a stochastic policy learns the open angle: both sides, and nothing for a "
        "goalie to learn (§V)",
        "measured": f"{stochastic}: {sum(follows)} of {len(runs)} runs do{others}: "
        f"{_open_angle_summary(runs)}. Beside it, " + "; ".join(beside),
        "test": f"each run of {stochastic} on its own: the left share's 95 % Wilson interval "
        f"inside [{lo}, {hi}], and the paired difference against its best-response goalie "
        f"above -{OPEN_ANGLE_DROP} (95 % bootstrap interval); does not hold if every run lies "
        "wholly outside on either",
        "verdict": verdict,
    }


LEARNED_NOTHING_BELOW = 0.01  # ours: a run whose best validation snapshot scores under 1 %


def _best_validation(record: Record, name: str) -> tuple[int, int] | None:
    """A shipped run's best snapshot on its validation episodes (successes, episodes)."""
    family, seed = split_run_name(name)
    path = policy_dir(family, "attack", seed, record.root) / VALIDATION
    if seed is None or not path.is_file():
        return None
    record = json.loads(path.read_text())
    return max(record["successes"].values()), record["episodes"]


def _learned(record: Record, runs: list[Side]) -> str:
    """Whether the end-to-end runs learned anything, from their best validation snapshots."""
    best = {s.name: _best_validation(record, s.name) for s in runs}
    shown = ", ".join(f"{n} {b[0]}/{b[1]}" if b else f"{n} unknown" for n, b in best.items())
    known = [b for b in best.values() if b is not None]
    if len(known) == len(best) and all(k / n < LEARNED_NOTHING_BELOW for k, n in known):
        return f"every run learned nothing (best validation snapshot under 1 %: {shown})"
    return f"best validation snapshots: {shown}"


CHOSEN = {
    "play-best": "its primitives chosen each on its own validation episodes",
    "play-best-on-play": "its primitives chosen on the play's own validation episodes",
}


def _chosen_choice(path: Path) -> dict[str, str]:
    """skill -> cell of a choice file's chosen rows (``protocol.composition.write_choice``)."""
    with path.open(newline="") as f:
        return {r["skill"]: r["controller"] for r in csv.DictReader(f) if r["chosen"] == "True"}


def better_chosen_play(record: Record) -> tuple[str, str]:
    """(play, why): which of play-best (primitives chosen each on its own validation) and
    play-best-on-play (chosen on the play's, attack's validation) stands for composition: the
    one whose play scored more on attack's validation episodes, play-best on a tie, and
    play-best whenever the on-play choice is missing, unplayed or scored another play-best
    than today's (both scores are in ``play_best_on_play.csv``)."""
    on_play = record.root / PLAY_BEST_ON_PLAY_CHOICE
    best_file = record.root / PLAY_BEST_CHOICE
    played = record.cell_files("attack", "play-best-on-play", "default")
    if not on_play.is_file() or not best_file.is_file() or not played:
        return "play-best", "play-best-on-play has no choice or no file yet"
    with on_play.open(newline="") as f:
        rows = list(csv.DictReader(f))
    stages = [r for r in rows if r["skill"] != "attack"]
    final = next(r for r in reversed(stages) if r["chosen"] == "True")
    scored = next(r for r in rows if r["skill"] == "attack")
    best = _chosen_choice(best_file)
    today = "play-best: " + " + ".join(best[r["skill"]] for r in stages if r["chosen"] == "True")
    if scored["controller"] != today:
        return "play-best", "play-best's primitives changed since play-best-on-play was chosen"
    mine, theirs, n = (
        int(final["successes"]),
        int(scored["successes"]),
        final["validation_episodes"],
    )
    why = f"on attack's {n} validation episodes play-best-on-play {mine}, play-best {theirs}"
    return ("play-best-on-play" if mine > theirs else "play-best"), why + _unseen(record, rows)


def _unseen(record: Record, rows: list[dict]) -> str:
    """What a choice did not see: the candidates shipped since it was made, or nothing."""
    seen = {(r["skill"], r["controller"]) for r in rows if r["skill"] != "attack"}
    now = {(s, c.name) for s in composed_skills() for c in candidates(s, record.root)}
    if now <= seen:
        return ""
    return (
        f"; chosen before {len(now - seen)} of today's {len(now)} candidates were shipped "
        "(python -m benchmark composition chooses again)"
    )


def _primitives_kind(record: Record, play: str) -> str:
    """``hand-coded``, ``learned`` or ``mixed`` (naming them): what a chosen play is made of."""
    choice = record.root / (PLAY_BEST_CHOICE if play == "play-best" else PLAY_BEST_ON_PLAY_CHOICE)
    parts = _chosen_choice(choice)
    if all(cell == "handcoded" for cell in parts.values()):
        return "hand-coded"
    if all(cell != "handcoded" for cell in parts.values()):
        return "learned"
    return "mixed (" + ", ".join(f"{s}: {c}" for s, c in parts.items()) + ")"


def _learned_plays(record: Record, learner: list[Side], family_of) -> list[tuple[str, str]]:
    """(measured, verdict) of each learned play family (its runs' mean) against the end-to-end
    learner's runs: two families of runs, each resampled on its own (``two_family_interval``)."""
    e2e = [s.runs[0]["success"].to_numpy(float) for s in learner]
    out = []
    for fam in (f for f in families() if f.runs_of and is_play(f.name)):
        runs = [s for s in sides(record, "attack", "default")
                if family_of(s) == fam.name and not s.pooled]  # fmt: skip
        if not runs:
            continue
        mine = [s.runs[0]["success"].to_numpy(float) for s in runs]
        gain = float(np.mean([m.mean() for m in mine]) - np.mean([e.mean() for e in e2e]))
        low, high = two_family_interval(mine, e2e)
        verdict = HOLDS if low > 0 else FAILS if high < 0 else UNSURE
        out.append((f"{fam.name} ({len(runs)} runs) {gain:+.3f} {ci_text(low, high)}", verdict))
    return out


def primitives_compose(record: Record) -> dict | None:
    """The paper's case for primitives (§I, §V): the better chosen play (``better_chosen_play``)
    against the end-to-end learner on attack, a claim about the learner decided on its runs
    (each paired with the play's run), its verdict saying what the chosen play is made of;
    beside it, each play of one learned family's runs against the learner, so that the claim
    says whether it holds for learned primitives too; left out until both have files."""
    name, why = better_chosen_play(record)
    play = side_named(record, "attack", "default", name)
    family_of = lambda s: split_run_name(s.name.removesuffix(" (pooled)"))[0]  # noqa: E731
    learners = [
        s
        for s in sides(record, "attack", "default")
        if is_learned(family_of(s)) and not is_play(family_of(s)) and not s.pooled
    ]
    if play is None or not learners:
        return None
    e2e = family_of(learners[0])
    runs = [s for s in learners if family_of(s) == e2e]
    diffs = [s.runs[0]["success"].to_numpy(float) - play.runs[0]["success"].to_numpy(float)
             for s in runs]  # fmt: skip
    gain = -float(np.mean([d.mean() for d in diffs]))
    low, high = (-h for h in reversed(run_level_interval(diffs, "mean")))
    ps = [mcnemar_exact(int((d < 0).sum()), int((d > 0).sum())) for d in diffs]
    beaten = [s.name for s, d, q in zip(runs, diffs, holm_adjusted(ps), strict=True)
              if q < SIGNIFICANCE and d.mean() < 0]  # fmt: skip
    learned = _learned(record, runs)
    verdict = HOLDS if low > 0 else FAILS if high < 0 else UNSURE
    kind = _primitives_kind(record, name)
    of_learned = _learned_plays(record, runs, family_of)
    shown_learned = "; ".join(m for m, _ in of_learned)
    learned_verdict = ", ".join(f"{m.split(' ')[0]}: {v}" for m, v in of_learned)
    return {
        "claim": "primitive skills compose into a more complex skill (better than learning it "
        "end to end)",
        "measured": f"attack: {name} {play.runs[0]['success'].mean():.3f} ({CHOSEN[name]}; "
        f"the better chosen of the two plays: {why}) minus each {e2e} run: {gain:+.3f} "
        f"{ci_text(low, high)} over {len(runs)} runs; {name} beats {len(beaten)} of {len(runs)} "
        f"runs (Holm). The end-to-end learner, with the budget of its primitives together: "
        f"{learned}. Each play of one learned family's runs minus the {e2e} runs: "
        f"{shown_learned or 'none has files'}",
        "test": f"{name} minus each {e2e} run on the same 500 episodes, run paired with run; "
        "the mean over runs with a 95 % stratified bootstrap over runs and episodes: holds if "
        "it lies above 0, does not hold if below; each run's exact McNemar, Holm-corrected "
        f"(p < {SIGNIFICANCE}); each learned family's play: the mean over its runs minus the "
        "learner's, with a 95 % bootstrap of each family's runs and their episodes on its own",
        "verdict": f"{verdict} for {kind} primitives"
        + (f"; with learned primitives: {learned_verdict}" if of_learned else ""),
    }
