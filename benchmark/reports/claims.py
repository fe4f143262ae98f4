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

import json
from pathlib import Path

import numpy as np

from baselines.registry import families, is_learned, is_play
from benchmark.core.paper import CMAES, HANDCODED, PAPER_SKILLS, TRAINED
from benchmark.core.paths import policy_dir, split_run_name
from benchmark.core.stats import (
    binomial_tail,
    holm_adjusted,
    mcnemar_exact,
    run_level_interval,
    stratified_bootstrap_mean,
    stratified_mean_of_means,
    wilson_interval,
)
from benchmark.reports.comparisons import Side, compare, sides
from benchmark.reports.open_angle import open_angle_rows
from benchmark.reports.tables import p_text
from benchmark.training.runs import VALIDATION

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


def _runs_minus(a: Side, b: Side) -> list[np.ndarray]:
    """Each run of ``a`` minus ``b``'s one run, episode by episode (the same evaluation seeds):
    run paired with run, so that each of ``b``'s episodes enters each pair once."""
    base = b.runs[0]["success"].to_numpy(float)
    return [r["success"].to_numpy(float) - base for r in a.runs]


def _holm_runs(a: Side, b: Side) -> tuple[list[str], list[str]]:
    """The runs of ``a`` significantly worse and better than ``b``'s run: each run's exact
    McNemar against it, Holm-corrected across the runs."""
    diffs = _runs_minus(a, b)
    ps = [mcnemar_exact(int((d > 0).sum()), int((d < 0).sum())) for d in diffs]
    names = _run_names(a)
    worse = [n for n, d, q in zip(names, diffs, holm_adjusted(ps), strict=True) if q <
             SIGNIFICANCE and d.mean() < 0]  # fmt: skip
    better = [n for n, d, q in zip(names, diffs, holm_adjusted(ps), strict=True) if q <
              SIGNIFICANCE and d.mean() > 0]  # fmt: skip
    return worse, better


def _run_names(side: Side) -> list[str]:
    family = split_run_name(side.name.removesuffix(" (pooled)"))[0]
    return [f"{family}-seed{k}" for k in side.seeds] if side.seeds else [side.name]


def learned_at_least_handcoded(root: Path) -> dict | None:
    """A claim about the algorithm: decided on its runs (each minus the hand-coded skill on the
    same episodes), never on their episodes pooled."""
    parts, negative = [], False
    for skill, paper in PAPER_SKILLS.items():
        row = paper.rows[0]
        a, b = (
            _family(root, skill, "default", TRAINED),
            _side(root, skill, "default", row.handcoded),
        )
        if a is None or b is None:
            return None
        diffs = _runs_minus(a, b)
        mean = float(np.mean([d.mean() for d in diffs]))
        low, high = run_level_interval(diffs, "mean")
        negative |= high < 0
        worse, _ = _holm_runs(a, b)
        shown = f" ({', '.join(worse)})" if worse else ""
        parts.append(
            f"{skill}: {mean:+.3f} {_ci(low, high)} over {len(diffs)} runs, "
            f"{len(worse)} of {len(diffs)} runs significantly worse{shown} (paper "
            f"{row.success[TRAINED]} vs {row.success[HANDCODED]})"
        )
    return {
        "claim": "DDPG succeeds at least as often as the hand-coded skills, on every skill",
        "measured": "; ".join(parts),
        "test": "each DDPG run minus hand-coded on the same 500 episodes, run paired with run; "
        "the mean over runs with a 95 % stratified bootstrap over runs and episodes: does not "
        "hold if that interval lies below 0 on any skill. Each run's exact McNemar, "
        f"Holm-corrected across the runs (p < {SIGNIFICANCE}), counts the runs significantly "
        "worse; no test pools one run's episodes with several runs'",
        "verdict": FAILS if negative else HOLDS,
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


def _runs_verdict(names: list[str], follows: list[bool]) -> tuple[str, str]:
    """(verdict, which runs do not follow) of a claim about a policy, run by run."""
    k, n = sum(follows), len(follows)
    others = [name for name, ok in zip(names, follows, strict=True) if not ok]
    verdict = HOLDS if k == n else FAILS if k == 0 else f"holds for {k} of {n} runs"
    return verdict, (f" (not {', '.join(others)})" if others else "")


def one_side(root: Path) -> dict | None:
    """A claim about a policy: each DDPG run tested on its own, Holm-corrected across runs."""
    runs, _ = _shooter_rows(root, _paper_ddpg())
    if not runs or any(r["goals"] == 0 for r in runs):
        return None
    sides_ = [_larger_side(r) for r in runs]
    ps = [
        binomial_tail(max(r["left"], r["right"]), r["goals"], ONE_SIDE_FROM, "greater")
        for r in runs
    ]
    follows = [q < SIGNIFICANCE for q in holm_adjusted(ps)]
    verdict, others = _runs_verdict([r["controller"] for r in runs], follows)
    parts = [
        f"{r['controller']}: {r['left']} left / {r['right']} right, larger side {share:.3f} "
        f"[{low:.3f}, {high:.3f}]"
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
    parts = []
    for r in runs:
        text, _, _ = _best_response_part(r)
        parts.append(text + f" (y* {r['goalie_y_m']:+.2f} m)")
    ps = [
        binomial_tail(r["best_response_successes"], r["episodes"], FAILS_BELOW, "less")
        for r in runs
    ]
    follows = [q < SIGNIFICANCE for q in holm_adjusted(ps)]
    verdict, others = _runs_verdict([r["controller"] for r in runs], follows)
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


def stochastic_open_angle(root: Path) -> dict | None:
    """A claim about a policy, run by run: each run of the stochastic mode must shoot to both
    sides and lose at most OPEN_ANGLE_DROP to its best-response goalie."""
    stochastic = next((f.name for f in families() if f.stochastic), None)
    if stochastic is None:
        return None
    runs, _ = _shooter_rows(root, stochastic)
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
    verdict, others = _runs_verdict([r["controller"] for r in runs], follows)
    if not all(follows) and not all(fails):
        verdict = verdict if any(follows) else UNSURE
    beside = []
    mean_mode = next((f.runs_family for f in families() if f.name == stochastic), None)
    for name in dict.fromkeys([mean_mode, *(f.name for f in families() if f.learned)]):
        if name in (None, stochastic):
            continue
        theirs, _ = _shooter_rows(root, name)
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


def _best_validation(root: Path, name: str) -> tuple[int, int] | None:
    """A shipped run's best snapshot on its validation episodes (successes, episodes)."""
    family, seed = split_run_name(name)
    path = policy_dir(family, "attack", seed, root) / VALIDATION
    if seed is None or not path.is_file():
        return None
    record = json.loads(path.read_text())
    return max(record["successes"].values()), record["episodes"]


def _learned(root: Path, runs: list[Side]) -> str:
    """Whether the end-to-end runs learned anything, from their best validation snapshots."""
    best = {s.name: _best_validation(root, s.name) for s in runs}
    shown = ", ".join(f"{n} {b[0]}/{b[1]}" if b else f"{n} unknown" for n, b in best.items())
    known = [b for b in best.values() if b is not None]
    if len(known) == len(best) and all(k / n < LEARNED_NOTHING_BELOW for k, n in known):
        return f"every run learned nothing (best validation snapshot under 1 %: {shown})"
    return f"best validation snapshots: {shown}"


def primitives_compose(root: Path) -> dict | None:
    """The paper's case for primitives (§I, §V): play-best (its primitives chosen on validation
    seeds) against the end-to-end learner on attack, a claim about the learner decided on its
    runs (each paired with play-best's run); left out until both have files."""
    play = _side(root, "attack", "default", "play-best")
    family_of = lambda s: split_run_name(s.name.removesuffix(" (pooled)"))[0]  # noqa: E731
    learners = [
        s
        for s in sides(root, "attack", "default")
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
    learned = _learned(root, runs)
    verdict = HOLDS if low > 0 else FAILS if high < 0 else UNSURE
    return {
        "claim": "primitive skills compose into a more complex skill (better than learning it "
        "end to end)",
        "measured": f"attack: play-best {play.runs[0]['success'].mean():.3f} (its primitives "
        f"chosen on their own validation episodes) minus each {e2e} run: {gain:+.3f} "
        f"{_ci(low, high)} over {len(runs)} runs; play-best beats {len(beaten)} of {len(runs)} "
        f"runs (Holm). The end-to-end learner, with the budget of its primitives together: "
        f"{learned}",
        "test": f"play-best minus each {e2e} run on the same 500 episodes, run paired with run; "
        "the mean over runs with a 95 % stratified bootstrap over runs and episodes: holds if "
        "it lies above 0, does not hold if below; each run's exact McNemar, Holm-corrected "
        f"(p < {SIGNIFICANCE})",
        "verdict": verdict,
    }


CONCLUSIONS = (
    learned_at_least_handcoded,
    tuning_improves,
    cmaes_pattern,
    learned_slower,
    learned_slower_by,
    transfer,
)
"""the paper's conclusions (abstract and §IV)"""
CONJECTURES = (one_side, fails_when_blocked, stochastic_open_angle, primitives_compose)
"""its conjectures and future work: the open angle (§IV-B, §V), stochastic policies (§V), and
composition (§I, §V)"""
CLAIMS = (*CONCLUSIONS, *CONJECTURES)
SECTIONS = (
    ("The paper's conclusions", CONCLUSIONS),
    ("The paper's conjectures and future work", CONJECTURES),
)
OWN_FINDINGS = (
    "The benchmark's own findings are reported where they are measured, not as claims: the "
    "kick ablation (`ablation_turn_and_shoot.md`), transfer and the randomised worlds "
    "(`transfer.md`, `perturbations.md`), and the families across skills (`aggregate.md`)."
)


def claims_table(root: Path) -> str:
    md = [
        "# Which of the paper's claims hold",
        "",
        "Our measured figures (95 % intervals in brackets), the test, and the verdict, "
        "computed from `results/episodes/` (`python -m benchmark tables`). A claim about an "
        "algorithm is decided on its runs; a claim about a policy run by run, and its verdict "
        "says for how many. A claim whose cells are missing is left out.",
    ]
    for title, claims in SECTIONS:
        rows = [row for claim in claims if (row := claim(root)) is not None]
        md += ["", f"## {title}", "", "| claim | measured | test | verdict |", "|---|---|---|---|"]
        md += [
            f"| {r['claim']} | {r['measured']} | {r['test']} | **{r['verdict']}** |" for r in rows
        ]
    md += ["", "## The benchmark's own findings", "", OWN_FINDINGS]
    return "\n".join(md) + "\n"
