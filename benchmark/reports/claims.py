"""Which of the paper's conclusions our measurements support: one row per claim, with our
figures, the test behind the verdict and the verdict (holds / does not hold / cannot
separate), all computed from the per-episode files and ``benchmark.core.paper``.

The paper's claims (abstract and §IV): the learned skills succeed at least as often as the
hand-coded ones; fine-tuning improves the hand-coded turn-and-shoot; CMA-ES fails go-to-ball and
turn-and-shoot but solves shoot-goalie; the learned skills are slower (a sign), by 0.29 s on
average (a size, judged on its own); the policies trained in simulation transfer to real robots
(6/7, 33/36, 11/12). Its open-angle conjecture (§IV-B, §V): the deterministic policy
shoots to one side, fails once the goalie learns to block that side, and a stochastic policy
would learn the open angle (``benchmark.reports.open_angle``). Its case for primitives (§I,
§V): they compose into a complex skill (``benchmark.reports.composition``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines.registry import families, is_learned, is_play
from benchmark.core.paper import CMAES, HANDCODED, PAPER_SKILLS, TRAINED
from benchmark.core.paths import split_run_name
from benchmark.core.stats import (
    stratified_bootstrap_mean,
    stratified_mean_of_means,
    wilson_interval,
)
from benchmark.protocol.plans import PROTOCOL_SEEDS
from benchmark.reports.comparisons import Side, compare, sides
from benchmark.reports.open_angle import open_angle_rows
from benchmark.reports.tables import p_text

HOLDS, FAILS, UNSURE = "holds", "does not hold", "cannot separate"
SIGNIFICANCE = 0.05  # ours: the level of every test below
FAILS_BELOW = 0.5  # ours: a family "fails" a skill when its interval lies below this rate
SOLVES_FROM = 0.9  # ours: and "solves" it when its interval lies at or above this one
ONE_SIDE_FROM = 0.9  # ours: a run shoots "to one side" when its larger side's share lies above
OPEN_ANGLE_SHARE = (0.35, 0.65)  # the open-angle issue's: a left share this even is "both sides"
OPEN_ANGLE_DROP = 0.05  # the open-angle issue's: at most this much lost to the best response


def _side(root: Path, skill: str, profile: str, name: str) -> Side | None:
    return next((s for s in sides(root, skill, profile) if s.name == name), None)


def _family(root: Path, skill: str, profile: str, paper_column: str) -> Side | None:
    """The runs of the family that reproduces one of the paper's columns (``TRAINED``,
    ``CMAES``), pooled, or its one run."""
    family = next(f.name for f in families() if f.shown.paper_column == paper_column)
    pooled = _side(root, skill, profile, f"{family} (pooled)")
    if pooled is not None:
        return pooled
    runs = [s for s in sides(root, skill, profile) if s.name.startswith(f"{family}-seed")]
    return runs[0] if len(runs) == 1 else None


def _ci(low: float, high: float, digits: int = 3) -> str:
    return f"[{low:+.{digits}f}, {high:+.{digits}f}]"


def _family_rate(side: Side) -> tuple[float, float, float]:
    runs = [r["success"].to_numpy(float) for r in side.runs]
    low, high = stratified_bootstrap_mean(runs)
    return float(np.mean([r.mean() for r in runs])), low, high


def learned_at_least_handcoded(root: Path) -> dict | None:
    parts, negative, positive = [], False, False
    for skill, paper in PAPER_SKILLS.items():
        row = paper.rows[0]
        a, b = (
            _family(root, skill, "default", TRAINED),
            _side(root, skill, "default", row.handcoded),
        )
        if a is None or b is None:
            return None
        c = compare(a, b)
        significant = c["mcnemar_p"] < SIGNIFICANCE
        negative |= significant and c["difference"] < 0
        positive |= significant and c["difference"] > 0
        parts.append(
            f"{skill}: {c['difference']:+.3f} {_ci(c['ci95_low'], c['ci95_high'])}, "
            f"{p_text(c['mcnemar_p'])} (paper {row.success[TRAINED]} vs {row.success[HANDCODED]})"
        )
    verdict = FAILS if negative else HOLDS
    return {
        "claim": "DDPG succeeds at least as often as the hand-coded skills, on every skill",
        "measured": "; ".join(parts),
        "test": "DDPG (3 seeds pooled) minus hand-coded, paired over the 500 episodes; exact "
        f"McNemar; does not hold if any skill is significantly worse (p < {SIGNIFICANCE})",
        "verdict": verdict,
    }


def tuning_improves(root: Path) -> dict | None:
    a = _side(root, "turn-and-shoot", "default", "handcoded-tuned")
    b = _side(root, "turn-and-shoot", "default", "handcoded")
    if a is None or b is None:
        return None
    c = compare(a, b)
    rows = PAPER_SKILLS["turn-and-shoot"].rows
    better = HOLDS if c["difference"] > 0 else FAILS
    verdict = UNSURE if c["mcnemar_p"] >= SIGNIFICANCE else better
    return {
        "claim": "fine-tuning improves the hand-coded turn-and-shoot",
        "measured": f"{c['a_rate']:.3f} vs {c['b_rate']:.3f}: {c['difference']:+.3f} "
        f"{_ci(c['ci95_low'], c['ci95_high'])}, {c['only_a']} / {c['only_b']} discordant, "
        f"{p_text(c['mcnemar_p'])} (paper {rows[1].success[HANDCODED]} vs "
        f"{rows[0].success[HANDCODED]})",
        "test": f"fine-tuned minus first guess, paired; exact McNemar at p < {SIGNIFICANCE}",
        "verdict": verdict,
    }


def cmaes_pattern(root: Path) -> dict | None:
    expected = {"go-to-ball": "fails", "turn-and-shoot": "fails", "shoot-goalie": "solves"}
    parts, verdicts = [], []
    for skill, want in expected.items():
        side = _family(root, skill, "default", CMAES)
        if side is None:
            return None
        rate, low, high = _family_rate(side)
        if want == "fails":
            verdicts.append(
                HOLDS if high < FAILS_BELOW else FAILS if low >= FAILS_BELOW else UNSURE
            )
        else:
            verdicts.append(
                HOLDS if low >= SOLVES_FROM else FAILS if high < SOLVES_FROM else UNSURE
            )
        paper = PAPER_SKILLS[skill].rows[0].success[CMAES]
        parts.append(f"{skill}: {rate:.3f} [{low:.3f}, {high:.3f}] (paper {paper})")
    verdict = FAILS if FAILS in verdicts else UNSURE if UNSURE in verdicts else HOLDS
    return {
        "claim": "CMA-ES fails go-to-ball and turn-and-shoot but solves shoot-goalie",
        "measured": "; ".join(parts),
        "test": "CMA-ES mean over its training seeds, 95 % stratified bootstrap over seeds and "
        f"episodes (Agarwal et al. 2021); fails = interval below {FAILS_BELOW}, solves = "
        f"interval above {SOLVES_FROM}",
        "verdict": verdict,
    }


def _time_gaps(root: Path) -> tuple[list[str], float, float, float, float] | None:
    """(per-skill texts, the mean of the skills' paired DDPG-minus-hand-coded time gaps, its
    95 % interval, the paper's mean gap), over the episodes both solved."""
    groups, parts, paper_gaps = [], [], []
    for skill, paper in PAPER_SKILLS.items():
        row = paper.rows[0]
        a, b = (
            _family(root, skill, "default", TRAINED),
            _side(root, skill, "default", row.handcoded),
        )
        if a is None or b is None:
            return None
        diffs = []
        for x in a.runs:
            for y in b.runs:
                both = x["success"].to_numpy(bool) & y["success"].to_numpy(bool)
                diffs.append(x["time_s"].to_numpy()[both] - y["time_s"].to_numpy()[both])
        d = np.concatenate(diffs)
        groups.append(d)
        parts.append(f"{skill} {d.mean():+.2f} s")
        paper_gaps.append(row.time_s[TRAINED][0] - row.time_s[HANDCODED][0])
    low, high = stratified_mean_of_means(groups)
    return parts, float(np.mean([g.mean() for g in groups])), low, high, np.mean(paper_gaps)


TIME_TEST = (
    "the mean of the three skills' paired time differences (DDPG minus hand-coded, episodes "
    "both solved), 95 % bootstrap resampling episodes within each skill; "
)


def learned_slower(root: Path) -> dict | None:
    """The sign of the paper's time claim: a claim that fixes a sign only."""
    gaps = _time_gaps(root)
    if gaps is None:
        return None
    parts, mean, low, high, _ = gaps
    return {
        "claim": "the learned skills are slower than the hand-coded ones",
        "measured": f"{', '.join(parts)}; mean {mean:+.2f} s [{low:+.2f}, {high:+.2f}]",
        "test": TIME_TEST + "holds if the interval lies above 0, does not hold if below",
        "verdict": HOLDS if low > 0 else FAILS if high < 0 else UNSURE,
    }


def learned_slower_by(root: Path) -> dict | None:
    """The size of the paper's time claim: its gap must lie inside our interval."""
    gaps = _time_gaps(root)
    if gaps is None:
        return None
    parts, mean, low, high, paper_gap = gaps
    return {
        "claim": f"the learned skills are slower by {paper_gap:.2f} s on average",
        "measured": f"mean {mean:+.2f} s [{low:+.2f}, {high:+.2f}], {mean / paper_gap:.1f}x "
        "the paper's gap",
        "test": TIME_TEST + f"holds if the paper's {paper_gap:.2f} s lies inside the interval",
        "verdict": HOLDS if low <= paper_gap <= high else FAILS,
    }


def transfer(root: Path) -> dict | None:
    parts, verdicts = [], []
    for skill, paper in PAPER_SKILLS.items():
        side = _family(root, skill, "reality-gap", TRAINED)
        if side is None or paper.real_robot is None:
            return None
        rate, low, high = _family_rate(side)
        k, n = paper.real_robot
        r_low, r_high = wilson_interval(k, n)
        verdicts.append(FAILS if high < r_low else HOLDS if low <= r_high else UNSURE)
        parts.append(
            f"{skill}: {rate:.3f} [{low:.3f}, {high:.3f}] vs real robots {k}/{n} "
            f"[{r_low:.2f}, {r_high:.2f}]"
        )
    counts = ", ".join(f"{p.real_robot[0]}/{p.real_robot[1]}" for p in PAPER_SKILLS.values())
    return {
        "claim": f"the policies trained in simulation transfer (real robots {counts})",
        "measured": "DDPG on the reality-gap profile: " + "; ".join(parts),
        "test": "our stand-in for the robots, stratified bootstrap over seeds and episodes, "
        "against the paper's counts with 95 % Wilson intervals; does not hold where ours lies "
        "entirely below theirs",
        "verdict": FAILS if FAILS in verdicts else HOLDS,
    }


def _paper_ddpg() -> str:
    return next(f.name for f in families() if f.shown.paper_column == TRAINED)


def _shooter_rows(root: Path, family: str) -> tuple[list[dict], dict | None]:
    """A family's shoot-goalie open-angle rows: its protocol runs, and its pooled row."""
    rows = [r for r in open_angle_rows(root) if r["skill"] == "shoot-goalie"]
    runs = [r for r in rows if r["controller"].startswith(f"{family}-seed") and not r["problem"]]
    pooled = next((r for r in rows if r["controller"] == f"{family} (pooled)"), None)
    return runs, pooled


def _larger_side(r: dict) -> tuple[float, float, float]:
    """The share of the side a run scores more often on, with its Wilson interval."""
    if r["left"] >= r["right"]:
        return r["left_share"], r["left_ci95_low"], r["left_ci95_high"]
    return 1 - r["left_share"], 1 - r["left_ci95_high"], 1 - r["left_ci95_low"]


def one_side(root: Path) -> dict | None:
    runs, _ = _shooter_rows(root, _paper_ddpg())
    if not runs or any(r["goals"] == 0 for r in runs):
        return None
    sides_ = [_larger_side(r) for r in runs]
    verdicts = [
        HOLDS if low >= ONE_SIDE_FROM else FAILS if high < ONE_SIDE_FROM else UNSURE
        for _, low, high in sides_
    ]
    parts = [
        f"{r['controller']}: {r['left']} left / {r['right']} right, larger side {share:.3f} "
        f"[{low:.3f}, {high:.3f}]"
        for r, (share, low, high) in zip(runs, sides_, strict=True)
    ]
    return {
        "claim": "the deterministic policy shoots to one side (§IV-B, Fig. 5: 498 of 500 goals)",
        "measured": "; ".join(parts),
        "test": "each DDPG run's goals on shoot-goalie by side; a run is one-sided when the 95 % "
        f"Wilson interval of its larger side's share lies at or above {ONE_SIDE_FROM}; holds if "
        "every run is, does not hold if any run's interval lies below",
        "verdict": FAILS if FAILS in verdicts else UNSURE if UNSURE in verdicts else HOLDS,
    }


def _best_response_part(r: dict) -> str:
    low, high = wilson_interval(r["best_response_successes"], r["episodes"])
    return (
        (
            f"{r['controller']}: {r['default_rate']:.3f} -> {r['best_response_rate']:.3f} "
            f"[{low:.3f}, {high:.3f}] against a goalie at its y*, {r['difference']:+.3f} "
            f"{_ci(r['ci95_low'], r['ci95_high'])}, {p_text(r['mcnemar_p'])}"
        ),
        low,
        high,
    )


def fails_when_blocked(root: Path) -> dict | None:
    runs, _ = _shooter_rows(root, _paper_ddpg())
    if not runs or any("difference" not in r for r in runs):
        return None
    parts, verdicts = [], []
    for r in runs:
        text, low, high = _best_response_part(r)
        parts.append(text + f" (y* {r['goalie_y_m']:+.2f} m)")
        verdicts.append(HOLDS if high < FAILS_BELOW else FAILS if low >= FAILS_BELOW else UNSURE)
    return {
        "claim": "the deterministic policy fails once the goalie learns to block its side (§IV-B)",
        "measured": "; ".join(parts),
        "test": "each DDPG run's 500 evaluation episodes replayed with the goalie standing where "
        "it would have blocked the most of that run's goals (results/open_angle.md), paired "
        f"with its default cell; fails = 95 % Wilson interval below {FAILS_BELOW}; holds if "
        "every run fails, does not hold if any run's interval lies at or above",
        "verdict": FAILS if FAILS in verdicts else UNSURE if UNSURE in verdicts else HOLDS,
    }


def stochastic_open_angle(root: Path) -> dict | None:
    stochastic = next((f.name for f in families() if f.stochastic), None)
    if stochastic is None:
        return None
    runs, pooled = _shooter_rows(root, stochastic)
    pooled = pooled or (runs[0] if len(runs) == 1 else None)  # one run so far: that run
    _, ddpg = _shooter_rows(root, _paper_ddpg())
    if pooled is None or "difference" not in pooled or ddpg is None or "difference" not in ddpg:
        return None
    lo, hi = OPEN_ANGLE_SHARE
    share_ok = lo <= pooled["left_ci95_low"] and pooled["left_ci95_high"] <= hi
    share_out = pooled["left_ci95_high"] < lo or pooled["left_ci95_low"] > hi
    drop_ok = pooled["ci95_low"] >= -OPEN_ANGLE_DROP
    drop_out = pooled["ci95_high"] < -OPEN_ANGLE_DROP
    verdict = HOLDS if share_ok and drop_ok else FAILS if share_out or drop_out else UNSURE
    return {
        "claim": "a stochastic policy learns the open angle: both sides, and nothing for a "
        "goalie to learn (§V)",
        "measured": f"{pooled['controller']} ({len(runs)} of {len(PROTOCOL_SEEDS)} runs): "
        f"left share {pooled['left_share']:.3f} "
        f"[{pooled['left_ci95_low']:.3f}, {pooled['left_ci95_high']:.3f}], "
        f"{_best_response_part(pooled)[0]}; beside the paper's DDPG, "
        f"{_best_response_part(ddpg)[0]}",
        "test": f"its runs pooled: the left share's 95 % Wilson interval inside [{lo}, {hi}], and "
        f"the paired difference against each run's best-response goalie above -{OPEN_ANGLE_DROP} "
        "(95 % bootstrap interval); does not hold if either lies wholly outside",
        "verdict": verdict,
    }


def primitives_compose(root: Path) -> dict | None:
    """The paper's case for primitives (§I, §V): play-best (its primitives chosen on validation
    seeds) against the end-to-end learner on attack, paired; left out until both have files."""
    play = _side(root, "attack", "default", "play-best")
    family_of = lambda s: split_run_name(s.name.removesuffix(" (pooled)"))[0]  # noqa: E731
    learners = [
        s
        for s in sides(root, "attack", "default")
        if is_learned(family_of(s)) and not is_play(family_of(s))
    ]
    pooled = [s for s in learners if s.pooled]
    e2e = pooled[0] if pooled else (learners[0] if len(learners) == 1 else None)
    if play is None or e2e is None:
        return None
    c = compare(play, e2e)
    better = HOLDS if c["difference"] > 0 else FAILS
    verdict = UNSURE if c["mcnemar_p"] >= SIGNIFICANCE else better
    return {
        "claim": "primitive skills compose into a more complex skill (better than learning it "
        "end to end)",
        "measured": f"attack: play-best {c['a_rate']:.3f} vs {e2e.name} {c['b_rate']:.3f}: "
        f"{c['difference']:+.3f} {_ci(c['ci95_low'], c['ci95_high'])}, {c['only_a']} / "
        f"{c['only_b']} discordant, {p_text(c['mcnemar_p'])}",
        "test": "play-best minus the end-to-end learner (same budget as its primitives "
        f"together), paired over the 500 episodes; exact McNemar at p < {SIGNIFICANCE}",
        "verdict": verdict,
    }


CLAIMS = (
    learned_at_least_handcoded,
    tuning_improves,
    cmaes_pattern,
    learned_slower,
    learned_slower_by,
    transfer,
    one_side,
    fails_when_blocked,
    stochastic_open_angle,
    primitives_compose,
)


def claims_table(root: Path) -> str:
    rows = [row for claim in CLAIMS if (row := claim(root)) is not None]
    md = [
        "# Which of the paper's claims hold",
        "",
        "Each conclusion of the paper, our measured figures (95 % intervals in brackets), the "
        "test, and the verdict, computed from `results/episodes/` (`python -m benchmark "
        "tables`). A claim whose cells are missing is left out.",
        "",
        "| claim | measured | test | verdict |",
        "|---|---|---|---|",
        *(f"| {r['claim']} | {r['measured']} | {r['test']} | **{r['verdict']}** |" for r in rows),
    ]
    return "\n".join(md) + "\n"
