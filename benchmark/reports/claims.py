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

import numpy as np

from benchmark.core.paper import CMAES, HANDCODED, PAPER_SKILLS, TRAINED
from benchmark.core.stats import run_level_interval, stratified_mean_of_means, wilson_interval
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import compare
from benchmark.reports.conjectures import (
    fails_when_blocked,
    one_side,
    primitives_compose,
    stochastic_open_angle,
)
from benchmark.reports.markdown import md_header
from benchmark.reports.tables import p_text
from benchmark.reports.verdicts import (
    FAILS,
    FAILS_BELOW,
    HOLDS,
    SIGNIFICANCE,
    SOLVES_FROM,
    UNSURE,
    ci_text,
    family_rate,
    family_side,
    holm_runs,
    runs_minus,
    side_named,
)


def learned_at_least_handcoded(record: Record) -> dict | None:
    """A claim about the algorithm: decided on its runs (each minus the hand-coded skill on the
    same episodes), never on their episodes pooled."""
    parts, negative = [], False
    for skill, paper in PAPER_SKILLS.items():
        row = paper.rows[0]
        a, b = (
            family_side(record, skill, "default", TRAINED),
            side_named(record, skill, "default", row.handcoded),
        )
        if a is None or b is None:
            return None
        diffs = runs_minus(a, b)
        mean = float(np.mean([d.mean() for d in diffs]))
        low, high = run_level_interval(diffs, "mean")
        negative |= high < 0
        worse, _ = holm_runs(a, b)
        shown = f" ({', '.join(worse)})" if worse else ""
        parts.append(
            f"{skill}: {mean:+.3f} {ci_text(low, high)} over {len(diffs)} runs, "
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


def tuning_improves(record: Record) -> dict | None:
    a = side_named(record, "turn-and-shoot", "default", "handcoded-tuned")
    b = side_named(record, "turn-and-shoot", "default", "handcoded")
    if a is None or b is None:
        return None
    c = compare(a, b)
    rows = PAPER_SKILLS["turn-and-shoot"].rows
    better = HOLDS if c["difference"] > 0 else FAILS
    verdict = UNSURE if c["mcnemar_p"] >= SIGNIFICANCE else better
    return {
        "claim": "fine-tuning improves the hand-coded turn-and-shoot",
        "measured": f"{c['a_rate']:.3f} vs {c['b_rate']:.3f}: {c['difference']:+.3f} "
        f"{ci_text(c['ci95_low'], c['ci95_high'])}, {c['only_a']} / {c['only_b']} discordant, "
        f"{p_text(c['mcnemar_p'])} (paper {rows[1].success[HANDCODED]} vs "
        f"{rows[0].success[HANDCODED]})",
        "test": f"fine-tuned minus first guess, paired; exact McNemar at p < {SIGNIFICANCE}",
        "verdict": verdict,
    }


def cmaes_pattern(record: Record) -> dict | None:
    expected = {"go-to-ball": "fails", "turn-and-shoot": "fails", "shoot-goalie": "solves"}
    parts, verdicts = [], []
    for skill, want in expected.items():
        side = family_side(record, skill, "default", CMAES)
        if side is None:
            return None
        rate, low, high = family_rate(side)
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


def _time_gaps(record: Record) -> tuple[list[str], float, float, float, float] | None:
    """(per-skill texts, the mean of the skills' paired DDPG-minus-hand-coded time gaps, its
    95 % interval, the paper's mean gap), over the episodes both solved."""
    groups, parts, paper_gaps = [], [], []
    for skill, paper in PAPER_SKILLS.items():
        row = paper.rows[0]
        a, b = (
            family_side(record, skill, "default", TRAINED),
            side_named(record, skill, "default", row.handcoded),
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


def learned_slower(record: Record) -> dict | None:
    """The sign of the paper's time claim: a claim that fixes a sign only."""
    gaps = _time_gaps(record)
    if gaps is None:
        return None
    parts, mean, low, high, _ = gaps
    return {
        "claim": "the learned skills are slower than the hand-coded ones",
        "measured": f"{', '.join(parts)}; mean {mean:+.2f} s [{low:+.2f}, {high:+.2f}]",
        "test": TIME_TEST + "holds if the interval lies above 0, does not hold if below",
        "verdict": HOLDS if low > 0 else FAILS if high < 0 else UNSURE,
    }


def learned_slower_by(record: Record) -> dict | None:
    """The size of the paper's time claim: its gap must lie inside our interval."""
    gaps = _time_gaps(record)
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


def transfer(record: Record) -> dict | None:
    parts, verdicts = [], []
    for skill, paper in PAPER_SKILLS.items():
        side = family_side(record, skill, "reality-gap", TRAINED)
        if side is None or paper.real_robot is None:
            return None
        rate, low, high = family_rate(side)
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


def claims_table(record: Record) -> str:
    md = [
        "# Which of the paper's claims hold",
        "",
        "Our measured figures (95 % intervals in brackets), the test, and the verdict, "
        "computed from `results/episodes/` (`python -m benchmark tables`). A claim about an "
        "algorithm is decided on its runs; a claim about a policy run by run, and its verdict "
        "says for how many. A claim whose cells are missing is left out.",
    ]
    for title, claims in SECTIONS:
        rows = [row for claim in claims if (row := claim(record)) is not None]
        md += ["", f"## {title}", "", *md_header(["claim", "measured", "test", "verdict"])]
        md += [
            f"| {r['claim']} | {r['measured']} | {r['test']} | **{r['verdict']}** |" for r in rows
        ]
    md += ["", "## The benchmark's own findings", "", OWN_FINDINGS]
    return "\n".join(md) + "\n"
