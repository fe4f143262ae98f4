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
from benchmark.core.run_pairs import run_pairs_mean, strata_run_pairs_interval
from benchmark.core.stats import (
    mcnemar_exact,
    run_level_interval,
    wilson_interval,
)
from benchmark.protocol.record import Record
from benchmark.reports.comparisons import Side, compare
from benchmark.reports.conjectures import (
    fails_when_blocked,
    one_side,
    primitives_compose,
    stochastic_open_angle,
)
from benchmark.reports.markdown import interval_text, md_header, runs_rate_text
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
from benchmark.sim.params import (
    PERTURBATION_PROFILES,
    REALITY_GAP_BALL_DECEL_FACTOR,
    REALITY_GAP_COMMAND_LOSS,
    REALITY_GAP_LATENCY_STEPS,
    REALITY_GAP_NOISE_FACTOR,
    REALITY_GAP_ROBOT_ACCEL_FACTOR,
)


def trained_and_handcoded(record: Record) -> list[tuple[str, Side, Side]] | None:
    """(skill, DDPG's runs, the hand-coded skill) on default for each of the paper's skills;
    None while one of them has no file."""
    out = []
    for skill, paper in PAPER_SKILLS.items():
        a = family_side(record, skill, "default", TRAINED)
        b = side_named(record, skill, "default", paper.rows[0].handcoded)
        if a is None or b is None:
            return None
        out.append((skill, a, b))
    return out


def learned_overall_better(record: Record) -> dict | None:
    """The abstract's "an overall better success rate": a claim about the three skills
    together and about the algorithm, so decided on the mean over the skills of each skill's
    mean over DDPG's runs (each run minus hand-coded on the same episodes); each skill's own
    figures stand beside it as findings, not as parts of the verdict."""
    strata, parts = [], []
    sides = trained_and_handcoded(record)
    if sides is None:
        return None
    for skill, a, b in sides:
        row = PAPER_SKILLS[skill].rows[0]
        diffs = runs_minus(a, b)
        strata.append(({(i, 0): d.astype(float) for i, d in enumerate(diffs)}, len(diffs), 1))
        mean = float(np.mean([d.mean() for d in diffs]))
        low, high = run_level_interval(diffs, "mean")
        worse, better = holm_runs(a, b)
        parts.append(
            f"{skill} {mean:+.3f} {ci_text(low, high)}, {len(worse)} of {len(diffs)} runs "
            f"significantly worse and {len(better)} better (paper {row.success[TRAINED]} vs "
            f"{row.success[HANDCODED]})"
        )
    mean, low, high = strata_run_pairs_interval(strata)
    return {
        "claim": 'the learned skills achieve "an overall better success rate" than the '
        'hand-coded ones (abstract; §IV-B: "the overall higher success rate of DRL approach '
        'compared to original hand-coded policy")',
        "measured": f"mean over the three skills {mean:+.3f} {ci_text(low, high)}. Per skill "
        f"(findings, not the verdict): {'; '.join(parts)}",
        "test": "the mean over the three skills of each skill's mean over DDPG's runs of the "
        "run's rate minus the first-guess hand-coded skill's, on the same 500 episodes; 95 % "
        "stratified bootstrap drawing each skill's runs, then their episodes: holds if the "
        "interval lies above 0, does not hold if below. Per skill, each run's exact McNemar, "
        f"Holm-corrected across the runs (p < {SIGNIFICANCE})",
        "verdict": HOLDS if low > 0 else FAILS if high < 0 else UNSURE,
    }


def tuning_improves(record: Record) -> dict | None:
    """A paired test can only find an improvement the first guess leaves room for: where even
    a fine-tuned skill that won every episode the first guess lost would not reach the level,
    and the test found nothing, it had no power, which is no verdict at all (not a draw)."""
    a = side_named(record, "turn-and-shoot", "default", "handcoded-tuned")
    b = side_named(record, "turn-and-shoot", "default", "handcoded")
    if a is None or b is None:
        return None
    c = compare(a, b)
    rows = PAPER_SKILLS["turn-and-shoot"].rows
    room = int((~b.successes[0]).sum())  # the most episodes fine-tuning could win
    if c["mcnemar_p"] < SIGNIFICANCE:  # a worse fine-tuning is found whatever the ceiling
        verdict = HOLDS if c["difference"] > 0 else FAILS
    elif mcnemar_exact(room, 0) >= SIGNIFICANCE:
        verdict = f"no power: ceiling at {c['b_rate']:.3f}"
    else:
        verdict = UNSURE
    return {
        "claim": 'fine-tuning improves the hand-coded turn-and-shoot (§IV-B: "Only after '
        "taking a lot of effort fine-tuning some threshold in the code does the performance "
        'go up")',
        "measured": f"{c['a_rate']:.3f} vs {c['b_rate']:.3f}: {c['difference']:+.3f} "
        f"{ci_text(c['ci95_low'], c['ci95_high'])}, {c['only_a']} / {c['only_b']} discordant, "
        f"{p_text(c['mcnemar_p'])} (paper {rows[1].success[HANDCODED]} vs "
        f"{rows[0].success[HANDCODED]})",
        "test": f"fine-tuned minus first guess, paired; exact McNemar at p < {SIGNIFICANCE}. "
        f"No power when the first guess fails so few episodes ({room} here) that winning "
        "them all would not reach that level",
        "verdict": verdict,
    }


def cmaes_pattern(record: Record) -> dict | None:
    """Three claims in one sentence: one verdict per skill, and the sentence holds only if
    every part does (it does not hold if any part does not; otherwise it cannot separate)."""
    expected = {"go-to-ball": "fails", "turn-and-shoot": "fails", "shoot-goalie": "solves"}
    parts, verdicts = [], []
    for skill, want in expected.items():
        side = family_side(record, skill, "default", CMAES)
        if side is None:
            return None
        rate, low, high = family_rate(side)
        if want == "fails":
            verdict = HOLDS if high < FAILS_BELOW else FAILS if low >= FAILS_BELOW else UNSURE
        else:
            verdict = HOLDS if low >= SOLVES_FROM else FAILS if high < SOLVES_FROM else UNSURE
        verdicts.append(verdict)
        paper = PAPER_SKILLS[skill].rows[0].success[CMAES]
        wins = [int(r["success"].sum()) for r in side.runs]
        shown = runs_rate_text(wins, [len(r) for r in side.runs], low, high)
        parts.append(
            f"{skill} ({want}): {shown} over {len(side.runs)} runs (paper {paper}): {verdict}"
        )
    overall = FAILS if FAILS in verdicts else UNSURE if UNSURE in verdicts else HOLDS
    by_skill = ", ".join(f"{s}: {v}" for s, v in zip(expected, verdicts, strict=True))
    return {
        "claim": "CMA-ES fails go-to-ball and turn-and-shoot but solves shoot-goalie (§IV-B: "
        '"CMA-ES only learns the shoot-goalie skill perfectly, but hardly learns reasonable '
        'policies for the other two skills")',
        "measured": "; ".join(parts),
        "test": "CMA-ES mean over its training seeds, 95 % stratified bootstrap over seeds and "
        f"episodes (Agarwal et al. 2021); fails = interval below {FAILS_BELOW}, solves = "
        f"interval above {SOLVES_FROM}; one verdict per skill, and the sentence holds if every "
        "skill's does, does not hold if any skill's does not, and cannot separate otherwise",
        "verdict": f"{overall} ({by_skill})",
    }


def _time_gaps(record: Record) -> tuple[list[str], float, float, float, float] | None:
    """(per-skill texts, the mean over the skills of each skill's DDPG-minus-hand-coded time
    gap, its 95 % interval, the paper's mean gap). A skill's gap is the mean over DDPG's runs
    of each run's mean paired gap (the episodes both solved): a claim about the algorithm is
    decided on its runs, and the interval draws the runs, then their episodes."""
    strata, parts, paper_gaps = [], [], []
    sides = trained_and_handcoded(record)
    if sides is None:
        return None
    for skill, a, b in sides:
        row = PAPER_SKILLS[skill].rows[0]
        pairs = {}
        for i, x in enumerate(a.runs):
            for j, y in enumerate(b.runs):
                both = x["success"].to_numpy(bool) & y["success"].to_numpy(bool)
                pairs[i, j] = x["time_s"].to_numpy()[both] - y["time_s"].to_numpy()[both]
        strata.append((pairs, len(a.runs), len(b.runs)))
        parts.append(f"{skill} {run_pairs_mean(pairs):+.2f} s")
        paper_gaps.append(row.time_s[TRAINED][0] - row.time_s[HANDCODED][0])
    mean, low, high = strata_run_pairs_interval(strata)
    return parts, mean, low, high, float(np.mean(paper_gaps))


TIME_TEST = (
    "the mean over the three skills of each skill's mean over DDPG's runs of the run's paired "
    "time difference (DDPG minus hand-coded, episodes both solved); 95 % stratified bootstrap "
    "drawing each skill's runs, then their episodes; "
)


def learned_slower(record: Record) -> dict | None:
    """The sign of the paper's time claim: a claim that fixes a sign only."""
    gaps = _time_gaps(record)
    if gaps is None:
        return None
    parts, mean, low, high, _ = gaps
    return {
        "claim": 'the learned skills are slower than the hand-coded ones (abstract: "at the '
        'expense of taking 0.29 seconds slower on average for all three skills")',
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
        "claim": f"the learned skills are slower by {paper_gap:.2f} s on average (abstract; "
        '§IV-B: "0.29 seconds on average of all skills")',
        "measured": f"mean {mean:+.2f} s [{low:+.2f}, {high:+.2f}], {mean / paper_gap:.1f}x "
        "the paper's gap",
        "test": TIME_TEST + f"holds if the paper's {paper_gap:.2f} s lies inside the interval",
        "verdict": HOLDS if low <= paper_gap <= high else FAILS,
    }


STAND_IN = (
    "reality-gap is our stand-in for the robots, not the paper's robots: default with "
    f"{REALITY_GAP_NOISE_FACTOR:g}x the vision noise, {REALITY_GAP_LATENCY_STEPS} steps of "
    f"latency, {REALITY_GAP_BALL_DECEL_FACTOR:g}x the ball's deceleration, "
    f"{REALITY_GAP_ROBOT_ACCEL_FACTOR:g}x the robot's acceleration, a weaker dribbler, kick "
    f"noise and {REALITY_GAP_COMMAND_LOSS:.0%} lost commands"
)


def _paired_runs(a: Side, b: Side) -> list[np.ndarray]:
    """Each of ``a``'s runs minus ``b``'s run of the same training seed, episode by episode."""
    by_seed = dict(zip(b.seeds, b.runs, strict=True))
    return [
        r["success"].to_numpy(float) - by_seed[k]["success"].to_numpy(float)
        for k, r in zip(a.seeds, a.runs, strict=True)
        if k in by_seed
    ]


def _largest_perturbation(record: Record, skill: str, default_rate: float) -> str:
    """The single perturbation on which the family loses most (``perturbations.md``)."""
    drops = {}
    for profile in PERTURBATION_PROFILES:
        side = family_side(record, skill, profile, TRAINED)
        if side is not None:
            drops[profile] = default_rate - float(np.mean([s.mean() for s in side.successes]))
    if not drops:
        return ""
    worst = max(drops, key=lambda p: (drops[p], p))
    return f", most of it {worst} alone ({drops[worst]:+.3f})"


def transfer(record: Record) -> dict | None:
    """The paper's transfer is a drop, from simulation to its robots; ours is the drop from
    default to reality-gap, paired by episode and decided on the runs. A skill the family
    fails in simulation says so: it has nothing to transfer, which is not failing to."""
    parts, verdicts, by_skill = [], [], []
    for skill, paper in PAPER_SKILLS.items():
        base = family_side(record, skill, "default", TRAINED)
        gap = family_side(record, skill, "reality-gap", TRAINED)
        if base is None or gap is None or paper.real_robot is None:
            return None
        rate, low, high = family_rate(base)
        diffs = _paired_runs(base, gap)
        drop = float(np.mean([d.mean() for d in diffs]))
        d_low, d_high = run_level_interval(diffs, "mean")
        k, n = paper.real_robot
        sim = float(paper.rows[0].success[TRAINED])
        r_low, r_high = wilson_interval(k, n)  # the robots' rate: the paper's drop's bounds
        paper_drop, paper_low, paper_high = sim - k / n, sim - r_high, sim - r_low
        if high < FAILS_BELOW:
            verdict = "fails in simulation"
        else:
            verdict = FAILS if d_low > paper_high else HOLDS  # overlapping drops: it holds
            verdicts.append(verdict)
        by_skill.append((skill, verdict))
        parts.append(
            f"{skill}: {interval_text(rate, low, high)} on default, a drop of "
            f"{interval_text(drop, d_low, d_high, signed=True)} on reality-gap"
            f"{_largest_perturbation(record, skill, rate)}; the paper's drop to its robots "
            f"{sim:g} -> {k}/{n}: {interval_text(paper_drop, paper_low, paper_high, 2, True)}: "
            f"{verdict}"
        )
    overall = FAILS if FAILS in verdicts else HOLDS if verdicts else "no verdict"
    counts = ", ".join(f"{p.real_robot[0]}/{p.real_robot[1]}" for p in PAPER_SKILLS.values())
    return {
        "claim": 'the policies trained in simulation transfer to the robots (abstract: "our '
        "policies trained in simulation have good performance on real robots by directly "
        f'transferring the policy"; §IV-C: {counts})',
        "measured": "DDPG, each skill's drop from default to reality-gap: " + "; ".join(parts),
        "test": "each DDPG run's default minus reality-gap success on the same 500 episodes, "
        "the mean over runs with a 95 % stratified bootstrap over runs and episodes, against "
        "the paper's drop from its Table II to its robots (the robots' 95 % Wilson interval); "
        "a skill does not transfer where our drop's interval lies wholly above the paper's, "
        f"and fails in simulation where its default interval lies below {FAILS_BELOW} (no "
        "transfer to judge); the claim holds if every skill that does not fail in simulation "
        "transfers. " + STAND_IN,
        "verdict": f"{overall} ({', '.join(f'{k}: {v}' for k, v in by_skill)})",
    }


CONCLUSIONS = (
    learned_overall_better,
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
        "says for how many. A claim whose cells are missing is left out. Each claim is its "
        "own hypothesis, tested as the paper states it, at p < 0.05 (95 % intervals), with "
        "no correction across the table: each row is one of the paper's statements read on "
        "its own, not one picked among many, and no verdict leans on another. Within a "
        "claim, the tests over several runs are Holm-corrected across the runs. A test that "
        "could not have found the claim, however the episodes had gone, says so (no power).",
    ]
    for title, claims in SECTIONS:
        rows = [row for claim in claims if (row := claim(record)) is not None]
        md += ["", f"## {title}", "", *md_header(["claim", "measured", "test", "verdict"])]
        md += [
            f"| {r['claim']} | {r['measured']} | {r['test']} | **{r['verdict']}** |" for r in rows
        ]
    md += ["", "## The benchmark's own findings", "", OWN_FINDINGS]
    return "\n".join(md) + "\n"
